// Thesis figure 5 at the coarse spacing: the simply supported beam against the exact elastica of
// its half span, and the membrane stiffening of the fixed–fixed beam.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "analysis/analysis.hpp"
#include "solver/newton.hpp"
#include "solver/theory.hpp"

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

namespace {

struct BeamRun {
  double linear = 0, nonlinear = 0;  // mean mid-span deflection [m]
  bool converged = false;
};

BeamRun run_beam(const std::string& name) {
  const PreparedCase pc = prepare_case(load_case(std::string(HMPS_CASES_DIR) + "/" + name));
  const Model& m = pc.cm.model;
  const std::vector<int>& mid = pc.cm.probe_particles[0];
  auto w = [&](const State& st) {
    double s = 0;
    for (int i : mid) s -= st.u(2, i);
    return s / static_cast<double>(mid.size());
  };
  BeamRun r;
  State lin = make_state(m), st = make_state(m);
  NewtonOptions lo;
  lo.linear = true;
  lo.tolerance = 1e-8;
  REQUIRE(solve_newton(m, lin, lo).stop == Stop::converged);
  r.linear = w(lin);
  PathOptions po;
  po.newton.tolerance = 1e-8;
  r.converged = solve_newton_path(m, st, 0, 1, po).stop == Stop::converged;
  r.nonlinear = w(st);
  return r;
}

}  // namespace

TEST_CASE("simply supported beam at w = 3.8 h follows the elastica of its half span",
          "[beams][slow]") {
  // L = 0.32 m, 420 kN: by symmetry each half is a cantilever of L/2 under P/2 (k = PL²/8EI)
  const BeamRun r = run_beam("beam_simply_supported_L0.32_l0_0.004.json");
  REQUIRE(r.converged);
  const double EI = 210e9 * std::pow(0.02, 4) / 12, L = 0.32, P = 420e3;
  const double exact = (L / 2) * theory::elastica_tip(P * L * L / (8 * EI)).first;
  INFO("hmps " << r.nonlinear << " m, elastica " << exact << " m, hmps linear " << r.linear);
  REQUIRE(r.nonlinear == Approx(exact).epsilon(0.03));  // measured 0.4 %
  REQUIRE(r.nonlinear < 0.9 * r.linear);                // far from the linear answer
}

TEST_CASE("fixed-fixed beam stiffens by membrane action once w is a fraction of h", "[beams]") {
  const BeamRun slender = run_beam("beam_fixed_fixed_L0.32_l0_0.004.json");
  const BeamRun stocky = run_beam("beam_fixed_fixed_L0.16_l0_0.004.json");
  REQUIRE(slender.converged);
  REQUIRE(stocky.converged);
  INFO("w / w_linear: L = 0.32 " << slender.nonlinear / slender.linear << ", L = 0.16 "
                                 << stocky.nonlinear / stocky.linear);
  REQUIRE(slender.nonlinear < 0.9 * slender.linear);  // w = 0.53 h: measured 0.842
  REQUIRE(stocky.nonlinear > 0.98 * stocky.linear);   // w = 0.09 h: measured 0.9955
  REQUIRE(stocky.nonlinear < stocky.linear);          // but stiffening, not softening
}

TEST_CASE("the cantilever follows the elastica to PL^2/EI = 10 at the coarse spacing", "[beams]") {
  // the quick-set elastica rows of hmps verify: L = 0.16, l0 = 0.004, dead tip load
  AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + "/cantilever_L0.16_l0_0.004.json");
  spec.solver.strategy = Strategy::newton;
  spec.stabilisation = kDefaultStabilisation;  // the thesis case file sets the plain model
  const PreparedCase pc = prepare_case(spec);
  Model m = pc.cm.model;
  const double L = 0.16, EI = spec.material.youngs_modulus * std::pow(0.02, 4) / 12;
  m.load *= (EI / (L * L)) / m.load.rowwise().sum().norm();  // load factor k = P L² / EI
  const std::vector<int>& tip = pc.cm.probe_particles[0];
  State st = make_state(m);
  PathOptions po;
  po.newton.tolerance = 1e-8;
  po.initial_step = 0.5;
  double from = 0, first_ratio = 0;
  for (double k : {1.0, 3.0, 10.0}) {
    REQUIRE(solve_newton_path(m, st, from, k, po).stop == Stop::converged);
    from = k;
    double w = 0, u = 0;
    for (int i : tip) w -= st.u(2, i), u += st.u(0, i);
    w /= double(tip.size()) * L;
    u /= double(tip.size()) * L;
    const auto [wt, ut] = theory::elastica_tip(k);
    INFO("PL²/EI = " << k << ": w/L " << w << " (elastica " << wt << "), u/L " << u << " (" << ut
                     << ")");
    // measured (README): w ratio 0.937 / 0.974 / 1.011, u ratio 0.86 … 0.98; the small-strain
    // answer at k = 10 would be w/L = 3.3 against 0.81
    REQUIRE(w / wt > 0.90);
    REQUIRE(w / wt < 1.04);
    REQUIRE(u / ut > 0.80);
    REQUIRE(u / ut < 1.04);
    if (k == 1.0) first_ratio = w / wt;
    if (k == 10.0) REQUIRE(w / wt > first_ratio);  // the coarse model's stiffness offset fades
  }
}
