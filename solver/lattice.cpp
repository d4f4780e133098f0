#include "lattice.hpp"

#include <unistd.h>

#include <algorithm>
#include <array>
#include <cmath>

namespace hmps::solver {

double estimate_box_sites(const std::vector<Box>& boxes, double l0) {
  double n = 0;
  for (const Box& b : boxes)
    n += ((b.hi - b.lo).cwiseMax(0.0) / l0 + Eigen::Vector3d::Constant(1)).prod();
  return n;
}

double physical_memory() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), size = ::sysconf(_SC_PAGE_SIZE);
  return pages > 0 && size > 0 ? double(pages) * double(size) : 0.0;
}

double default_particle_limit(double bytes_per_particle) {
  const double memory = physical_memory();
  return memory > 0 ? std::min(kDefaultMaxParticles, memory / bytes_per_particle)
                    : kDefaultMaxParticles;
}

Eigen::Matrix3Xd fill_boxes(const std::vector<Box>& boxes, double l0) {
  std::vector<std::array<long, 3>> keys;
  for (const Box& b : boxes) {
    // index range of cell centres strictly inside (with a tiny tolerance against round-off)
    std::array<long, 3> k0{}, k1{};
    for (int a = 0; a < 3; ++a) {
      const double eps = 1e-9;
      k0[a] = static_cast<long>(std::ceil(b.lo[a] / l0 - 0.5 + eps));
      k1[a] = static_cast<long>(std::floor(b.hi[a] / l0 - 0.5 - eps));
    }
    for (long i = k0[0]; i <= k1[0]; ++i)
      for (long j = k0[1]; j <= k1[1]; ++j)
        for (long k = k0[2]; k <= k1[2]; ++k) keys.push_back({i, j, k});
  }
  std::sort(keys.begin(), keys.end());
  keys.erase(std::unique(keys.begin(), keys.end()), keys.end());
  Eigen::Matrix3Xd x(3, static_cast<Eigen::Index>(keys.size()));
  for (size_t p = 0; p < keys.size(); ++p)
    for (int a = 0; a < 3; ++a) x(a, static_cast<Eigen::Index>(p)) = (keys[p][a] + 0.5) * l0;
  return x;
}

}  // namespace hmps::solver
