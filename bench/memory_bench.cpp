// `hmps bench memory`: peak memory per particle and the time split of one static solve (model
// build, Newton with multigrid CG, the VTU frame and summary), on a solid block and on a thin
// plate, each size in a child process of its own so that its peak RSS is its own.
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "analysis/analysis.hpp"
#include "bench/bench.hpp"
#include "bench/child.hpp"
#include "io/case_format.hpp"
#include "io/json.hpp"
#include "io/output.hpp"

namespace hmps::bench {

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;

json static_case(const std::string& shape, double target) {
  json box, constraints, loads;
  double l0 = 0;
  auto region = [](double x0, double y0, double z0, double x1, double y1, double z1) {
    return json{{"box", {{"min", {x0, y0, z0}}, {"max", {x1, y1, z1}}}}};
  };
  if (shape == "block") {
    const int nx = static_cast<int>(std::round(std::cbrt(16 * target) / 4)) * 4;
    l0 = 0.4 / nx;
    box = {{"min", {0, 0, 0}}, {"max", {0.4, 0.1, 0.1}}};
    constraints = {{{"region", region(0, 0, 0, l0, 0.1, 0.1)}, {"fix", {"x", "y", "z"}}}};
    loads = {{{"region", region(0.4 - l0, 0, 0, 0.4, 0.1, 0.1)}, {"force", {0, 0, -1000.0}}}};
  } else {
    const int layers = 8;
    const int ns = static_cast<int>(std::round(std::sqrt(target / layers)));
    l0 = 0.002;
    const double side = ns * l0, t = layers * l0, patch = 0.05 * side;
    box = {{"min", {0, 0, 0}}, {"max", {side, side, t}}};
    for (double cx : {0.0, side - patch})
      for (double cy : {0.0, side - patch})
        constraints.push_back(
            {{"region", region(cx, cy, 0, cx + patch, cy + patch, t)}, {"fix", {"x", "y", "z"}}});
    loads = {{{"region", region(0, 0, t - l0, side, side, t)}, {"force", {0, 0, -1000.0}}}};
  }
  return {{"name", shape},
          {"material", {{"E", 210e9}, {"poisson", 0.3}, {"density", 7850}}},
          {"lattice", {{"l0", l0}, {"boxes", {box}}}},
          {"constraints", constraints},
          {"loads", loads},
          {"solver", {{"strategy", "newton"}, {"tolerance", 1e-6}}},
          {"output", {{"vtu_interval", 0}}}};
}

namespace {

struct Row {
  std::string shape;
  long particles = 0;
  double build_s = 0, solve_s = 0, output_s = 0;
  long cg = 0;
  bool converged = false;
  long peak_rss_kb = 0;  ///< the child's ru_maxrss
  std::string error;
};

/// Runs one case in a child process of its own (its peak RSS is the case's).
Row run_case(const std::string& shape, double target, const fs::path& dir) {
  Row row;
  row.shape = shape;
  const ChildRun c = run_in_child([&] {
    const fs::path file = dir / (shape + ".json");
    std::ofstream(file) << static_case(shape, target).dump();
    const auto t0 = Clock::now();
    const analysis::PreparedCase pc = analysis::prepare_case(io::load_case(file), 2e7);
    const auto t1 = Clock::now();
    analysis::RunOptions ro;
    ro.out_dir = dir / shape;
    fs::create_directories(ro.out_dir);
    const analysis::AnalysisResult r = analysis::run_analysis(pc, ro);
    const auto t2 = Clock::now();
    return json{{"particles", pc.cm.model.n},
                {"build_s", std::chrono::duration<double>(t1 - t0).count()},
                {"solve_s", r.wall_s},
                {"output_s", std::chrono::duration<double>(t2 - t1).count() - r.wall_s},
                {"cg", r.cg_iterations},
                {"converged", r.solve.stop == solver::Stop::converged}};
  });
  row.peak_rss_kb = c.peak_rss_kb;
  if (!c.error.empty()) return row.error = c.error, row;
  const json& j = c.out;
  row.particles = j["particles"];
  row.build_s = j["build_s"];
  row.solve_s = j["solve_s"];
  row.output_s = j["output_s"];
  row.cg = j["cg"];
  row.converged = j["converged"];
  return row;
}

}  // namespace

int run_memory(const BenchOptions& a) {
  const fs::path dir =
      fs::temp_directory_path() / ("hmps-bench-memory-" + std::to_string(getpid()));
  fs::create_directories(dir);
  std::printf(
      "| shape | particles | peak RSS [MB] | bytes / particle | marginal bytes / particle | "
      "build [s] | solve [s] | output [s] | CG | converged |\n"
      "|---|---|---|---|---|---|---|---|---|---|\n");
  json rows = json::array();
  int rc = 0;
  for (const std::string shape : {"block", "plate"}) {
    if (!a.only.empty() && shape.find(a.only) == std::string::npos) continue;
    // the plate's multigrid needs far more CG iterations than the block's (its semi-coarsened
    // levels are sheets), so it stays smaller
    std::vector<double> targets =
        shape == "block" ? std::vector<double>{1e5, 1e6} : std::vector<double>{1e5, 3e5};
    if (a.full) targets.push_back(shape == "block" ? 1e7 : 1e6);
    Row first;
    for (double target : targets) {
      const Row r = run_case(shape, target, dir);
      if (!r.error.empty()) {
        std::printf("| %s | %.0e | failed: %s |\n", shape.c_str(), target, r.error.c_str());
        rc = 1;
        continue;
      }
      if (first.particles == 0) first = r;
      const double bytes = 1024.0 * r.peak_rss_kb;
      const double marginal =
          r.particles > first.particles
              ? 1024.0 * (r.peak_rss_kb - first.peak_rss_kb) / double(r.particles - first.particles)
              : NAN;
      std::printf("| %s | %ld | %.0f | %.0f | %s | %.2f | %.2f | %.2f | %ld | %s |\n",
                  shape.c_str(), r.particles, bytes / 1e6, bytes / r.particles,
                  std::isnan(marginal) ? "" : std::to_string(std::lround(marginal)).c_str(),
                  r.build_s, r.solve_s, r.output_s, r.cg, r.converged ? "yes" : "no");
      std::fflush(stdout);
      if (!r.converged) rc = 1;
      rows.push_back({{"shape", shape},
                      {"particles", r.particles},
                      {"peak_rss_kb", r.peak_rss_kb},
                      {"bytes_per_particle", bytes / r.particles},
                      {"build_s", r.build_s},
                      {"solve_s", r.solve_s},
                      {"output_s", r.output_s},
                      {"cg_iterations", r.cg},
                      {"converged", r.converged}});
    }
  }
  fs::remove_all(dir);
  write_rows(a.json_file, rows);
  return rc;
}

}  // namespace hmps::bench
