#pragma once
// Shared fixtures of the form-finding tests: the cantilever domain and a few checks.
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "formfinding/sites.hpp"
#include "geometry/voxelize.hpp"
#include "io/benchmark_domains.hpp"

namespace hmps::test {

using nlohmann::json;
namespace fs = std::filesystem;
using formfinding::Sites;

inline fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path p = fs::temp_directory_path() / ("hmps-ff-test-" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return dir;
}

// the 2 : 1 : 1 cantilever domain with n × n/2 × n/2 sites, clamped at x = 0, a line load
// along the bottom edge of the free end (io::cantilever_domain), 120 iterations at most
inline json cantilever(int n, double vf, json extra = json::object()) {
  json ff = {{"target_volume_fraction", vf}, {"max_iterations", 120}};
  for (auto& [k, v] : extra.items()) ff[k] = v;
  return io::cantilever_domain(n, ff);
}

inline io::Domain write_domain(const json& d, const std::string& name) {
  const fs::path f = temp_dir() / (name + ".json");
  std::ofstream(f) << d.dump(2);
  return io::load_domain(f);
}

// every solid site is face-connected to a supported one
inline bool connected(const Sites& s, const std::vector<std::uint8_t>& solid) {
  std::vector<std::uint8_t> seen(s.n, 0);
  std::vector<int> q;
  for (int i = 0; i < s.n; ++i)
    if (solid[i] && s.fixed[i]) seen[i] = 1, q.push_back(i);
  for (size_t k = 0; k < q.size(); ++k)
    for (int j : s.face[q[k]])
      if (j >= 0 && solid[j] && !seen[j]) seen[j] = 1, q.push_back(j);
  for (int i = 0; i < s.n; ++i)
    if (solid[i] && !seen[i]) return false;
  return true;
}

inline Sites sites_of(const io::Domain& d) {
  return formfinding::make_sites(d, formfinding::read_settings(d), geometry::voxelize(d), 2.1);
}

}  // namespace hmps::test
