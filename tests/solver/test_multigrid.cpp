// The multigrid preconditioner: a symmetric positive definite cycle, the same equilibrium as
// block Jacobi in far fewer CG iterations, slow growth with the particle count, thin bodies.
#include <omp.h>

#include <Eigen/Eigenvalues>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <string>

#include "analysis/analysis.hpp"
#include "solver/block_jacobi.hpp"
#include "solver/cg.hpp"
#include "solver/lattice.hpp"
#include "solver/multigrid.hpp"
#include "solver/newton.hpp"
#include "test_helpers.hpp"

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

namespace {

// a cantilever box clamped at x = 0 with a tip load in −z
Model clamped_box(int nx, int ny, int nz, double stab = kDefaultStabilisation) {
  Model m = hmps::test::box_model(nx, ny, nz);
  for (int i = 0; i < m.n; ++i) {
    if (m.X(0, i) < 2e-3) m.fixed[i] = kFixX | kFixY | kFixZ;
    if (m.X(0, i) > (nx - 1) * 1e-3) m.load(2, i) = -1.0;
  }
  m.stabilisation = stab;
  return m;
}

PreparedCase cantilever(const std::string& file) {
  AnalysisCase spec = load_case(std::string(HMPS_CASES_DIR) + "/" + file);
  spec.stabilisation = kDefaultStabilisation;
  return prepare_case(spec);
}

}  // namespace

TEST_CASE("the V- and W-cycles are symmetric positive definite operators", "[multigrid]") {
  const MultigridCycle cycle = GENERATE(MultigridCycle::v, MultigridCycle::w);
  const int fine_degree = GENERATE(1, 2);  // the fine level's smoother: the default, Chebyshev
  CAPTURE(cycle == MultigridCycle::w ? "W" : "V", fine_degree);
  const Model m = clamped_box(40, 8, 8);
  MultigridOptions o;
  o.cycle = cycle;
  o.fine_smoothing_degree = fine_degree;
  Multigrid mg(m, block_jacobi_inverse(m), o);
  const MultigridInfo info = mg.info();
  REQUIRE(info.cycle == cycle);
  REQUIRE(info.particles.size() >= 3);  // a W-cycle visits a level above the one above the coarsest
  for (size_t l = 1; l < info.particles.size(); ++l)
    REQUIRE(info.particles[l] * 4 < info.particles[l - 1]);
  // at a deformed state too: the coarse levels follow the restricted deformation
  for (double amp : {0.0, 2e-3}) {
    State st = make_state(m);
    st.u = amp * hmps::test::random_field(m.n, 1e-3, 3);
    for (int i = 0; i < m.n; ++i) st.u(2, i) += amp * m.X(0, i) * m.X(0, i) * 5;
    zero_fixed(m, st.u);
    compute_stress(m, st);
    mg.update(st);
    Eigen::Matrix3Xd x = hmps::test::random_field(m.n, 1, 1),
                     y = hmps::test::random_field(m.n, 1, 2);
    zero_fixed(m, x);
    zero_fixed(m, y);
    Eigen::Matrix3Xd mx(3, m.n), my(3, m.n), work;
    mg.apply(x, mx, work);
    mg.apply(y, my, work);
    const double xy = (x.array() * my.array()).sum(), yx = (y.array() * mx.array()).sum();
    INFO("amplitude " << amp << ": x.My " << xy << ", y.Mx " << yx);
    REQUIRE(std::abs(xy - yx) < 1e-9 * std::sqrt(std::abs((x.array() * mx.array()).sum()) *
                                                 std::abs((y.array() * my.array()).sum())));
    REQUIRE((x.array() * mx.array()).sum() > 0);
    REQUIRE((y.array() * my.array()).sum() > 0);
  }
}

TEST_CASE("the V-cycle is the same operator to the bit on one thread and on all", "[multigrid]") {
  // large enough for the restriction's scatter to run its colours in parallel (16,384 rows)
  const Model m = clamped_box(48, 20, 20);
  Multigrid mg(m, block_jacobi_inverse(m));
  REQUIRE(mg.info().scatter_colours.size() >= 2);
  REQUIRE(mg.info().scatter_colours[0] >= 2);  // the fine level's scatter is coloured
  State st = make_state(m, Motion::statics);
  st.u = 1e-3 * hmps::test::random_field(m.n, 1e-3, 3);
  zero_fixed(m, st.u);
  compute_stress(m, st);
  Eigen::Matrix3Xd x = hmps::test::random_field(m.n, 1, 1), mx, mx1, work;
  zero_fixed(m, x);
  mg.update(st);
  mg.apply(x, mx, work);
  const int threads = omp_get_max_threads();
  omp_set_num_threads(1);
  mg.update(st);
  mg.apply(x, mx1, work);
  omp_set_num_threads(threads);
  INFO(threads << " threads");
  REQUIRE(mx.allFinite());
  REQUIRE((mx1 - mx).cwiseAbs().maxCoeff() == 0);
}

TEST_CASE("multigrid reaches the block-Jacobi equilibrium in a fraction of the CG iterations",
          "[multigrid]") {
  // the fine level's smoother: Chebyshev of degree 2, and the default one damped block-Jacobi
  // step, which takes more CG iterations for half the fine products per cycle
  long its[2][2] = {{0, 0}, {0, 0}};
  int k = 0;
  for (const char* file : {"cantilever_L0.16_l0_0.004.json", "cantilever_L0.16_l0_0.002.json"}) {
    const PreparedCase pc = cantilever(file);
    const Model& m = pc.cm.model;
    NewtonOptions bj;
    bj.preconditioner = Preconditioner::block_jacobi;
    bj.tolerance = 1e-8;
    State b = make_state(m);
    NewtonStats sb;
    REQUIRE(solve_newton(m, b, bj, &sb).stop == Stop::converged);
    for (int degree : {2, 1}) {
      NewtonOptions mg;
      mg.preconditioner = Preconditioner::multigrid;
      mg.multigrid.min_particles = 0;  // the 1,100-particle case too
      mg.multigrid.fine_smoothing_degree = degree;
      mg.tolerance = 1e-8;
      State a = make_state(m);
      NewtonStats sa;
      REQUIRE(solve_newton(m, a, mg, &sa).stop == Stop::converged);
      INFO(file << ", fine smoother degree " << degree << ": CG iterations multigrid "
                << sa.cg_iterations << ", block Jacobi " << sb.cg_iterations);
      REQUIRE((a.u - b.u).norm() < 1e-6 * b.u.norm());
      // measured: 38 / 46 (degree 2) and 49 / 53 (degree 1) against 196 / 447
      REQUIRE(sa.cg_iterations * (degree == 2 ? 4 : 3) < sb.cg_iterations);
      its[degree - 1][k] = sa.cg_iterations;
    }
    // one smoothing step pays only while it takes fewer than 5/3 × the CG iterations: a cycle
    // and the CG product take 3 fine products instead of 5
    REQUIRE(3 * its[0][k] < 5 * its[1][k]);
    ++k;
  }
  // 8× the particles: block Jacobi's count doubles (measured 196 → 447), multigrid's barely grows
  for (int d = 0; d < 2; ++d) {
    INFO("fine smoother degree " << d + 1 << ": multigrid CG iterations " << its[d][0] << " → "
                                 << its[d][1]);
    REQUIRE(its[d][1] < 1.5 * its[d][0]);
  }
}

TEST_CASE("the smoother's bound lies above λmax(D⁻¹K) and near it", "[multigrid]") {
  // λmax of the fine level by 60 Lanczos steps (CG preconditioned with D⁻¹ from the same start
  // as the hierarchy's 8): the bound 1.1 × the 8-step estimate must lie above it (a smoother
  // whose bound falls short can make the V-cycle indefinite) and within 10 % of it. Measured:
  // 8 steps reach 0.995 and 0.986 of λmax on these boxes, where the 12-step power iteration
  // that the estimate replaced reached 0.84 and 0.75 (× 1.25: below λmax on the larger one)
  for (int scale : {1, 2}) {
    const Model m = clamped_box(40 * scale, 8 * scale, 8 * scale);
    CAPTURE(m.n);
    const std::vector<SymBlock> dinv = block_jacobi_inverse(m);
    const MultigridInfo info = Multigrid(m, dinv).info();
    TangentScratch sc;
    const State ref;
    Eigen::Matrix3Xd r(3, m.n), z(3, m.n), p, q;
    auto precondition = [&] {
      for (int i = 0; i < m.n; ++i) z.col(i) = dinv[i] * r.col(i);
      zero_fixed(m, z);
    };
    for (int i = 0; i < m.n; ++i)
      r.col(i) = Eigen::Vector3d(std::sin(1.3 * i + 0.2), std::cos(0.7 * i), std::sin(2.9 * i + 1));
    zero_fixed(m, r);
    precondition();
    p = z;
    double rz = (r.array() * z.array()).sum();
    const int k = 60;
    Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
    double a_prev = 1, b_prev = 0;
    for (int j = 0; j < k; ++j) {
      tangent_product(m, ref, p, sc, q);
      q *= -m.volume;
      zero_fixed(m, q);
      const double a = rz / (p.array() * q.array()).sum();
      r -= a * q;
      precondition();
      const double rz1 = (r.array() * z.array()).sum(), b = rz1 / rz;
      T(j, j) = 1 / a + (j > 0 ? b_prev / a_prev : 0.0);
      if (j + 1 < k) T(j, j + 1) = T(j + 1, j) = std::sqrt(b) / a;
      p = z + b * p;
      rz = rz1, a_prev = a, b_prev = b;
    }
    const double top = Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T, Eigen::EigenvaluesOnly)
                           .eigenvalues()[k - 1];
    INFO("bound " << info.lmax[0] << ", λmax " << top);
    REQUIRE(info.lmax[0] > top);
    REQUIRE(info.lmax[0] <= 1.1 * top * (1 + 1e-9));  // a Ritz value never exceeds λmax
  }
}

TEST_CASE("a sparse body in a large box gets the hierarchy it gets packed close", "[multigrid]") {
  // two clamped bars, 32 l0 apart (coarse sites in a dense array over their bounding box) and
  // 2,048 l0 apart (the first coarse level's box 40 × larger than its sites: a hash map), the
  // far pair ordered and coarsened alike (offsets of 4 k l0); the V-cycles agree to the
  // positions' round-off
  const double l0 = 1e-3;
  auto pair = [&](int gap) {
    std::vector<Box> boxes;
    for (int b = 0; b < 2; ++b) {
      const double x0 = b * (24 + gap) * l0;
      boxes.push_back({Eigen::Vector3d(x0, 0, 0), Eigen::Vector3d(x0 + 24 * l0, 8 * l0, 8 * l0)});
    }
    const Eigen::Matrix3Xd X = fill_boxes(boxes, l0);
    std::vector<std::uint8_t> fixed(X.cols(), 0);
    for (int i = 0; i < X.cols(); ++i)
      if (std::fmod(X(0, i), (24 + gap) * l0) < l0) fixed[i] = kFixX | kFixY | kFixZ;
    Model m = build_model(X, l0, 2.1, Material{}, fixed, Eigen::Matrix3Xd::Zero(3, X.cols()));
    m.stabilisation = kDefaultStabilisation;
    return m;
  };
  const Model near = pair(32), far = pair(2048);
  REQUIRE(near.n == far.n);
  Multigrid a(near, block_jacobi_inverse(near)), b(far, block_jacobi_inverse(far));
  const MultigridInfo ia = a.info(), ib = b.info();
  REQUIRE(ia.particles.size() >= 3);
  REQUIRE(ia.particles == ib.particles);
  for (size_t l = 0; l + 1 < ia.particles.size(); ++l) REQUIRE(ia.hashed_sites[l] == 0);
  REQUIRE(ib.hashed_sites[0] == 1);
  Eigen::Matrix3Xd x = hmps::test::random_field(near.n, 1, 4), ma, mb, work;
  zero_fixed(near, x);
  State st = make_state(near, Motion::statics);
  a.update(st);
  b.update(st);
  a.apply(x, ma, work);
  b.apply(x, mb, work);
  REQUIRE(ma.allFinite());
  REQUIRE((ma - mb).cwiseAbs().maxCoeff() < 1e-8 * ma.cwiseAbs().maxCoeff());
}

TEST_CASE("a plate too thin to coarsen in thickness is semi-coarsened in its plane",
          "[multigrid][slow]") {
  // two particles thick: the 2× coarser lattice would be one layer (singular moment matrices)
  const Model m = clamped_box(36, 20, 2);
  Multigrid probe(m, block_jacobi_inverse(m));
  const MultigridInfo info = probe.info();
  REQUIRE(info.particles.size() >= 2);
  REQUIRE(info.particles[1] == 18 * 10 * 2);
  NewtonOptions mg, bj;
  mg.multigrid.min_particles = 0;
  bj.preconditioner = Preconditioner::block_jacobi;
  State a = make_state(m), b = make_state(m);
  NewtonStats sa, sb;
  REQUIRE(solve_newton(m, a, mg, &sa).stop == Stop::converged);
  REQUIRE(solve_newton(m, b, bj, &sb).stop == Stop::converged);
  INFO("CG iterations multigrid " << sa.cg_iterations << ", block Jacobi " << sb.cg_iterations);
  REQUIRE((a.u - b.u).norm() < 1e-5 * b.u.norm());
  REQUIRE(sa.cg_iterations * 4 < sb.cg_iterations);
}

TEST_CASE("on a thin plate the W-cycle needs fewer CG iterations than the V-cycle", "[multigrid]") {
  // a plate eight particles thick on four clamped corner patches under a load on its top layer:
  // its coarse levels are sheets two particles thick, too stiff in bending (a rediscretised
  // plate of two layers has 26 % less compliance than one of eight, docs/results.md "Multigrid"),
  // and a V-cycle compounds that error level by level (measured: 35 against 25 CG iterations)
  Model m = hmps::test::box_model(64, 64, 8);
  const double side = 64e-3, patch = 6e-3;
  for (int i = 0; i < m.n; ++i) {
    const double x = m.X(0, i), y = m.X(1, i);
    if ((x < patch || x > side - patch) && (y < patch || y > side - patch))
      m.fixed[i] = kFixX | kFixY | kFixZ;
    if (m.X(2, i) > 7e-3) m.load(2, i) = -1.0;
  }
  m.stabilisation = kDefaultStabilisation;
  long cg[2];
  Eigen::Matrix3Xd u[2];
  for (int k = 0; k < 2; ++k) {
    NewtonOptions no;
    no.multigrid.cycle = k ? MultigridCycle::w : MultigridCycle::v;
    State st = make_state(m, Motion::statics);
    NewtonStats ns;
    REQUIRE(solve_newton(m, st, no, &ns).stop == Stop::converged);
    cg[k] = ns.cg_iterations;
    u[k] = st.u;
  }
  INFO("CG iterations V " << cg[0] << ", W " << cg[1]);
  REQUIRE((u[0] - u[1]).norm() < 1e-5 * u[0].norm());
  REQUIRE(cg[1] < cg[0]);
  // the default cycle takes W for the plate (semi-coarsened levels), V for a solid box
  REQUIRE(Multigrid(m, block_jacobi_inverse(m)).info().cycle == MultigridCycle::w);
  const Model box = clamped_box(40, 8, 8);
  REQUIRE(Multigrid(box, block_jacobi_inverse(box)).info().cycle == MultigridCycle::v);
}

TEST_CASE("without a coarse level the cycle falls back to a Chebyshev smoother", "[multigrid]") {
  const Model m = clamped_box(30, 8, 8);
  MultigridOptions one;
  one.max_levels = 1;
  one.min_particles = 0;
  Multigrid probe(m, block_jacobi_inverse(m), one);
  REQUIRE(probe.info().particles.size() == 1);
  REQUIRE_FALSE(probe.info().dense_coarsest);
  NewtonOptions mg, bj;
  mg.multigrid = one;
  bj.preconditioner = Preconditioner::block_jacobi;
  State a = make_state(m), b = make_state(m);
  NewtonStats sa, sb;
  REQUIRE(solve_newton(m, a, mg, &sa).stop == Stop::converged);
  REQUIRE(solve_newton(m, b, bj, &sb).stop == Stop::converged);
  REQUIRE((a.u - b.u).norm() < 1e-5 * b.u.norm());
  REQUIRE(sa.cg_iterations < sb.cg_iterations);  // a polynomial of degree 8 per iteration
}

TEST_CASE("multigrid follows a large-deformation load path", "[multigrid][slow]") {
  // a slender cantilever to a tip rotation of tens of degrees, against block Jacobi
  Model m = clamped_box(60, 4, 6);
  const double EI = 210e9 * (4e-3 * std::pow(6e-3, 3) / 12);
  const double L = 58e-3;
  const double P = 2 * EI / (L * L);  // PL²/EI = 2
  int tip = 0;
  for (int i = 0; i < m.n; ++i)
    if (m.load(2, i) != 0) ++tip;
  for (int i = 0; i < m.n; ++i)
    if (m.load(2, i) != 0) m.load(2, i) = -P / tip;
  PathOptions mg, bj;
  mg.newton.multigrid.min_particles = 0;
  bj.newton.preconditioner = Preconditioner::block_jacobi;
  State a = make_state(m), b = make_state(m);
  NewtonStats sa, sb;
  REQUIRE(solve_newton_path(m, a, 0, 1, mg, &sa).stop == Stop::converged);
  REQUIRE(solve_newton_path(m, b, 0, 1, bj, &sb).stop == Stop::converged);
  INFO("CG iterations multigrid " << sa.cg_iterations << ", block Jacobi " << sb.cg_iterations);
  REQUIRE(a.u.cwiseAbs().maxCoeff() > 0.2 * L);  // a large deflection
  REQUIRE((a.u - b.u).norm() < 1e-4 * b.u.norm());
  REQUIRE(sa.cg_iterations < sb.cg_iterations);
}

TEST_CASE("the plain model (c = 0) gets block Jacobi: multigrid cannot see its zero-energy modes",
          "[multigrid]") {
  MultigridOptions mo;
  mo.min_particles = 0;
  const Model stabilised = clamped_box(12, 6, 6);
  const Model plain = clamped_box(12, 6, 6, 0.0);
  REQUIRE(TangentCG(stabilised, Preconditioner::multigrid, mo).kind() == Preconditioner::multigrid);
  REQUIRE(TangentCG(plain, Preconditioner::multigrid, mo).kind() == Preconditioner::block_jacobi);
}

TEST_CASE("a frame of two-particle bars gets a complete hierarchy from lifted moment matrices",
          "[multigrid]") {
  // bars of 2 × 2 particles on an 8-particle grid: every 2× (or semi-) coarser lattice has
  // strands with singular moment matrices, so strict coarsening finds no coarse level at all
  const double l0 = 1e-3;
  Eigen::Matrix3Xd all =
      fill_boxes({Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(38, 14, 14) * l0}}, l0);
  std::vector<int> keep;
  for (int i = 0; i < all.cols(); ++i) {
    const Eigen::Vector3i k = (all.col(i) / l0).array().floor().cast<int>();
    const bool a = k[0] % 8 < 2, b = k[1] % 8 < 2, c = k[2] % 8 < 2;
    if ((a && b) || (b && c) || (a && c)) keep.push_back(i);
  }
  Eigen::Matrix3Xd X(3, keep.size());
  for (size_t p = 0; p < keep.size(); ++p) X.col(p) = all.col(keep[p]);
  std::vector<std::uint8_t> fixed(X.cols(), 0);
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, X.cols());
  for (int i = 0; i < X.cols(); ++i) {
    if (X(0, i) < 2e-3) fixed[i] = kFixX | kFixY | kFixZ;
    if (X(0, i) > 36e-3) load(2, i) = -1.0;
  }
  Model m = build_model(X, l0, 2.1, Material{}, fixed, load);
  m.stabilisation = kDefaultStabilisation;

  MultigridOptions strict, lifted;
  strict.min_particles = lifted.min_particles = 0;
  strict.regularise_moments = false;
  REQUIRE(Multigrid(m, block_jacobi_inverse(m), strict).info().particles.size() == 1);
  const MultigridInfo info = Multigrid(m, block_jacobi_inverse(m), lifted).info();
  REQUIRE(info.particles.size() >= 2);
  REQUIRE(info.dense_coarsest);

  NewtonOptions ms, ml, bj;
  ms.multigrid = strict;
  ml.multigrid = lifted;
  bj.preconditioner = Preconditioner::block_jacobi;
  for (NewtonOptions* o : {&ms, &ml, &bj}) o->linear = true;
  State a = make_state(m), b = make_state(m), c = make_state(m);
  NewtonStats sa, sb, sc;
  REQUIRE(solve_newton(m, a, ms, &sa).stop == Stop::converged);
  REQUIRE(solve_newton(m, b, ml, &sb).stop == Stop::converged);
  REQUIRE(solve_newton(m, c, bj, &sc).stop == Stop::converged);
  INFO("CG iterations: smoother only " << sa.cg_iterations << ", lifted hierarchy "
                                       << sb.cg_iterations << ", block Jacobi "
                                       << sc.cg_iterations);
  REQUIRE((b.u - c.u).norm() < 1e-5 * c.u.norm());
  REQUIRE(sb.cg_iterations * 3 < sa.cg_iterations);
}

namespace {

// the half y ≤ 5 l0 of a 48 × 10 × 16 cantilever perforated by random z-columns (a fifth of
// them; none for seed 0), with its mirror images across y = 5 l0: the 2× coarser lattice has a
// layer of sites on the plane, and the next, semi-coarsened (three sites thick), keeps it there
// with coarse pairs that no child bond connects
Model perforated_half(unsigned seed) {
  const double l0 = 1e-3;
  const MirrorPlane plane{1, 5 * l0};
  Eigen::Matrix3Xd all =
      fill_boxes({Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(48, 5, 16) * l0}}, l0);
  std::vector<int> keep;
  std::srand(seed);
  std::vector<std::uint8_t> hole(48 * 5);
  for (auto& h : hole) h = seed > 0 && std::rand() % 10 < 2;
  for (int i = 0; i < all.cols(); ++i) {
    const int a = static_cast<int>(all(0, i) / l0), b = static_cast<int>(all(1, i) / l0);
    if (a < 2 || a > 45 || !hole[a * 5 + b]) keep.push_back(i);
  }
  Eigen::Matrix3Xd X(3, keep.size());
  for (size_t p = 0; p < keep.size(); ++p) X.col(p) = all.col(keep[p]);
  const MirrorImages mi = mirror_images(X, {plane}, 2.1 * l0);
  const int nr = static_cast<int>(X.cols()), ng = static_cast<int>(mi.source.size());
  Eigen::Matrix3Xd Xm(3, nr + ng);
  Xm << X, mi.x;
  std::vector<std::uint8_t> fixed(nr + ng, 0);
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, nr + ng);
  for (int i = 0; i < nr; ++i) {
    if (X(0, i) < 2e-3) fixed[i] = kFixX | kFixY | kFixZ;
    if (X(0, i) > 46e-3) load(2, i) = -1.0;
  }
  Mirror mirror;
  mirror.planes = {plane};
  mirror.ghosts = ng;
  mirror.source = mi.source;
  mirror.flip = mi.flip;
  BuildOptions bo;
  bo.mirror = &mirror;
  Model m = build_model(Xm, l0, 2.1, Material{}, fixed, load, bo);
  m.stabilisation = kDefaultStabilisation;
  return m;
}

}  // namespace

TEST_CASE("a mirrored perforated form's V-cycle is symmetric, coarse sites on the plane included",
          "[multigrid]") {
  // a coarse site on the plane is its own image: its bond to the image J' of a site J mirrors
  // its bond to J and must be kept or dropped with it (connected_bonds), else the coarse level
  // stands for an asymmetric body and the cycle is not symmetric (a form of the MBB beam took
  // 5,000 CG iterations per solve and failed)
  for (unsigned seed = 0; seed < 4; ++seed) {  // 0: solid; the bug showed on 1, 2 and 3
    CAPTURE(seed);
    const Model m = perforated_half(seed);
    MultigridOptions o;
    o.min_particles = 0;
    o.cycle = seed % 2 ? MultigridCycle::v : MultigridCycle::w;
    Multigrid mg(m, block_jacobi_inverse(m), o);
    const MultigridInfo info = mg.info();
    std::string levels;
    for (int p : info.particles) levels += std::to_string(p) + " ";
    INFO("levels " << levels);
    REQUIRE(info.particles.size() >= 3);
    Eigen::Matrix3Xd x = hmps::test::random_field(m.n, 1, 1),
                     y = hmps::test::random_field(m.n, 1, 2);
    zero_fixed(m, x);
    zero_fixed(m, y);
    Eigen::Matrix3Xd mx(3, m.n), my(3, m.n), work;
    const State st = make_state(m);
    mg.update(st);
    mg.apply(x, mx, work);
    mg.apply(y, my, work);
    const double xy = (x.array() * my.array()).sum(), yx = (y.array() * mx.array()).sum();
    const double xx = (x.array() * mx.array()).sum(), yy = (y.array() * my.array()).sum();
    INFO("x.My " << xy << ", y.Mx " << yx);
    REQUIRE(std::abs(xy - yx) < 1e-9 * std::sqrt(xx * yy));
    REQUIRE(xx > 0);
    REQUIRE(yy > 0);
  }
}

TEST_CASE("the coarsest factorisation drops the modes of a singular level", "[multigrid]") {
  // a chain of springs fixed at one end, plus a node attached to nothing (a mechanism)
  const int n = 6;
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n, n);
  for (int i = 0; i + 1 < n - 1; ++i) {
    K(i, i) += 1, K(i + 1, i + 1) += 1, K(i, i + 1) -= 1, K(i + 1, i) -= 1;
  }
  K(0, 0) += 1;  // the support
  K *= 1e9;
  Eigen::VectorXd b = Eigen::VectorXd::LinSpaced(n, 1, 2);
  CoarseFactor f;
  f.compute(K);
  REQUIRE(f.definite);
  REQUIRE(f.dropped == 1);
  const Eigen::VectorXd x = f.solve(b);
  REQUIRE(x.allFinite());
  REQUIRE(x[n - 1] == 0.0);  // the free node gets no correction
  // on the rest, the exact solve
  const Eigen::VectorXd want = K.topLeftCorner(n - 1, n - 1).llt().solve(b.head(n - 1));
  REQUIRE((x.head(n - 1) - want).norm() < 1e-12 * want.norm());
  // a nonsingular matrix: the Cholesky solution; an indefinite one is reported
  K(n - 1, n - 1) = 2e9;
  f.compute(K);
  REQUIRE(f.dropped == 0);
  REQUIRE((f.solve(b) - K.llt().solve(b)).norm() < 1e-12 * K.llt().solve(b).norm());
  K(n - 1, n - 1) = -2e9;
  f.compute(K);
  REQUIRE_FALSE(f.definite);
}
