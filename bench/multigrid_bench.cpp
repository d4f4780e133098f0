// `hmps bench multigrid`: CG iterations and wall time of Newton against the particle count, per
// preconditioner, on the cantilever family (the scaling study of the static solver).
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analysis/analysis.hpp"
#include "bench/bench.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "solver/block_jacobi.hpp"
#include "solver/cg.hpp"
#include "solver/newton.hpp"

namespace hmps::bench {

namespace {

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;
using Clock = std::chrono::steady_clock;

struct Row {
  double wall = 0;   // median wall time of the complete solve, setup included [s]
  double setup = 0;  // median preconditioner set-up (TangentCG construction) [s]
  long cg = 0;       // CG iterations
  int newton = 0;    // Newton iterations
  double tip = 0;    // tip probe of the solution [m]
  bool converged = false;
};

Row run(const PreparedCase& pc, Preconditioner p, int repeats) {
  Row row;
  std::vector<double> walls, setups;
  const Model& m = pc.cm.model;
  for (int r = 0; r < repeats; ++r) {
    State st = make_state(m);
    NewtonOptions no;
    no.tolerance = 1e-6;
    no.preconditioner = p;
    no.multigrid.min_particles = 0;  // measure the hierarchy even where the default skips it
    NewtonStats ns;
    auto t0 = Clock::now();
    { TangentCG probe(m, p, no.multigrid); }
    setups.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    t0 = Clock::now();
    row.converged = solve_newton(m, st, no, &ns).stop == Stop::converged;
    walls.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
    row.cg = ns.cg_iterations;
    row.newton = ns.newton_iterations;
    compute_stress(m, st);
    row.tip = evaluate_probes(pc, st)[0];
  }
  std::sort(walls.begin(), walls.end());
  std::sort(setups.begin(), setups.end());
  row.wall = walls[walls.size() / 2];
  row.setup = setups[setups.size() / 2];
  return row;
}

}  // namespace

int run_multigrid(const BenchOptions& a) {
  const int threads = omp_get_num_procs();
  omp_set_num_threads(threads);
  std::vector<double> spacings = {0.004, 0.002, 0.001};
  if (a.full) spacings.push_back(0.0005);
  const std::filesystem::path out = a.out_dir.empty() ? "results/bench" : a.out_dir;
  std::filesystem::create_directories(out);
  std::ostringstream md;
  md << "Newton to a residual of 1e-6 on the L = 0.16 m cantilever (stabilised model, c = "
     << kDefaultStabilisation << "), " << threads << " threads, median of " << a.repeats
     << " solves; wall time includes the preconditioner's set-up (also given alone).\n\n"
        "| l0 [m] | particles | levels | preconditioner | Newton | CG iterations | wall [s] | "
        "set-up [s] | tip w [m] |\n|---|---|---|---|---|---|---|---|---|\n";
  nlohmann::json rows = nlohmann::json::array();
  for (double l0 : spacings) {
    // the thesis's case file, or the finest one with the spacing changed (regions are in metres)
    char file[64];
    std::snprintf(file, sizeof file, "/cantilever_L0.16_l0_%g.json", std::max(l0, 0.001));
    AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + file);
    spec.l0 = l0;
    spec.stabilisation = kDefaultStabilisation;
    const PreparedCase pc = prepare_case(spec);
    const Model& m = pc.cm.model;
    std::fprintf(stderr, "bench multigrid: l0 = %g (%d particles)\n", l0, m.n);
    const Multigrid mg(m, block_jacobi_inverse(m));
    std::string levels;
    for (int n : mg.info().particles) levels += (levels.empty() ? "" : " / ") + std::to_string(n);
    for (Preconditioner p : {Preconditioner::block_jacobi, Preconditioner::multigrid}) {
      const char* name = p == Preconditioner::multigrid ? "multigrid" : "block Jacobi";
      const Row r = run(pc, p, a.repeats);
      char line[256];
      std::snprintf(line, sizeof line, "| %g | %d | %s | %s | %d | %ld | %.3g | %.3g | %.6g%s |\n",
                    l0, m.n, p == Preconditioner::multigrid ? levels.c_str() : "1", name, r.newton,
                    r.cg, r.wall, r.setup, r.tip, r.converged ? "" : " (not converged)");
      md << line;
      rows.push_back({{"l0", l0},
                      {"particles", m.n},
                      {"preconditioner", name},
                      {"newton", r.newton},
                      {"cg_iterations", r.cg},
                      {"wall_s", r.wall},
                      {"setup_s", r.setup},
                      {"tip_w", r.tip},
                      {"converged", r.converged}});
    }
  }
  std::printf("%s", md.str().c_str());
  write_file_atomic(out / "multigrid.md", md.str());
  write_rows(a.json_file, rows);
  return 0;
}

}  // namespace hmps::bench
