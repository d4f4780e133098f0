// The tangent product K du and the geometric (initial-stress) product K_G du against finite
// differences of the force and of the energy, and their symmetry.
#include <catch2/catch.hpp>

#include "solver/kernels.hpp"
#include "solver/quadratic.hpp"
#include "test_helpers.hpp"

using namespace hmps;

namespace {

// a random symmetric stress per particle [Pa], 9×n column-major
solver::TensorField random_stress(int n, unsigned seed) {
  const Eigen::Matrix3Xd a = test::random_field(n, 1e8, seed),
                         b = test::random_field(n, 1e8, seed + 1);
  solver::TensorField S(9, n);
  for (int i = 0; i < n; ++i) {
    Eigen::Matrix3d s;
    s << a(0, i), b(0, i), b(1, i), b(0, i), a(1, i), b(2, i), b(1, i), b(2, i), a(2, i);
    Eigen::Map<Eigen::Matrix3d>(S.data() + 9 * i) = s;
  }
  return S;
}

// the initial-stress energy of the stress field S at displacement u:
// W_S = Σ_i V ½ tr(H_i S_i H_iᵀ) [J], whose Hessian is K_G
double initial_stress_energy(const solver::Model& m, const solver::TensorField& S,
                             const Eigen::Matrix3Xd& u) {
  solver::State s = solver::make_state(m);
  s.u = u;
  solver::compute_stress(m, s);
  double w = 0;
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Map<const Eigen::Matrix3d> H(s.H.data() + 9 * i), Si(S.data() + 9 * i);
    w += 0.5 * m.volume * (H * Si * H.transpose()).trace();
  }
  return w;
}

}  // namespace

TEST_CASE("tangent product equals the finite-difference derivative of the force", "[newton]") {
  solver::Model m = test::box_model(7, 6, 5);
  m.stabilisation = GENERATE(0.0, 1.5);
  m.penalty = GENERATE(solver::Penalty::local, solver::Penalty::bond);
  if (GENERATE(false, true)) test::random_scale(m, 13);
  // a finite deformation, and the reference state (the linear analysis's fast path)
  const bool deformed = GENERATE(true, false);
  CAPTURE(m.stabilisation, m.scale.size(), deformed, m.bond_penalty());
  solver::State s = solver::make_state(m);
  if (deformed) s.u = test::random_field(m.n, 0.03 * m.l0, 9);
  const Eigen::Matrix3Xd du = test::random_field(m.n, m.l0, 10);
  solver::compute_stress(m, s);
  solver::TangentScratch scratch;
  Eigen::Matrix3Xd df, fp, fm;
  solver::tangent_product(m, s, du, scratch, df);
  const double h = 1e-7;
  solver::State t = s;
  t.u = s.u + h * du;
  solver::compute_stress(m, t);
  solver::compute_force(m, t, fp);
  t.u = s.u - h * du;
  solver::compute_stress(m, t);
  solver::compute_force(m, t, fm);
  const Eigen::Matrix3Xd fd = (fp - fm) / (2 * h);
  INFO("max |df - fd| = " << (df - fd).cwiseAbs().maxCoeff()
                          << ", max |fd| = " << fd.cwiseAbs().maxCoeff());
  REQUIRE((df - fd).cwiseAbs().maxCoeff() < 1e-6 * fd.cwiseAbs().maxCoeff());
}

TEST_CASE("the tangent stiffness is symmetric", "[newton]") {
  solver::Model m = test::box_model(6, 5, 5);
  m.stabilisation = GENERATE(0.0, 1.5);
  m.penalty = GENERATE(solver::Penalty::local, solver::Penalty::bond);
  if (GENERATE(false, true)) test::random_scale(m, 14);
  solver::State s = solver::make_state(m);
  s.u = test::random_field(m.n, 0.03 * m.l0, 2);
  solver::compute_stress(m, s);
  const Eigen::Matrix3Xd a = test::random_field(m.n, 1.0, 3), b = test::random_field(m.n, 1.0, 4);
  solver::TangentScratch scratch;
  Eigen::Matrix3Xd ka, kb;
  solver::tangent_product(m, s, a, scratch, ka);
  solver::tangent_product(m, s, b, scratch, kb);
  const double ab = (b.array() * ka.array()).sum(), ba = (a.array() * kb.array()).sum();
  REQUIRE(ab == Approx(ba).epsilon(1e-10));
}

TEST_CASE("the geometric product is the Hessian of the initial-stress energy", "[newton][quick]") {
  solver::Model m = test::box_model(6, 5, 4);
  m.stabilisation = GENERATE(0.0, 1.5);  // the penalty is not part of K_G
  CAPTURE(m.stabilisation);
  const solver::TensorField S = random_stress(m.n, 21);
  const Eigen::Matrix3Xd u = test::random_field(m.n, 0.01 * m.l0, 22);
  const Eigen::Matrix3Xd du = test::random_field(m.n, 0.01 * m.l0, 23);
  solver::TangentScratch scratch;
  Eigen::Matrix3Xd gu;
  solver::geometric_product(m, S, u, scratch, gu);
  // W_S is quadratic in u: its gradient is K_G u = −V (geometric product of u), so the central
  // difference along du is exact up to round-off for any step
  const double h = 0.5;
  const double fd =
      (initial_stress_energy(m, S, u + h * du) - initial_stress_energy(m, S, u - h * du)) / (2 * h);
  const double analytic = -m.volume * (du.array() * gu.array()).sum();
  INFO("analytic " << analytic << ", finite difference " << fd);
  REQUIRE(analytic == Approx(fd).epsilon(1e-9));
  // and the second difference gives the quadratic form du K_G du
  Eigen::Matrix3Xd gdu;
  solver::geometric_product(m, S, du, scratch, gdu);
  const double w0 = initial_stress_energy(m, S, u);
  const double second =
      (initial_stress_energy(m, S, u + h * du) - 2 * w0 + initial_stress_energy(m, S, u - h * du)) /
      (h * h);
  REQUIRE(-m.volume * (du.array() * gdu.array()).sum() == Approx(second).epsilon(1e-8));
}

TEST_CASE("the geometric stiffness is symmetric and linear in the stress", "[newton][quick]") {
  const solver::Model m = test::box_model(5, 5, 4);
  const solver::TensorField S1 = random_stress(m.n, 31), S2 = random_stress(m.n, 33);
  const Eigen::Matrix3Xd a = test::random_field(m.n, 1.0, 35), b = test::random_field(m.n, 1.0, 36);
  solver::TangentScratch scratch;
  Eigen::Matrix3Xd ka, kb, k1, k2, k12;
  solver::geometric_product(m, S1, a, scratch, ka);
  solver::geometric_product(m, S1, b, scratch, kb);
  const double ab = (b.array() * ka.array()).sum(), ba = (a.array() * kb.array()).sum();
  REQUIRE(ab == Approx(ba).epsilon(1e-10));
  solver::geometric_product(m, S2, a, scratch, k2);
  const solver::TensorField S12 = 2 * S1 - 3 * S2;
  solver::geometric_product(m, S12, a, scratch, k12);
  k1 = ka;
  REQUIRE((k12 - (2 * k1 - 3 * k2)).cwiseAbs().maxCoeff() <= 1e-9 * k12.cwiseAbs().maxCoeff());
}

TEST_CASE("a static state and an empty reference state give the same products", "[newton]") {
  // a stabilised block with surface particles, linear and quadratic fit
  const double l0 = 0.001;
  const Eigen::Matrix3Xd X =
      solver::fill_boxes({solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(6, 5, 4) * l0}}, l0);
  solver::Model m =
      solver::build_model(X, l0, 2.1, solver::Material{}, std::vector<std::uint8_t>(X.cols(), 0),
                          Eigen::Matrix3Xd::Zero(3, X.cols()));
  m.stabilisation = solver::kDefaultStabilisation;
  if (GENERATE(false, true)) solver::make_quadratic(m);
  CAPTURE(m.quadratic());
  const Eigen::Matrix3Xd du = test::random_field(m.n, 1e-3 * l0, 5);
  // the reference tangent: a zero-filled dynamic state, a static state, and an empty state
  solver::State dynamic = solver::make_state(m);
  solver::State statics = solver::make_state(m, solver::Motion::statics);
  REQUIRE(statics.v.size() == 0);
  REQUIRE(statics.f.size() == 0);
  solver::compute_stress(m, dynamic);
  solver::compute_stress(m, statics);
  solver::TangentScratch sc;
  Eigen::Matrix3Xd a, b, c;
  solver::tangent_product(m, dynamic, du, sc, a);
  solver::tangent_product(m, statics, du, sc, b);
  solver::tangent_product(m, solver::State{}, du, sc, c);
  REQUIRE(a.norm() > 0);
  REQUIRE((a - b).norm() == 0);
  REQUIRE((a - c).norm() == 0);
  // deformed: the static state's stresses are the dynamic state's
  dynamic.u = statics.u = test::random_field(m.n, 1e-3 * l0, 6);
  solver::compute_stress(m, dynamic);
  solver::compute_stress(m, statics);
  REQUIRE((dynamic.H - statics.H).norm() == 0);
  // the static state's Q has the stress columns only; the dynamic one's velocity rows are zero
  REQUIRE(statics.Q.rows() == 12);
  REQUIRE(dynamic.Q.rows() == 16);
  REQUIRE((dynamic.Q.topRows(12) - statics.Q).norm() == 0);
  REQUIRE(dynamic.Q.bottomRows(4).norm() == 0);
  // a time step needs velocities
  solver::StepParams p;
  REQUIRE_THROWS_AS(solver::force_and_update(m, statics, p), std::logic_error);
}
