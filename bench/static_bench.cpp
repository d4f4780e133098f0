// `hmps bench static`: wall time against displacement error for every static strategy.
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
#include "solver/kernels.hpp"
#include "solver/newton.hpp"
#include "solver/theory.hpp"

namespace hmps::bench {

namespace {

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;
using Clock = std::chrono::steady_clock;
const double kLevels[4] = {1e-2, 1e-3, 1e-4, 1e-6};

double rel_error(const Eigen::Matrix3Xd& u, const Eigen::Matrix3Xd& ref) {
  return (u - ref).norm() / ref.norm();
}

struct Curve {
  std::string strategy;
  double reach[4] = {NAN, NAN, NAN, NAN};  // wall time to each error level [s]
  long work = 0;                           // steps or CG iterations to the last level reached
  bool timed_out = false;                  // a dynamic run stopped at the wall-time limit
  std::vector<double> t, err;              // samples for the plot
};

// a dynamic strategy: time stepping with an observer that measures the error every 50 steps
Curve run_dynamic(const PreparedCase& pc, Strategy s, const Eigen::Matrix3Xd& ref, double limit_s) {
  Curve c;
  c.strategy = strategy_name(s);
  const Model& m = pc.cm.model;
  DynamicOptions so;
  so.strategy = s;
  so.dt = pc.dt;
  so.nu = pc.nu;
  so.tolerance = 1e-12;  // the observer stops the run at the last level
  so.max_steps = pc.spec.solver.max_steps;
  so.ramp_time = pc.ramp_time;
  State st = make_state(m);
  const auto t0 = Clock::now();
  double last_sample = INFINITY;
  auto obs = [&](const StepInfo& info, const State& x) {
    if (info.step % 50 != 0) return true;
    const double e = rel_error(x.u, ref);
    const double t = std::chrono::duration<double>(Clock::now() - t0).count();
    if (e < last_sample / 1.25) c.t.push_back(t), c.err.push_back(e), last_sample = e;
    for (int k = 0; k < 4; ++k)
      if (std::isnan(c.reach[k]) && e < kLevels[k] && info.load_scale >= 1) {
        c.reach[k] = t;
        c.work = info.step;
      }
    if (t > limit_s) {
      c.timed_out = true;
      if (std::isnan(c.reach[0])) c.work = info.step;  // no level reached: the steps done
    }
    return std::isnan(c.reach[3]) && !c.timed_out;
  };
  solve_dynamic(m, st, so, obs);
  return c;
}

// Newton–CG: complete solves to decreasing residual tolerances, median wall time of `repeats`
Curve run_newton(const PreparedCase& pc, const Eigen::Matrix3Xd& ref, int repeats,
                 Preconditioner pre) {
  Curve c;
  c.strategy = pre == Preconditioner::multigrid ? "newton" : "newton (block Jacobi)";
  const Model& m = pc.cm.model;
  for (double tol = 1e-1; tol > 1e-10; tol *= 0.1) {
    std::vector<double> times;
    double e = 0;
    long cg = 0;
    for (int r = 0; r < repeats; ++r) {
      State st = make_state(m);
      NewtonOptions no;
      no.tolerance = tol;
      no.preconditioner = pre;
      NewtonStats ns;
      const auto t0 = Clock::now();
      solve_newton(m, st, no, &ns);
      times.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
      e = rel_error(st.u, ref);
      cg = ns.cg_iterations;
    }
    std::sort(times.begin(), times.end());
    const double t = times[times.size() / 2];
    c.t.push_back(t), c.err.push_back(e);
    for (int k = 0; k < 4; ++k)
      if (std::isnan(c.reach[k]) && e < kLevels[k]) c.reach[k] = t, c.work = cg;
    if (e < kLevels[3]) break;
  }
  return c;
}

std::string cell(double t) {
  if (std::isnan(t)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.3g", t);
  return b;
}

}  // namespace

int run_static(const BenchOptions& a) {
  const int threads = omp_get_num_procs();
  omp_set_num_threads(threads);
  std::vector<std::string> files = {"cantilever_L0.08_l0_0.004", "cantilever_L0.08_l0_0.002",
                                    "cantilever_L0.16_l0_0.004", "cantilever_L0.16_l0_0.002",
                                    "axial_relaxation_l0_0.002"};
  if (a.full)
    for (const char* f :
         {"cantilever_L0.08_l0_0.001", "cantilever_L0.16_l0_0.001", "axial_relaxation_l0_0.001"})
      files.push_back(f);
  const std::filesystem::path out = a.out_dir.empty() ? "results/bench" : a.out_dir;
  std::filesystem::create_directories(out);
  std::ostringstream md;
  md << "Wall time [s] to a displacement error |u − u*| / |u*| below each level (u*: Newton to a "
        "residual of 1e-10), model `"
     << a.model << "`, " << threads
     << " threads; Newton: median "
        "of "
     << a.repeats
     << " complete solves per tolerance; dynamic strategies: one run, error "
        "measured every 50 steps, stopped at "
     << a.time_limit
     << " s.\n\n| case | particles | strategy | 1e-2 | 1e-3 | 1e-4 | 1e-6 | "
        "steps / CG iterations | tip or end displacement of u* | EB | Timoshenko |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const std::string& name : files) {
    AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + "/" + name + ".json");
    spec.stabilisation = a.model == "seed" ? 0.0 : kDefaultStabilisation;
    const PreparedCase pc = prepare_case(spec);
    const Model& m = pc.cm.model;
    std::fprintf(stderr, "bench static: %s (%d particles)\n", name.c_str(), m.n);
    // the converged discrete equilibrium
    State ref_state = make_state(m);
    NewtonOptions tight;
    tight.tolerance = 1e-10;
    if (solve_newton(m, ref_state, tight).stop != Stop::converged) {
      std::fprintf(stderr, "bench static: %s: the reference solve did not converge\n",
                   name.c_str());
      return 1;
    }
    const Eigen::Matrix3Xd ref = ref_state.u;
    compute_stress(m, ref_state);
    const double probe = std::abs(evaluate_probes(pc, ref_state)[0]);
    const bool cant = name.rfind("cantilever", 0) == 0;
    double eb = NAN, timo = NAN;
    if (cant) {
      const double L = name.find("L0.08") != std::string::npos ? 0.08 : 0.16;
      eb = theory::cantilever_euler_bernoulli(spec.material, 0.005, L, 0.02, 0.02);
      timo = theory::cantilever_timoshenko(spec.material, 0.005, L, 0.02, 0.02);
    }
    std::vector<Curve> curves;
    curves.push_back(run_newton(pc, ref, a.repeats, Preconditioner::multigrid));
    curves.push_back(run_newton(pc, ref, a.repeats, Preconditioner::block_jacobi));
    curves.push_back(run_dynamic(pc, Strategy::relaxation, ref, a.time_limit));
    curves.push_back(run_dynamic(pc, Strategy::load_increment, ref, a.time_limit));
    curves.push_back(run_dynamic(pc, Strategy::fire, ref, a.time_limit));
    curves.push_back(run_dynamic(pc, Strategy::adr, ref, a.time_limit));
    std::vector<PlotSeries> series;
    for (const Curve& c : curves) {
      md << "| " << name << " | " << m.n << " | " << c.strategy
         << (c.timed_out ? " (stopped at the time limit)" : "");
      for (double t : c.reach) md << " | " << cell(t);
      char tail[160];
      std::snprintf(tail, sizeof tail, " | %ld | %.5g | %s | %s |\n", c.work, probe,
                    cell(eb).c_str(), cell(timo).c_str());
      md << tail;
      nlohmann::json r = {{"case", name},     {"particles", m.n}, {"strategy", c.strategy},
                          {"model", a.model}, {"work", c.work},   {"u_star_probe", probe}};
      for (int k = 0; k < 4; ++k)
        r["time_to_" + cell(kLevels[k])] =
            std::isnan(c.reach[k]) ? nlohmann::json() : nlohmann::json(c.reach[k]);
      rows.push_back(r);
      series.push_back({c.strategy, c.t, c.err});
    }
    PlotOptions po;
    po.title = name + " (" + a.model + "): displacement error against wall time";
    po.xlabel = "wall time [s]";
    po.ylabel = "|u - u*| / |u*|";
    po.log_x = po.log_y = true;
    write_file_atomic(out / ("static_" + name + ".svg"), svg_line_plot(series, po));
  }
  std::printf("%s", md.str().c_str());
  write_file_atomic(out / "static.md", md.str());
  write_rows(a.json_file, rows);
  return 0;
}

}  // namespace hmps::bench
