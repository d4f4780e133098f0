#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>

#include "test_helpers.hpp"

using namespace hmps;

TEST_CASE("force is the negative finite-difference gradient of the energy", "[forces]") {
  // a cluster with full-stencil and truncated (surface) particles, plus off-lattice particles
  // from a second, shifted box, deformed finitely
  const double l0 = 0.001;
  Eigen::Matrix3Xd X0 =
      solver::fill_boxes({solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(7, 6, 6) * l0}}, l0);
  Eigen::Matrix3Xd X1 =
      solver::fill_boxes({solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(3, 3, 3) * l0}}, l0);
  X1.colwise() += Eigen::Vector3d(7.3, 1.2, 1.1) * l0;
  Eigen::Matrix3Xd X(3, X0.cols() + X1.cols());
  X << X0, X1;
  solver::Model m =
      solver::build_model(X, l0, 2.1, solver::Material{}, std::vector<std::uint8_t>(X.cols(), 0),
                          Eigen::Matrix3Xd::Zero(3, X.cols()));
  m.stabilisation = GENERATE(0.0, 1.5);  // the seed's model and the stabilised one
  m.penalty = GENERATE(solver::Penalty::local, solver::Penalty::bond);
  const bool scaled = GENERATE(false, true);  // per-particle stiffness factors (multigrid levels)
  if (scaled) {
    const Eigen::Matrix3Xd r = test::random_field(m.n, 0.4, 12);
    for (int i = 0; i < m.n; ++i) m.scale.push_back(0.6 + r(0, i));
  }
  CAPTURE(m.stabilisation, scaled, m.bond_penalty());
  int kinds[2] = {0, 0};
  for (auto k : m.kind) ++kinds[static_cast<int>(k)];
  REQUIRE(kinds[0] > 0);
  REQUIRE(kinds[1] > 0);
  REQUIRE(m.pair_table.cols() > m.stencil_size);  // off-lattice pairs exist
  const Eigen::Matrix3Xd u = test::random_field(m.n, 0.02 * m.l0, 11);
  // every fifth particle, all kinds
  const test::GradientCheck g = test::force_gradient_check(m, u, 5);
  INFO("worst |V f + dW/du| = " << g.worst << ", max |dW/du| = " << g.scale);
  REQUIRE(g.scale > 0);
  REQUIRE(g.worst < 1e-6 * g.scale);
}

TEST_CASE("linear and angular momentum of the internal forces vanish", "[forces]") {
  solver::Model m = test::box_model(6, 5, 4);
  m.stabilisation = GENERATE(0.0, 1.5);
  CAPTURE(m.stabilisation);
  const Eigen::Matrix3Xd u = test::random_field(m.n, 0.05 * m.l0, 5);
  const test::Resultant r = test::resultant(m, u, test::force(m, u));
  INFO("sum f = " << r.force.norm() << ", sum x×f = " << r.moment.norm()
                  << ", sum |f| = " << r.scale);
  REQUIRE(r.force.norm() < 1e-12 * r.scale);
  REQUIRE(r.moment.norm() < 1e-12 * r.scale_moment);
}

TEST_CASE("rigid motion gives zero strain and stress (objectivity)", "[forces]") {
  const solver::Model m = test::box_model(6, 6, 5);
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  solver::State s = solver::make_state(m);
  for (int i = 0; i < m.n; ++i)
    s.u.col(i) = (R - Eigen::Matrix3d::Identity()) * m.X.col(i) + Eigen::Vector3d(1, -2, 3) * 1e-3;
  const solver::StressSums ss = solver::compute_stress(m, s);
  REQUIRE(std::abs(ss.min_det - 1) < 1e-12);
  const double E = m.material.youngs_modulus;
  REQUIRE(s.Q.cwiseAbs().maxCoeff() * m.l0 * m.l0 < 1e-12 * E);
  REQUIRE(ss.elastic_energy < 1e-20 * E * m.volume * m.n);
  Eigen::Matrix3Xd f;
  solver::compute_force(m, s, f);
  REQUIRE(f.cwiseAbs().maxCoeff() < 1e-10 * E / m.l0);
}

TEST_CASE("affine deformation gives the exact F at every particle", "[forces]") {
  const solver::Model m = test::box_model(7, 6, 5);
  Eigen::Matrix3d G;
  G << 0.01, -0.02, 0.003, 0.004, -0.005, 0.02, 0.015, 0.001, 0.008;
  solver::State s = solver::make_state(m);
  s.u = G * m.X;
  solver::compute_stress(m, s);
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Map<const Eigen::Matrix3d> H(s.H.data() + 9 * i);
    REQUIRE((H - G).cwiseAbs().maxCoeff() < 1e-12);
  }
}

TEST_CASE("the removal energy is the energy lost when a particle is taken out", "[forces]") {
  // a block with a notch (surface, edge and corner particles), deformed finitely
  const double l0 = 0.001;
  Eigen::Matrix3Xd B =
      solver::fill_boxes({solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(7, 6, 5) * l0}}, l0);
  std::vector<int> keep;
  for (int i = 0; i < B.cols(); ++i)
    if (!(B(0, i) > 3 * l0 && B(2, i) > 3 * l0)) keep.push_back(i);
  Eigen::Matrix3Xd X(3, keep.size());
  for (size_t k = 0; k < keep.size(); ++k) X.col(k) = B.col(keep[k]);
  const int n = static_cast<int>(X.cols());
  const double stab = GENERATE(0.0, 3.5);
  CAPTURE(stab);
  auto model_of = [&](const Eigen::Matrix3Xd& Y) {
    solver::Model m =
        solver::build_model(Y, l0, 2.1, solver::Material{}, std::vector<std::uint8_t>(Y.cols(), 0),
                            Eigen::Matrix3Xd::Zero(3, Y.cols()));
    m.stabilisation = stab;
    return m;
  };
  const solver::Model m = model_of(X);
  const Eigen::Matrix3Xd u = test::random_field(n, 0.03 * l0, 21);
  solver::State s = solver::make_state(m);
  s.u = u;
  const double W = solver::compute_stress(m, s).elastic_energy;
  const Eigen::VectorXd R = solver::removal_energy(m, s);
  double worst = 0, scale = 0;
  int checked = 0;
  for (int i = 0; i < n; i += 7) {
    Eigen::Matrix3Xd Y(3, n - 1), v(3, n - 1);
    for (int k = 0, q = 0; k < n; ++k)
      if (k != i) Y.col(q) = X.col(k), v.col(q) = u.col(k), ++q;
    const double W1 = test::energy(model_of(Y), v);
    worst = std::max(worst, std::abs(R[i] - (W - W1)));
    scale = std::max(scale, std::abs(R[i]));
    ++checked;
  }
  INFO("worst |R_i − (W − W without i)| = " << worst << " of max R " << scale);
  REQUIRE(checked > 10);
  REQUIRE(worst < 1e-9 * scale);
}
