// The quadratic-fit model (solver/quadratic.hpp): exactness of the fit, the voxel energy of a
// bending field, forces and tangent against finite differences, invariants.
#include <Eigen/Dense>
#include <catch2/catch.hpp>
#include <cmath>

#include "solver/newton.hpp"
#include "solver/quadratic.hpp"
#include "test_helpers.hpp"

using namespace hmps;

namespace {

solver::Model quadratic_box(int nx, int ny, int nz, double c) {
  solver::Model m = test::box_model(nx, ny, nz);
  m.stabilisation = c;
  solver::make_quadratic(m);
  return m;
}

// u_a = B_abc x_b x_c + L_ab x_b: its gradient and its Hessian coefficients at x
struct QuadraticField {
  double B[3][3][3] = {};
  Eigen::Matrix3d L = Eigen::Matrix3d::Zero();
  Eigen::Vector3d at(const Eigen::Vector3d& x) const {
    Eigen::Vector3d u = L * x;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int c = 0; c < 3; ++c) u[a] += B[a][b][c] * x[b] * x[c];
    return u;
  }
  Eigen::Matrix3d gradient(const Eigen::Vector3d& x) const {
    Eigen::Matrix3d G = L;
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b)
        for (int c = 0; c < 3; ++c) G(a, b) += (B[a][b][c] + B[a][c][b]) * x[c];
    return G;
  }
  double second(int a, int b, int c) const { return B[a][b][c] + B[a][c][b]; }  // u_a,bc
};

QuadraticField random_quadratic(unsigned seed, bool no_zz_yy = false) {
  QuadraticField q;
  const Eigen::Matrix3Xd r = test::random_field(12, 1.0, seed);
  int k = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b)
      for (int c = b; c < 3; ++c, ++k) {
        if (no_zz_yy && b == c && b > 0) continue;  // across a thin sheet: unresolvable
        q.B[a][b][c] = 30 * r(k % 3, k / 3);
      }
  q.L = 0.01 * test::random_field(3, 1.0, seed + 1);
  return q;
}

}  // namespace

TEST_CASE("the quadratic fit is exact for quadratic fields, at the surfaces too", "[quadratic]") {
  const bool sheet = GENERATE(false, true);  // a 6 × 5 × 4 block, or a sheet two particles thick
  CAPTURE(sheet);
  solver::Model m = quadratic_box(6, 5, sheet ? 2 : 4, 0);
  if (sheet)
    REQUIRE(m.quad.unresolved > 0);  // z² is not resolved across two layers
  else
    REQUIRE(m.quad.unresolved == 0);
  const QuadraticField q = random_quadratic(3, sheet);
  solver::State s = solver::make_state(m);
  for (int i = 0; i < m.n; ++i) s.u.col(i) = 1e-6 * q.at(m.X.col(i));
  solver::compute_stress(m, s);
  double worst_h = 0, worst_c = 0, scale = 0;
  // coefficient m of x², y², z², xy, xz, yz: c = u_a,bb / 2 on the diagonal, u_a,bd off it
  const int pairs[6][2] = {{0, 0}, {1, 1}, {2, 2}, {0, 1}, {0, 2}, {1, 2}};
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Map<const Eigen::Matrix3d> H(s.H.data() + 9 * i);
    worst_h = std::max(worst_h, (H - 1e-6 * q.gradient(m.X.col(i))).cwiseAbs().maxCoeff());
    scale = std::max(scale, 1e-6 * q.gradient(m.X.col(i)).cwiseAbs().maxCoeff());
    for (int mono = 0; mono < 6; ++mono)
      for (int a = 0; a < 3; ++a) {
        const int b = pairs[mono][0], d = pairs[mono][1];
        const double exact = 1e-6 * q.second(a, b, d) * (b == d ? 0.5 : 1.0);
        if (sheet && b == d && b > 0) continue;  // unresolved, not fitted
        worst_c = std::max(worst_c, std::abs(s.Hc(3 * mono + a, i) - exact));
      }
  }
  INFO("max |H - grad u| = " << worst_h << " (scale " << scale << "), max coefficient error "
                             << worst_c);
  REQUIRE(scale > 0);
  REQUIRE(worst_h < 1e-9 * scale);
  REQUIRE(worst_c < 1e-9 * 1e-6 * 30);
}

TEST_CASE("a bending field's energy is the exact integral over the voxels", "[quadratic]") {
  // u_x = −κ x z, u_z = κ x² / 2 about the mid-plane: ε_xx = −κ z varies linearly across each
  // voxel, so a one-point rule gives (1 − 1/t²) of the integral for t particles across
  const int t = GENERATE(2, 3, 5);
  CAPTURE(t);
  const double kappa = 1e-4, l0 = 0.001;
  solver::Model m = quadratic_box(12, t, t, solver::kQuadraticStabilisation);
  solver::Model lin = test::box_model(12, t, t);
  const double zc = 0.5 * t * l0;
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, m.n);
  for (int i = 0; i < m.n; ++i) {
    const double x = m.X(0, i), z = m.X(2, i) - zc;
    u(0, i) = -kappa * x * z;
    u(2, i) = 0.5 * kappa * x * x;
  }
  // ∫ ½ M ε_xx² dV over the box (ε_xx the only small-strain component): M = λ + 2μ where the
  // member resolves its own thickness, E where it is two particles thick in y and z, whose
  // energy is condensed to plane stress across both (QuadraticFit::thin: σ_yy = σ_zz = 0, the
  // transverse strains free)
  const double youngs = m.mu * (3 * m.lambda + 2 * m.mu) / (m.lambda + m.mu);
  const double modulus = t == 2 ? youngs : m.lambda + 2 * m.mu;
  const double exact =
      0.5 * modulus * kappa * kappa * (12 * l0) * (t * l0) * std::pow(t * l0, 3) / 12;
  const double w_quad = test::energy(m, u), w_lin = test::energy(lin, u);
  INFO("quadratic fit / exact = " << w_quad / exact << ", linear fit / exact = " << w_lin / exact);
  // the Green strain's quadratic terms are of relative order κ l ≈ 1e-6
  REQUIRE(std::abs(w_quad / exact - 1) < 1e-5);
  // the one-point rule's deficit (of the linear model's own, laterally held energy)
  REQUIRE(w_lin / (exact * (m.lambda + 2 * m.mu) / modulus) < 1 - 0.5 / (t * t));
  for (int i = 0; i < m.n; ++i) REQUIRE(m.quad.thin[i] == (t == 2 ? 0b110 : 0));
}

TEST_CASE(
    "quadratic fit: force is the negative gradient of the energy, the tangent its "
    "derivative",
    "[quadratic]") {
  solver::Model m = quadratic_box(7, 5, 4, GENERATE(0.0, solver::kQuadraticStabilisation));
  const bool scaled = GENERATE(false, true);  // per-particle stiffness factors
  if (scaled) test::random_scale(m, 12);
  CAPTURE(m.stabilisation, scaled);
  const Eigen::Matrix3Xd u = test::random_field(m.n, 0.02 * m.l0, 11);
  const test::GradientCheck g = test::force_gradient_check(m, u, 3);
  INFO("worst |V f + dW/du| = " << g.worst << ", max |dW/du| = " << g.scale);
  REQUIRE(g.scale > 0);
  REQUIRE(g.worst < 1e-6 * g.scale);

  // the tangent at u against central differences of the force
  solver::State s = solver::make_state(m);
  s.u = u;
  solver::compute_stress(m, s);
  const Eigen::Matrix3Xd du = test::random_field(m.n, 1.0, 4);
  solver::TangentScratch sc;
  Eigen::Matrix3Xd df;
  solver::tangent_product(m, s, du, sc, df);
  const double h = 1e-5 * m.l0;
  const Eigen::Matrix3Xd fd = (test::force(m, u + h * du) - test::force(m, u - h * du)) / (2 * h);
  INFO("|df - fd| / |fd| = " << (df - fd).norm() / fd.norm());
  REQUIRE((df - fd).norm() < 1e-6 * fd.norm());
}

TEST_CASE(
    "quadratic fit: rigid motions cost nothing, internal forces have no net force or "
    "moment",
    "[quadratic]") {
  solver::Model m = quadratic_box(6, 5, 3, solver::kQuadraticStabilisation);
  // a finite rotation and translation
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  Eigen::Matrix3Xd u(3, m.n);
  for (int i = 0; i < m.n; ++i) u.col(i) = (R - Eigen::Matrix3d::Identity()) * m.X.col(i);
  u.colwise() += Eigen::Vector3d(0.3, -0.1, 0.2) * m.l0;
  const double w_rigid = test::energy(m, u);
  const double w_strain = test::energy(m, test::random_field(m.n, 0.01 * m.l0, 2));
  INFO("rigid " << w_rigid << " J against " << w_strain << " J for a 1 % random field");
  REQUIRE(std::abs(w_rigid) < 1e-12 * w_strain);

  const Eigen::Matrix3Xd q = test::random_field(m.n, 0.05 * m.l0, 5);
  const test::Resultant r = test::resultant(m, q, test::force(m, q));
  REQUIRE(r.force.norm() < 1e-12 * r.scale);
  REQUIRE(r.moment.norm() < 1e-12 * r.scale_moment);
}

TEST_CASE("quadratic fit: Newton-CG solves a clamped member with every preconditioner",
          "[quadratic]") {
  solver::Model m = quadratic_box(20, 3, 3, solver::kQuadraticStabilisation);
  for (int i = 0; i < m.n; ++i) {
    if (m.X(0, i) < m.l0) m.fixed[i] = 7;
    if (m.X(0, i) > 19 * m.l0) m.load(2, i) = -1.0;
  }
  const auto pre = GENERATE(solver::Preconditioner::block_jacobi, solver::Preconditioner::none);
  solver::State s = solver::make_state(m);
  solver::NewtonOptions o;
  o.linear = true;
  o.tolerance = 1e-10;
  o.preconditioner = pre;
  const solver::StaticResult r = solver::solve_newton(m, s, o);
  INFO(r.message);
  REQUIRE(r.stop == solver::Stop::converged);
  // equilibrium of the linear model: K u = f_ext on the free components
  solver::State ref = solver::make_state(m);
  solver::compute_stress(m, ref);
  solver::TangentScratch sc;
  Eigen::Matrix3Xd ku;
  solver::tangent_product(m, ref, s.u, sc, ku);
  Eigen::Matrix3Xd res = m.volume * ku + m.load;
  solver::zero_fixed(m, res);
  REQUIRE(res.norm() < 1e-8 * m.load.norm());
}

TEST_CASE("quadratic fit: thin members in bending against continuum FE of the same voxels",
          "[quadratic]") {
  // members t × t × 10 t particles (l0 = 0.01 m, steel), the first layer clamped, 1 kN in −z
  // on the last; compliance of CalculiX C3D20R on the same voxels with the same placement
  // (`hmps verify --thin-members --json`, CalculiX 2.20): the linear model is 12 % / 9 % too
  // stiff at t = 3 / 4 (table in docs/results.md), the quadratic fit within 2 %
  struct Ref {
    int t;
    double fe;
    double tol;
  };
  const Ref ref =
      GENERATE(Ref{2, 0.7527044, 0.11}, Ref{3, 0.5442341, 0.025}, Ref{4, 0.4246877, 0.025});
  CAPTURE(ref.t);
  const double l0 = 0.01;
  const int t = ref.t, nx = 10 * t;
  solver::Model m = test::box_model(nx, t, t, l0);
  for (int i = 0; i < m.n; ++i) {
    if (m.X(0, i) < l0) m.fixed[i] = 7;
    if (m.X(0, i) > (nx - 1) * l0) m.load(2, i) = -1000.0 / (t * t);
  }
  auto compliance = [&](solver::Model model) {
    solver::State s = solver::make_state(model);
    solver::NewtonOptions o;
    o.linear = true;
    o.tolerance = 1e-10;
    REQUIRE(solver::solve_newton(model, s, o).stop == solver::Stop::converged);
    return (model.load.array() * s.u.array()).sum();
  };
  solver::Model lin = m;
  lin.stabilisation = solver::kDefaultStabilisation;
  m.stabilisation = solver::kQuadraticStabilisation;
  solver::make_quadratic(m);
  const double q = compliance(m) / ref.fe, l = compliance(lin) / ref.fe;
  INFO("hmps / FE: quadratic fit " << q << ", linear model " << l);
  REQUIRE(std::abs(q - 1) < ref.tol);
  if (t >= 3) REQUIRE(std::abs(l - 1) > 0.08);  // the case discriminates
}

TEST_CASE("quadratic fit: complete stencils' shared weights give the per-entry result",
          "[quadratic]") {
  solver::Model m = quadratic_box(10, 10, 9, solver::kQuadraticStabilisation);
  long full = 0, shared = 0;
  for (int i = 0; i < m.n; ++i)
    full += m.kind[i] == solver::StencilKind::full, shared += m.quad.shared_rev[i];
  REQUIRE(full > 0);
  REQUIRE(shared > 0);
  solver::Model plain = m;  // the same weights, read per entry
  plain.quad.full.resize(9, 0);
  plain.quad.shared_rev.clear();
  const Eigen::Matrix3Xd u = test::random_field(m.n, 0.02 * m.l0, 3);
  const Eigen::Matrix3Xd a = test::force(m, u), b = test::force(plain, u);
  REQUIRE((a - b).norm() < 1e-12 * b.norm());
}

TEST_CASE("a member two particles thick bends as FE of its voxels does", "[quadratic][physics]") {
  // the thin-member study's member (`hmps verify --thin-members`): 20 × 2 × 2 particles,
  // l0 = 0.01 m, the first layer fixed, 1 kN in −z over the last; CalculiX C3D20R of the same
  // voxels with the same placement: C = 0.7527044 J (2026-12-16). Measured 1.041 × that with the
  // plane-stress condensation across the member, 0.898 × without it (the transverse strains
  // held across two layers: about 1 / (1 − ν²) too stiff)
  const double l0 = 0.01, fe = 0.7527044;
  const Eigen::Matrix3Xd X =
      solver::fill_boxes({{Eigen::Vector3d::Zero(), Eigen::Vector3d(20, 2, 2) * l0}}, l0);
  std::vector<std::uint8_t> fixed(X.cols(), 0);
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, X.cols());
  for (int i = 0; i < X.cols(); ++i) {
    if (X(0, i) < l0) fixed[i] = solver::kFixX | solver::kFixY | solver::kFixZ;
    if (X(0, i) > 19 * l0) load(2, i) = -1000.0 / 4;
  }
  solver::Model m = solver::build_model(X, l0, 2.1, solver::Material{}, fixed, load);
  m.stabilisation = solver::kQuadraticStabilisation;
  solver::make_quadratic(m);
  solver::State st = solver::make_state(m);
  solver::NewtonOptions o;
  o.linear = true;
  o.tolerance = 1e-10;
  REQUIRE(solver::solve_newton(m, st, o).stop == solver::Stop::converged);
  const double ratio = (m.load.array() * st.u.array()).sum() / fe;
  INFO("hmps / FE = " << ratio);
  REQUIRE(ratio > 0.97);
  REQUIRE(ratio < 1.06);
}
