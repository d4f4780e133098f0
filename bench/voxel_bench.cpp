// `hmps bench voxelize`: particles per second and memory of the voxeliser, 1e5 to 1e7 particles.
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "bench/bench.hpp"
#include "geometry/voxelize.hpp"
#include "io/json.hpp"
#include "io/output.hpp"

namespace hmps::bench {

int run_voxelize(const BenchOptions& a) {
  using namespace hmps::geometry;
  namespace fs = std::filesystem;
  const fs::path dir = fs::temp_directory_path() / ("hmps-bench-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::printf(
      "| target | shape | particles | time [s] (median of %d) | particles/s | mask memory [MB] | "
      "peak RSS [MB] |\n|---|---|---|---|---|---|---|\n",
      a.repeats);
  nlohmann::json rows = nlohmann::json::array();
  for (double target : {1e5, 1e6, 1e7}) {
    for (const char* shape : {"sphere", "slab+cylinders"}) {
      // a sphere, and a large thin slab with two subtracted cylinders (sparse cost check)
      const double l0 = 0.01;
      nlohmann::json bodies;
      if (std::string(shape) == "sphere") {
        const double r = std::cbrt(target * 3 / (4 * M_PI)) * l0;
        bodies = {{{"sphere", {{"center", {0, 0, 0}}, {"radius", r}}}}};
      } else {
        const double side = std::sqrt(target / 4) * l0;  // 4 layers thick
        bodies = {{{"box", {{"min", {0, 0, 0}}, {"max", {side, side, 4 * l0}}}}},
                  {{"op", "subtract"},
                   {"cylinder",
                    {{"p0", {side / 3, side / 3, -l0}},
                     {"p1", {side / 3, side / 3, 5 * l0}},
                     {"radius", side / 8}}}}};
      }
      const nlohmann::json doc = {{"l0", l0},
                                  {"material", {{"E", 1e9}, {"poisson", 0.3}, {"density", 1000}}},
                                  {"bodies", bodies}};
      const fs::path f = dir / "domain.json";
      std::ofstream(f) << doc.dump();
      const io::Domain d = io::load_domain(f);
      std::vector<double> times;
      VoxelizeStats st;
      long n = 0;
      const int reps = target >= 1e7 ? 1 : a.repeats;
      for (int r = 0; r < reps; ++r) {
        const auto t0 = std::chrono::steady_clock::now();
        const ParticleSet ps = voxelize(d, &st);
        times.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
        n = ps.size();
      }
      std::sort(times.begin(), times.end());
      const double med = times[times.size() / 2];
      rusage ru{};
      getrusage(RUSAGE_SELF, &ru);
      std::printf("| %.0e | %s | %ld | %.3f | %.3g | %.1f | %.0f |\n", target, shape, n, med,
                  n / med, st.grid_bytes / 1e6, ru.ru_maxrss / 1e3);
      rows.push_back({{"shape", shape},
                      {"particles", n},
                      {"seconds", med},
                      {"particles_per_s", n / med},
                      {"mask_bytes", st.grid_bytes},
                      {"peak_rss_kb", ru.ru_maxrss}});
    }
  }
  fs::remove_all(dir);
  write_rows(a.json_file, rows);
  return 0;
}

}  // namespace hmps::bench
