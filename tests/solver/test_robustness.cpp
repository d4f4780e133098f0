// Robustness of the static solvers: determinism, perturbed lattices, loads past failure.
#include <catch2/catch.hpp>
#include <random>

#include "analysis/analysis.hpp"
#include "analysis/case_model.hpp"
#include "solver/buckling.hpp"
#include "solver/kernels.hpp"
#include "solver/newton.hpp"
#include "solver/time_step.hpp"

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

namespace {
AnalysisCase cantilever() {
  AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + "/cantilever_L0.08_l0_0.004.json");
  spec.stabilisation = kDefaultStabilisation;
  return spec;
}
}  // namespace

TEST_CASE("the same run twice gives identical results", "[stress][slow]") {
  for (Strategy s : {Strategy::newton, Strategy::relaxation}) {
    AnalysisCase spec = cantilever();
    spec.solver.strategy = s;
    const PreparedCase pc = prepare_case(spec);
    const AnalysisResult a = run_analysis(pc, RunOptions{}), b = run_analysis(pc, RunOptions{});
    REQUIRE(a.solve.stop == Stop::converged);
    REQUIRE(a.probes[0] == b.probes[0]);  // bit for bit
    REQUIRE(a.solve.last.step == b.solve.last.step);
  }
}

TEST_CASE("a lattice perturbed by ±10 % l0 still converges, to nearly the same tip deflection",
          "[stress][slow]") {
  const PreparedCase regular = prepare_case(cantilever());
  const Model& m0 = regular.cm.model;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> uni(-0.1 * m0.l0, 0.1 * m0.l0);
  Eigen::Matrix3Xd X = m0.X;
  for (int i = 0; i < m0.n; ++i)
    for (int c = 0; c < 3; ++c) X(c, i) += uni(rng);
  Model m = build_model(X, m0.l0, 2.1, m0.material, m0.fixed, m0.load);
  m.stabilisation = kDefaultStabilisation;
  REQUIRE(m.pair_table.cols() > m.stencil_size);  // off-lattice pairs
  NewtonOptions no;
  no.tolerance = 1e-8;
  State a = make_state(m), b = make_state(m0);
  REQUIRE(solve_newton(m, a, no).stop == Stop::converged);
  REQUIRE(solve_newton(m0, b, no).stop == Stop::converged);
  // dynamic relaxation reaches the perturbed lattice's Newton equilibrium
  DynamicOptions so;
  so.dt = 0.9 * regular.dt;  // the perturbed lattice's limit is a little lower
  so.nu = regular.nu;
  so.tolerance = 1e-7;
  State c = make_state(m);
  REQUIRE(solve_dynamic(m, c, so).stop == Stop::converged);
  const auto& tip = regular.cm.probe_particles[0];
  double wa = 0, wb = 0, wc = 0;
  for (int i : tip) wa += a.u(2, i), wb += b.u(2, i), wc += c.u(2, i);
  INFO("tip: regular " << wb / tip.size() << ", perturbed " << wa / tip.size() << " (relaxation "
                       << wc / tip.size() << ")");
  REQUIRE(wc == Approx(wa).epsilon(1e-5));
  REQUIRE(wa == Approx(wb).epsilon(0.05));
}

TEST_CASE("an imperfect column: lateral deflection grows as 1 / (1 - P/Pcr)", "[stress][slow]") {
  AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + "/column_clamped_free_l0_0.004.json");
  CaseModel cm = build_case_model(spec);
  BucklingOptions bo;
  bo.modes = 1;
  bo.lanczos_steps = 24;
  const double lcr = linear_buckling(cm.model, bo).load_factors.at(0);
  // imperfection: a lateral load of 1e-3 of the axial one at the top
  Model& m = cm.model;
  for (int i = 0; i < m.n; ++i) m.load(1, i) = -1e-3 * m.load(0, i);
  const auto& top = cm.probe_particles[0];
  auto lateral = [&](const State& st) {
    double v = 0;
    for (int i : top) v += st.u(1, i);
    return v / double(top.size());
  };
  State st = make_state(m);
  PathOptions po;
  po.initial_step = 0.1;
  std::vector<std::pair<double, double>> path;  // (load factor / λ_cr, lateral tip deflection)
  const StaticResult r = solve_newton_path(
      m, st, 0, 0.8 * lcr, po, nullptr,
      [&](double lam, const State& s) { path.emplace_back(lam / lcr, lateral(s)); });
  INFO(r.message);
  REQUIRE(r.stop == Stop::converged);
  // small loads: the lateral deflection is linear in the load; toward λ_cr it is amplified by
  // 1 / (1 − λ/λ_cr) (the first increment, at 0.1 λ_cr, is already amplified by 1/0.9)
  const double d_small = path.front().second / path.front().first * (1 - path.front().first);
  double at_half = NAN;
  for (auto [x, d] : path)
    if (std::isnan(at_half) && x >= 0.5) at_half = d / (x * d_small) * (1 - x);
  const auto [xl, dl] = path.back();
  const double at_end = dl / (xl * d_small) * (1 - xl);
  INFO("amplification times (1 - P/Pcr): " << at_half << " at half the critical load, " << at_end
                                           << " at " << xl << "; " << path.size() << " increments");
  REQUIRE(at_half == Approx(1.0).epsilon(0.05));
  REQUIRE(at_end == Approx(1.0).epsilon(0.1));
}

TEST_CASE("loads past the limit stop the load path with a message naming the load and place",
          "[stress]") {
  // the axial bar compressed toward St. Venant–Kirchhoff's peak nominal stress E / (3√3); it
  // loses stability (lateral buckling, measured at factor 233) before that
  const CaseModel cm =
      build_case_model(load_case(std::string(HMPS_CASES_DIR) + "/axial_relaxation_l0_0.002.json"));
  Model m = cm.model;
  m.load *= -1;  // 50 MPa of compression at factor 1
  const double limit = m.material.youngs_modulus / (3 * std::sqrt(3.0)) / 50e6;
  State st = make_state(m);
  PathOptions po;
  po.initial_step = 0.05;
  po.min_step = 1e-3;
  const StaticResult r = solve_newton_path(m, st, 0, 1.5 * limit, po);
  INFO(r.message << "; SVK limit at factor " << limit);
  REQUIRE(r.stop == Stop::diverged);
  REQUIRE(r.message.find("load factor") != std::string::npos);
  REQUIRE(r.message.find("det F") != std::string::npos);
  REQUIRE(r.last.load_scale < 1.05 * limit);
}

TEST_CASE("time-step sweep: every run above the stability limit is caught, none converges",
          "[stress][slow]") {
  const PreparedCase pc = prepare_case(cantilever());  // stabilised, default viscosity
  const Model& m = pc.cm.model;
  const double c = p_wave_speed(m.material);
  int diverged = 0, stable = 0;
  for (double nu : {0.0, pc.nu}) {
    const double limit = alpha_limit(m, pc.spectrum, nu);
    for (double alpha : {0.5, 0.7, 0.9, 1.0, 1.1, 1.2, 1.3, 1.5}) {
      DynamicOptions so;
      so.dt = alpha * m.l0 / c;
      so.nu = nu;
      so.max_steps = 20000;
      State st = make_state(m);
      const StaticResult r = solve_dynamic(m, st, so);
      CAPTURE(nu, alpha, limit, r.message);
      // the computed limit carries a 3 % safety margin: just above it a run may still be stable
      if (alpha > 1.05 * limit) {
        REQUIRE(r.stop == Stop::diverged);  // caught, never reported as converged
        ++diverged;
      } else if (alpha < limit) {
        REQUIRE(r.stop != Stop::diverged);
        ++stable;
        if (nu > 0 && alpha > 0.6) REQUIRE(r.stop == Stop::converged);  // damped: settles
      }
    }
  }
  REQUIRE(diverged >= 5);
  REQUIRE(stable >= 6);
}
