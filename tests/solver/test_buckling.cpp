// Linearised buckling against Euler, and the buckling indicator.
#include <catch2/catch.hpp>
#include <cmath>

#include "analysis/case_model.hpp"
#include "io/case_format.hpp"
#include "solver/buckling.hpp"
#include "solver/lattice.hpp"
#include "solver/theory.hpp"

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

TEST_CASE("a clamped-free column buckles near Euler's load, in two equal modes", "[buckling]") {
  const CaseModel cm = build_case_model(
      load_case(std::string(HMPS_CASES_DIR) + "/column_clamped_free_l0_0.004.json"));
  BucklingOptions bo;
  bo.lanczos_steps = 24;
  const BucklingResult br = linear_buckling(cm.model, bo);
  REQUIRE(br.ok);
  REQUIRE(br.load_factors.size() == 3);
  const Material m;
  const double EI = m.youngs_modulus * std::pow(0.02, 4) / 12;
  const double euler = M_PI * M_PI * EI / (4 * 0.4 * 0.4) / 1000;  // factor on the 1 kN load
  INFO("load factors " << br.load_factors[0] << ", " << br.load_factors[1] << ", "
                       << br.load_factors[2] << "; Euler " << euler);
  // measured +9 % at five particles across (stabilised model; +2.8 % at ten)
  REQUIRE(br.load_factors[0] > 0.95 * euler);
  REQUIRE(br.load_factors[0] < 1.15 * euler);
  REQUIRE(br.load_factors[1] == Approx(br.load_factors[0]).epsilon(1e-3));  // square section
  // the next mode is the second cantilever mode: (3π/2)² / (π/2)² = 9 times the first
  REQUIRE(br.load_factors[2] / br.load_factors[0] == Approx(9).epsilon(0.1));
}

TEST_CASE("the buckling indicator concentrates in a slender column, not in its stocky base",
          "[buckling][slow]") {
  // a 0.06 m cube clamped at its base carrying a 0.02 × 0.02 × 0.3 m column, loaded on top
  const double l0 = 0.004;
  const Eigen::Matrix3Xd X =
      fill_boxes({Box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.06, 0.06, 0.06)},
                  Box{Eigen::Vector3d(0.02, 0.02, 0.06), Eigen::Vector3d(0.04, 0.04, 0.36)}},
                 l0);
  std::vector<std::uint8_t> fixed(X.cols(), 0);
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, X.cols());
  std::vector<int> top;
  for (int i = 0; i < X.cols(); ++i) {
    if (X(2, i) < l0) fixed[i] = kFixX | kFixY | kFixZ;
    if (X(2, i) > 0.36 - l0) top.push_back(i);
  }
  for (int i : top) load(2, i) = -1000.0 / double(top.size());
  Model m = build_model(X, l0, 2.1, Material{}, fixed, load);
  m.stabilisation = kDefaultStabilisation;
  BucklingOptions bo;
  bo.modes = 1;
  bo.lanczos_steps = 24;
  const BucklingResult br = linear_buckling(m, bo);
  REQUIRE(br.ok);
  double column = 0, base = 0;
  for (int i = 0; i < m.n; ++i) (X(2, i) > 0.06 ? column : base) += br.indicator[i];
  INFO("indicator in the column " << column << ", in the base " << base << "; load factor "
                                  << br.load_factors[0]);
  REQUIRE(column + base == Approx(1.0));
  REQUIRE(column > 0.9);
}

TEST_CASE("portal-frame sway theory spans the cantilever and the sway-clamped column",
          "[buckling]") {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  // no beam: a cantilever (kH = π/2); a rigid beam: clamped with sway (kH = π)
  REQUIRE(theory::portal_sway_kh(1.0, 1e9) == Approx(M_PI / 2).epsilon(1e-6));
  REQUIRE(theory::portal_sway_kh(1.0, 1e-9) == Approx(M_PI).epsilon(1e-6));
  // H = B: tan x = −x/6, x = 2.7165 (checked by hand: tan 2.7165 = −0.4528)
  const double x = theory::portal_sway_kh(1.0, 1.0);
  REQUIRE(std::tan(x) == Approx(-x / 6).epsilon(1e-9));
  REQUIRE(x == Approx(2.7165).epsilon(1e-3));
}

TEST_CASE("the post-buckling elastica of a clamped-free column matches Timoshenko and Gere",
          "[buckling][theory]") {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  // table 2-7 (α = 20°, 40°, 60°): P / Pcr = 1.015, 1.063, 1.152; δ / L = 0.220, 0.422, 0.593
  const double ratio[3] = {1.0154, 1.0637, 1.1517}, delta[3] = {0.220, 0.422, 0.593};
  for (int k = 0; k < 3; ++k)
    REQUIRE(theory::column_elastica(ratio[k]).first == Approx(delta[k]).margin(2e-3));
  // at α = 60° (k = 1/2): (L − y) / L = 2 − 2 E(1/2) / K(1/2) = 2 − 2 · 1.46746 / 1.68575
  REQUIRE(theory::column_elastica(1.15172).second ==
          Approx(2 - 2 * 1.467462 / 1.685750).epsilon(1e-3));
  REQUIRE(theory::column_elastica(0.9).first == 0.0);
}

TEST_CASE("compression is judged by principal stresses, not strains", "[buckling]") {
  // a 12 × 3 × 3 bar on rollers at x = 0 (three more components fixed against rigid motion),
  // pulled along +x at the far end: every lateral strain is negative (contraction), but the
  // compressive stresses are only the local ones where the end load comes in (measured 0.13 of
  // the peak); pushed, the whole bar is in compression
  const double l0 = 0.001;
  const Eigen::Matrix3Xd X =
      fill_boxes({Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(12, 3, 3) * l0}}, l0);
  const int n = static_cast<int>(X.cols());
  std::vector<std::uint8_t> fixed(n, 0);
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, n);
  int corner = -1, edge = -1;
  for (int i = 0; i < n; ++i) {
    if (X(0, i) < l0) {
      fixed[i] = kFixX;
      if (X(1, i) < l0 && X(2, i) < l0) corner = i;
      if (X(1, i) > 2 * l0 && X(2, i) < l0) edge = i;
    }
    if (X(0, i) > 11 * l0) load(0, i) = 100.0;
  }
  fixed[corner] |= kFixY | kFixZ;
  fixed[edge] |= kFixZ;
  Model m = build_model(X, l0, 2.1, Material{}, fixed, load);
  m.stabilisation = kDefaultStabilisation;
  BucklingOptions bo;
  bo.lanczos_steps = 12;
  const BucklingResult pulled = linear_buckling(m, bo);
  m.load = -m.load;
  const BucklingResult pushed = linear_buckling(m, bo);
  INFO("compression ratio pulled " << pulled.compression_ratio << ", pushed "
                                   << pushed.compression_ratio);
  REQUIRE(pulled.compression_ratio < 0.25);
  REQUIRE(pushed.compression_ratio > 0.9);
  REQUIRE(pushed.compressed);
  REQUIRE(pushed.ok);
}
