// Natural frequencies: the plain model's zero-energy patterns show up as low modes, the
// stabilised model's lowest modes are smooth and near beam theory.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "analysis/analysis.hpp"
#include "solver/modes.hpp"

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

TEST_CASE("the stabilisation lifts the spurious modes above the first bending modes", "[modes]") {
  AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + "/cantilever_L0.08_l0_0.004.json");
  ModesOptions mo;
  mo.modes = 4;
  mo.lanczos_steps = 36;
  mo.cg_tolerance = 1e-8;
  spec.stabilisation = 0;
  const ModesResult plain = lowest_frequencies(prepare_case(spec).cm.model, mo);
  spec.stabilisation = kDefaultStabilisation;
  const ModesResult stab = lowest_frequencies(prepare_case(spec).cm.model, mo);
  REQUIRE(plain.frequencies.size() == 4);
  REQUIRE(stab.frequencies.size() == 4);
  // Euler–Bernoulli first bending of the clamped–free 0.08 m beam: 2,611 Hz
  const double f1 = 1.8751 * 1.8751 / (2 * M_PI * 0.08 * 0.08) *
                    std::sqrt(210e9 * std::pow(0.02, 4) / 12 / (7850 * 0.02 * 0.02));
  INFO("plain " << plain.frequencies[0] << " " << plain.frequencies[2] << " (non-affine "
                << plain.non_affine[2] << "), stabilised " << stab.frequencies[0] << " "
                << stab.frequencies[2] << ", theory " << f1);
  // the plain model: a pure zero-energy pattern right above its (too soft) first bending pair
  REQUIRE(plain.non_affine[2] > 0.9);
  REQUIRE(plain.frequencies[2] < 1.5 * plain.frequencies[0]);
  // stabilised: a bending pair within 5 % of beam theory, then smooth modes only, far above
  REQUIRE(stab.frequencies[0] == Approx(f1).epsilon(0.05));
  REQUIRE(stab.frequencies[1] == Approx(stab.frequencies[0]).epsilon(1e-6));
  for (double na : stab.non_affine) REQUIRE(na < 0.05);
  REQUIRE(stab.frequencies[2] > 3 * stab.frequencies[0]);
}
