// `hmps bench multigrid`: CG iterations and wall time of Newton per preconditioner and multigrid
// cycle, on the cantilever family against the particle count (the scaling study of the static
// solver), on the thin plate and on given case files (saved forms).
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
  double wall = 0;     // median wall time of the complete solve, setup included [s]
  double setup = 0;    // median preconditioner set-up (TangentCG construction) [s]
  long cg = 0;         // CG iterations
  int newton = 0;      // Newton iterations
  double probe = NAN;  // the case's first probe of the solution [m] (none: NaN)
  bool converged = false;
};

Row run(const PreparedCase& pc, Preconditioner p, MultigridCycle cycle, int repeats) {
  Row row;
  std::vector<double> walls, setups;
  const Model& m = pc.cm.model;
  for (int r = 0; r < repeats; ++r) {
    State st = make_state(m, Motion::statics);
    NewtonOptions no;
    no.tolerance = 1e-6;
    no.preconditioner = p;
    no.multigrid.min_particles = 0;  // measure the hierarchy even where the default skips it
    no.multigrid.cycle = cycle;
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
    const std::vector<double> probes = evaluate_probes(pc, st);
    if (!probes.empty()) row.probe = probes[0];
  }
  std::sort(walls.begin(), walls.end());
  std::sort(setups.begin(), setups.end());
  row.wall = walls[walls.size() / 2];
  row.setup = setups[setups.size() / 2];
  return row;
}

// one case's rows: block Jacobi (when asked), the multigrid V- and W-cycle
void solve_rows(const std::string& label, const PreparedCase& pc, bool block_jacobi, int repeats,
                std::ostringstream& md, nlohmann::json& rows) {
  const Model& m = pc.cm.model;
  std::fprintf(stderr, "bench multigrid: %s (%d particles)\n", label.c_str(), m.n);
  // the default's hierarchy, and the W-cycle's for its weights where the default is V
  MultigridInfo info = Multigrid(m, block_jacobi_inverse(m)).info();
  const MultigridCycle chosen = info.cycle;
  if (chosen != MultigridCycle::w) {
    MultigridOptions wo;
    wo.cycle = MultigridCycle::w;
    info = Multigrid(m, block_jacobi_inverse(m), wo).info();
  }
  std::string levels, omega;
  for (int n : info.particles) levels += (levels.empty() ? "" : " / ") + std::to_string(n);
  for (double w : info.omega) {
    char t[16];
    std::snprintf(t, sizeof t, "%.2g", w);
    omega += (omega.empty() ? "" : " / ") + std::string(t);
  }
  struct Config {
    const char* name;
    Preconditioner p;
    MultigridCycle cycle;
  };
  std::vector<Config> configs;
  if (block_jacobi)
    configs.push_back({"block Jacobi", Preconditioner::block_jacobi, MultigridCycle::v});
  configs.push_back({"multigrid V", Preconditioner::multigrid, MultigridCycle::v});
  configs.push_back({"multigrid W", Preconditioner::multigrid, MultigridCycle::w});
  for (const Config& c : configs) {
    const Row r = run(pc, c.p, c.cycle, repeats);
    const bool mgp = c.p == Preconditioner::multigrid;
    char probe[32] = "";
    if (!std::isnan(r.probe)) std::snprintf(probe, sizeof probe, "%.6g", r.probe);
    char line[512];
    const bool w = mgp && c.cycle == MultigridCycle::w;
    std::snprintf(line, sizeof line,
                  "| %s | %d | %s | %s%s%s%s | %d | %ld | %.3g | %.3g | %s%s |\n", label.c_str(),
                  m.n, mgp ? levels.c_str() : "1", c.name, w ? ", ω " : "", w ? omega.c_str() : "",
                  mgp && c.cycle == chosen ? " (the default)" : "", r.newton, r.cg, r.wall, r.setup,
                  probe, r.converged ? "" : " (not converged)");
    md << line;
    std::printf("%s", line);
    std::fflush(stdout);
    rows.push_back({{"case", label},
                    {"particles", m.n},
                    {"preconditioner", c.name},
                    {"newton", r.newton},
                    {"cg_iterations", r.cg},
                    {"wall_s", r.wall},
                    {"setup_s", r.setup},
                    {"probe", std::isnan(r.probe) ? nlohmann::json() : nlohmann::json(r.probe)},
                    {"converged", r.converged}});
  }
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
  md << "Newton to a residual of 1e-6 (stabilised model, c = " << kDefaultStabilisation << "), "
     << threads << " threads, median of " << a.repeats
     << " solves; wall time includes the preconditioner's set-up (also given alone); probe: the "
        "cantilever's tip deflection w [m].\n\n"
        "| case | particles | levels | preconditioner | Newton | CG iterations | wall [s] | "
        "set-up [s] | probe |\n|---|---|---|---|---|---|---|---|---|\n";
  std::printf("%s", md.str().c_str());
  nlohmann::json rows = nlohmann::json::array();
  // the L = 0.16 m cantilever: the thesis's case file, or the finest one with the spacing
  // changed (regions are in metres)
  for (double l0 : spacings) {
    char file[64], label[64];
    std::snprintf(file, sizeof file, "/cantilever_L0.16_l0_%g.json", std::max(l0, 0.001));
    std::snprintf(label, sizeof label, "cantilever l0 = %g m", l0);
    AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + file);
    spec.l0 = l0;
    spec.stabilisation = kDefaultStabilisation;
    solve_rows(label, prepare_case(spec), true, a.repeats, md, rows);
  }
  // the thin plate of `hmps bench memory` (its semi-coarsened levels are sheets)
  std::vector<double> plates = {1e5, 3e5};
  if (a.full) plates.push_back(1e6);
  for (double target : plates)
    solve_rows("plate, 8 particles thick",
               prepare_case(parse_case(static_case("plate", target), "plate.json")), false,
               a.repeats, md, rows);
  for (const std::string& file : a.cases)
    solve_rows(std::filesystem::path(file).filename().string(), prepare_case(load_case(file)),
               false, a.repeats, md, rows);
  write_file_atomic(out / "multigrid.md", md.str());
  write_rows(a.json_file, rows);
  return 0;
}

}  // namespace hmps::bench
