// The kernels' quad passes (Model::quads: four consecutive complete rows in one pass over the
// stencil, the stress across SIMD lanes) against the same passes row by row (the model with its
// quads cleared), for every model variant the linear fit has.
#include <catch2/catch.hpp>

#include "solver/kernels.hpp"
#include "test_helpers.hpp"

using namespace hmps;

namespace {

constexpr double kL0 = 0.001;

// a 14 × 9 × 13 box with a few particles taken out (rows of every length, quads broken)
solver::Model perforated_box(const solver::BuildOptions& bo = {}) {
  solver::Box b{Eigen::Vector3d::Zero(), Eigen::Vector3d(14, 9, 13) * kL0};
  const Eigen::Matrix3Xd all = solver::fill_boxes({b}, kL0);
  std::vector<int> keep;
  for (int i = 0; i < all.cols(); ++i)
    if (i % 97 != 5) keep.push_back(i);
  Eigen::Matrix3Xd X(3, keep.size());
  for (size_t k = 0; k < keep.size(); ++k) X.col(k) = all.col(keep[k]);
  std::vector<std::uint8_t> fixed(X.cols(), 0);
  for (int i = 0; i < X.cols(); ++i)
    if (X(0, i) < kL0) fixed[i] = solver::kFixX | solver::kFixY | solver::kFixZ;
  return solver::build_model(X, kL0, 2.1, solver::Material{}, fixed,
                             test::random_field(X.cols(), 1.0, 3), bo);
}

// the half y ≤ 5 l0 of a 12 × 10 × 13 box with its images in that plane
solver::Model mirrored_box() {
  solver::Box b{Eigen::Vector3d::Zero(), Eigen::Vector3d(12, 5, 13) * kL0};
  const Eigen::Matrix3Xd Xr = solver::fill_boxes({b}, kL0);
  const std::vector<solver::MirrorPlane> planes = {{1, 5 * kL0}};
  const solver::MirrorImages mi = solver::mirror_images(Xr, planes, 2.1 * kL0);
  const int nr = static_cast<int>(Xr.cols()), ng = static_cast<int>(mi.source.size());
  Eigen::Matrix3Xd X(3, nr + ng);
  X << Xr, mi.x;
  solver::Mirror mirror;
  mirror.planes = planes;
  mirror.ghosts = ng;
  mirror.source = mi.source;
  mirror.flip = mi.flip;
  solver::BuildOptions bo;
  bo.mirror = &mirror;
  std::vector<std::uint8_t> fixed(nr + ng, 0);
  for (int i = 0; i < nr; ++i)
    if (X(0, i) < kL0) fixed[i] = solver::kFixX | solver::kFixY | solver::kFixZ;
  return solver::build_model(X, kL0, 2.1, solver::Material{}, fixed,
                             test::random_field(nr + ng, 1.0, 4), bo);
}

double rel(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  return (a - b).norm() / std::max(b.norm(), 1e-300);
}

// every pass of `with` (quads marked) against the same model row by row
void check_quads(const solver::Model& with) {
  solver::Model rows = with;
  rows.quads.clear();
  const Eigen::Matrix3Xd u = test::random_field(with.n, 1e-5 * kL0, 11);
  const Eigen::Matrix3Xd v = test::random_field(with.n, 1e-3, 12);
  const Eigen::Matrix3Xd du = test::random_field(with.n, 1e-6 * kL0, 13);
  solver::State a = solver::make_state(with), b = solver::make_state(rows);
  a.u = b.u = u;
  a.v = b.v = v;
  if (with.mirrored()) solver::expand_mirror(with, a.u), solver::expand_mirror(rows, b.u);
  const solver::StressSums sa = solver::compute_stress(with, a);
  const solver::StressSums sb = solver::compute_stress(rows, b);
  CHECK(sa.elastic_energy == Approx(sb.elastic_energy).epsilon(1e-12));
  CHECK(sa.min_det == Approx(sb.min_det).epsilon(1e-14));
  CHECK(rel(a.H, b.H) < 1e-13);
  CHECK(rel(a.Q, b.Q) < 1e-13);
  if (with.stabilisation > 0) CHECK(rel(a.g, b.g) < 1e-13);
  Eigen::Matrix3Xd fa, fb;
  solver::compute_force(with, a, fa);
  solver::compute_force(rows, b, fb);
  CHECK(rel(fa, fb) < 1e-12);
  // one fused step with viscosity
  solver::StepParams p;
  p.dt = 1e-7;
  p.visc = 1e4;
  const solver::StepSums ta = solver::force_and_update(with, a, p);
  const solver::StepSums tb = solver::force_and_update(rows, b, p);
  CHECK(ta.residual2 == Approx(tb.residual2).epsilon(1e-12));
  CHECK(ta.kinetic == Approx(tb.kinetic).epsilon(1e-12));
  CHECK(rel(a.v, b.v) < 1e-12);
  CHECK(rel(a.f, b.f) < 1e-12);
  // the tangent at the reference state and at the deformed one, and the geometric product
  solver::TangentScratch sca, scb;
  Eigen::Matrix3Xd ka, kb;
  solver::tangent_product(with, solver::State{}, du, sca, ka);
  solver::tangent_product(rows, solver::State{}, du, scb, kb);
  CHECK(rel(ka, kb) < 1e-12);
  solver::compute_stress(with, a);
  solver::compute_stress(rows, b);
  solver::tangent_product(with, a, du, sca, ka);
  solver::tangent_product(rows, b, du, scb, kb);
  CHECK(rel(ka, kb) < 1e-12);
  solver::geometric_product(with, a.H, du, sca, ka);
  solver::geometric_product(rows, b.H, du, scb, kb);
  CHECK(rel(ka, kb) < 1e-12);
}

long count_quads(const solver::Model& m) {
  return std::count(m.quads.begin(), m.quads.end(), std::uint8_t{1});
}

}  // namespace

TEST_CASE("the quad passes equal the row-by-row passes", "[forces][quick]") {
  solver::Model m = perforated_box();
  // the box has runs of complete rows along z; the holes break some of them
  REQUIRE(count_quads(m) > 20);
  SECTION("plain model") { check_quads(m); }
  SECTION("local penalty") {
    m.stabilisation = 3.5;
    check_quads(m);
  }
  SECTION("bond-averaged penalty") {
    m.stabilisation = 3.5;
    m.penalty = solver::Penalty::bond;
    check_quads(m);
  }
  SECTION("stiffness factors") {
    m.stabilisation = 3.5;
    test::random_scale(m, 5);
    check_quads(m);
  }
  SECTION("mirror images") {
    solver::Model mm = mirrored_box();
    REQUIRE(count_quads(mm) > 10);
    mm.stabilisation = 3.5;
    check_quads(mm);
  }
}

TEST_CASE("a quad is four complete rows whose neighbours shift by one", "[forces][quick]") {
  const solver::Model m = perforated_box();
  int checked = 0;
  for (int i = 0; i < m.n; ++i) {
    if (m.quads[i] == 0) continue;
    REQUIRE(i / solver::kBlockSize == (i + 3) / solver::kBlockSize);
    for (int q = 0; q < 4; ++q) {
      REQUIRE(m.kind[i + q] == solver::StencilKind::full);
      for (int k = 0; k < 32; ++k)
        REQUIRE(m.neighbor[m.offset[i + q] + k] == m.neighbor[m.offset[i] + k] + q);
    }
    ++checked;
  }
  CHECK(checked == count_quads(m));
  // a particle not in a quad is not marked as one's start: the four after a start are unmarked
  for (int i = 0; i + 3 < m.n; ++i)
    if (m.quads[i])
      for (int q = 1; q < 4; ++q) CHECK(m.quads[i + q] == 0);
}
