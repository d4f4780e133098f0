// The thesis's coarse verification cases, run from cases/, against theory and each other.
//
// Tolerances: the discrete equilibrium is converged to a relative residual of 1e-6, so values
// of the same discrete model agree to ~1e-5; against theory the scheme carries a discretisation
// error that is first order in l0 near constrained and loaded layers (calibration notes), which
// the bounds below state for each case.
#include <catch2/catch.hpp>
#include <string>

#include "analysis/analysis.hpp"
#include "solver/theory.hpp"

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

namespace {

struct Outcome {
  Stop stop;
  std::vector<double> probes;
  Material material;
};

Outcome run_case(const std::string& name) {
  const PreparedCase pc = prepare_case(load_case(std::string(HMPS_CASES_DIR) + "/" + name));
  const AnalysisResult r = run_analysis(pc, RunOptions{});
  return {r.solve.stop, r.probes, pc.spec.material};
}

}  // namespace

TEST_CASE("axial bar (table 1, l0 = 0.002): elongation and stress", "[seed][slow]") {
  const Outcome dr = run_case("axial_relaxation_l0_0.002.json");
  REQUIRE(dr.stop == Stop::converged);
  const double L = 0.038, P = 5000, A = 1e-4;
  const double theory = theory::axial_elongation(dr.material, P, L, A);
  const double ratio = dr.probes[0] / theory;
  INFO("V = " << dr.probes[0] << ", theory " << theory << ", ratio " << ratio);
  // softer ends: 3.2 % at l0 = 0.002 (1.6 % at 0.001, the thesis's 0.984)
  REQUIRE(ratio > 0.96);
  REQUIRE(ratio < 1.0);
  // mid-section stress is P/A to well within the notes' ±0.2 %
  REQUIRE(dr.probes[1] / (P / A) == Approx(1.0).margin(2e-3));

  SECTION("dynamic load increment reaches the same equilibrium") {
    const Outcome li = run_case("axial_load_increment_l0_0.002.json");
    REQUIRE(li.stop == Stop::converged);
    REQUIRE(li.probes[0] == Approx(dr.probes[0]).epsilon(1e-5));
    REQUIRE(li.probes[1] == Approx(dr.probes[1]).epsilon(1e-5));
  }
}

TEST_CASE("cantilever (table 3, L = 0.04): tip deflection converges toward Timoshenko",
          "[seed][slow]") {
  for (const char* L_str : {"0.04"}) {
    const double L = std::stod(L_str);
    const std::string base = std::string("cantilever_L") + L_str + "_l0_";
    const Outcome coarse = run_case(base + "0.004.json");
    const Outcome fine = run_case(base + "0.002.json");
    REQUIRE(coarse.stop == Stop::converged);
    REQUIRE(fine.stop == Stop::converged);
    const double timo = theory::cantilever_timoshenko(coarse.material, 0.005, L, 0.02, 0.02);
    const double rc = -coarse.probes[0] / timo, rf = -fine.probes[0] / timo;
    INFO("L = " << L << ": tip/Timoshenko " << rc << " (l0 = 0.004), " << rf << " (l0 = 0.002)");
    // the plain scheme is too soft at coarse spacing and stiffens toward the beam theory
    REQUIRE(rc > rf);
    REQUIRE(rf > 1.0);
    // the error at least halves from l0 = 0.004 to 0.002 (first order or better)
    REQUIRE(rf - 1 < 0.5 * (rc - 1));
  }
}

TEST_CASE("regression: the L = 0.08, l0 = 0.004 cantilever's discrete equilibrium",
          "[seed][slow]") {
  const Outcome o = run_case("cantilever_L0.08_l0_0.004.json");
  REQUIRE(o.stop == Stop::converged);
  // reference from this model (hmps analyze, tolerance 1e-6, three viscosities agreeing to
  // 3e-6); it is 1.42 x Euler-Bernoulli, the plain-scheme value the issue quotes
  REQUIRE(-o.probes[0] == Approx(4.33797e-10).epsilon(2e-5));
}
