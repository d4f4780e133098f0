// The partition of a model into slabs with halos (distributed/partition.hpp): every part's local
// model gives the owned particles' force, tangent product and block-Jacobi blocks of the whole
// model, for the fits and penalties the solver has; checked serially for 2, 3 and 5 parts.
#include <catch2/catch.hpp>

#include "distributed/partition.hpp"
#include "solver/block_jacobi.hpp"
#include "solver/quadratic.hpp"
#include "tests/solver/test_helpers.hpp"

using namespace hmps;

namespace {

// max |a − b| over the owned columns of a local field a against the whole field b, relative to
// the whole field's largest column norm
double owned_error(const distributed::Part& p, const Eigen::Matrix3Xd& a,
                   const Eigen::Matrix3Xd& b) {
  double e = 0;
  for (int k : p.owned) e = std::max(e, (a.col(k) - b.col(p.local[k])).cwiseAbs().maxCoeff());
  return e / b.colwise().norm().maxCoeff();
}

// a bar 16 × 6 × 4 with a hole through it and a tongue two particles thick at its end (partial
// rows)
solver::Model perforated_bar() {
  const double l0 = 0.001;
  const Eigen::Matrix3Xd all =
      solver::fill_boxes({{Eigen::Vector3d::Zero(), Eigen::Vector3d(16, 6, 4) * l0},
                          {Eigen::Vector3d(16, 0, 0) * l0, Eigen::Vector3d(20, 2, 4) * l0}},
                         l0);
  std::vector<int> keep;
  for (int i = 0; i < all.cols(); ++i) {
    const Eigen::Vector3d k = all.col(i) / l0;
    if (!(k[0] > 6 && k[0] < 9 && k[1] > 2 && k[1] < 4)) keep.push_back(i);
  }
  Eigen::Matrix3Xd X(3, keep.size());
  for (size_t k = 0; k < keep.size(); ++k) X.col(k) = all.col(keep[k]);
  return solver::build_model(X, l0, 2.1, solver::Material{}, std::vector<std::uint8_t>(X.cols(), 0),
                             Eigen::Matrix3Xd::Zero(3, X.cols()));
}

Eigen::Matrix3Xd gather(const distributed::Part& p, const Eigen::Matrix3Xd& u) {
  Eigen::Matrix3Xd v(3, p.local.size());
  for (size_t k = 0; k < p.local.size(); ++k) v.col(k) = u.col(p.local[k]);
  return v;
}

}  // namespace

TEST_CASE("slab owners split the particles into equal slabs along x", "[distributed]") {
  const solver::Model m = test::box_model(13, 3, 2);
  const std::vector<int> owner = distributed::slab_owners(m, 4);
  std::vector<int> count(4, 0);
  std::vector<double> lo(4, 1e9), hi(4, -1e9);
  for (int i = 0; i < m.n; ++i) {
    ++count[owner[i]];
    lo[owner[i]] = std::min(lo[owner[i]], m.X(0, i));
    hi[owner[i]] = std::max(hi[owner[i]], m.X(0, i));
  }
  for (int p = 0; p < 4; ++p) CHECK(std::abs(count[p] - m.n / 4.0) < 1);
  for (int p = 1; p < 4; ++p) CHECK(lo[p] >= hi[p - 1]);
  CHECK_THROWS_AS(distributed::slab_owners(m, 0), distributed::PartitionError);
  CHECK_THROWS_AS(distributed::slab_owners(m, m.n + 1), distributed::PartitionError);
}

TEST_CASE("local models give the whole model's owned forces and tangent", "[distributed]") {
  // a perforated bar with a thin end (partial rows, cut rows near singular), stiffness factors
  solver::Model m = perforated_bar();
  const int parts = GENERATE(2, 3, 5);
  const bool quadratic = GENERATE(false, true);
  m.stabilisation = quadratic ? 20.0 : 3.5;
  m.penalty = GENERATE(solver::Penalty::local, solver::Penalty::bond);
  if (GENERATE(false, true)) test::random_scale(m, 5);
  if (quadratic) solver::make_quadratic(m);
  for (int i = 0; i < m.n; ++i)
    if (m.X(0, i) < m.l0) m.fixed[i] = solver::kFixX | solver::kFixY | solver::kFixZ;
  CAPTURE(parts, quadratic, m.bond_penalty(), m.scale.size());
  const std::vector<int> owner = distributed::slab_owners(m, parts);
  // a finite deformation and a direction
  const Eigen::Matrix3Xd u = test::random_field(m.n, 0.02 * m.l0, 3),
                         du = test::random_field(m.n, m.l0, 4);
  solver::State s = solver::make_state(m);
  s.u = u;
  solver::compute_stress(m, s);
  Eigen::Matrix3Xd f, df;
  solver::compute_force(m, s, f);
  solver::TangentScratch sc;
  solver::tangent_product(m, s, du, sc, df);
  const Eigen::Matrix<double, 9, Eigen::Dynamic> blocks = solver::stiffness_diagonal_blocks(m);
  long owned = 0;
  for (int part = 0; part < parts; ++part) {
    const distributed::Part p = distributed::make_part(m, owner, part);
    owned += static_cast<long>(p.owned.size());
    REQUIRE(p.model.n == static_cast<int>(p.local.size()));
    CHECK(p.model.n < m.n);
    solver::State ls = solver::make_state(p.model);
    ls.u = gather(p, u);
    solver::compute_stress(p.model, ls);
    Eigen::Matrix3Xd lf, ldf;
    solver::compute_force(p.model, ls, lf);
    solver::TangentScratch lsc;
    solver::tangent_product(p.model, ls, gather(p, du), lsc, ldf);
    CHECK(owned_error(p, lf, f) < 1e-12);
    CHECK(owned_error(p, ldf, df) < 1e-12);
    const Eigen::Matrix<double, 9, Eigen::Dynamic> lb = solver::stiffness_diagonal_blocks(p.model);
    double be = 0;
    for (int k : p.owned)
      be =
          std::max(be, (lb.col(k) - blocks.col(p.local[k])).norm() / blocks.col(p.local[k]).norm());
    CHECK(be < 1e-12);
    // the reference tangent (the linear analysis's) too
    solver::tangent_product(p.model, solver::State{}, gather(p, du), lsc, ldf);
    solver::tangent_product(m, solver::State{}, du, sc, df);
    CHECK(owned_error(p, ldf, df) < 1e-12);
    solver::tangent_product(m, s, du, sc, df);
  }
  CHECK(owned == m.n);
}

TEST_CASE("a mirrored model is not partitioned", "[distributed]") {
  solver::Model m = test::box_model(6, 3, 3);
  m.mirror.planes.push_back({1, 0.0});
  CHECK_THROWS_AS(distributed::make_part(m, std::vector<int>(m.n, 0), 0),
                  distributed::PartitionError);
}
