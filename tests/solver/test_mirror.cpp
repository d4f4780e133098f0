// Mirror images: a model of the symmetric part of a body gives exactly the whole body's strains,
// forces, tangent and equilibrium for symmetric fields, with the plane between particle layers
// or through one, and with two planes.
#include <catch2/catch.hpp>
#include <cmath>
#include <map>
#include <tuple>

#include "solver/newton.hpp"
#include "solver/quadratic.hpp"
#include "test_helpers.hpp"

using namespace hmps;
using solver::MirrorPlane;
using solver::Model;

namespace {

constexpr double kL0 = 0.001;

// a cantilever block nx × ny × nz clamped at x = 0 with a tip load (symmetric about the mid
// planes of y and z), the whole body and the part x_a ≤ at of each plane with its images
struct Pair {
  Model whole, part;
  std::vector<int> of;   // per particle of `part` (ghosts too), the whole body's particle
  std::vector<int> rep;  // per particle of the whole body, the part's real particle it images
  std::vector<std::uint8_t> flip;  // and the reflected axes
};

std::tuple<int, int, int> key(const Eigen::Vector3d& x) {
  return {static_cast<int>(std::lround(x[0] / kL0 * 2)),
          static_cast<int>(std::lround(x[1] / kL0 * 2)),
          static_cast<int>(std::lround(x[2] / kL0 * 2))};
}

Pair make_pair(int nx, int ny, int nz, const std::vector<MirrorPlane>& planes, double stab,
               solver::Penalty penalty = solver::Penalty::local) {
  Pair p;
  const Eigen::Matrix3Xd X = solver::fill_boxes(
      {solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(nx, ny, nz) * kL0}}, kL0);
  const int n = static_cast<int>(X.cols());
  std::vector<std::uint8_t> fixed(n, 0);
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, n);
  for (int i = 0; i < n; ++i) {
    if (X(0, i) < kL0) fixed[i] = solver::kFixX | solver::kFixY | solver::kFixZ;
    if (X(0, i) > (nx - 1) * kL0)
      load.col(i) = Eigen::Vector3d(200.0, 0, planes.size() > 1 ? 0 : -60.0);
  }
  p.whole = solver::build_model(X, kL0, 2.1, solver::Material{}, fixed, load);
  p.whole.stabilisation = stab;
  p.whole.penalty = penalty;
  std::map<std::tuple<int, int, int>, int> index;
  for (int i = 0; i < n; ++i) index[key(X.col(i))] = i;
  // the part: particles on the low side of every plane, then their images
  std::vector<int> real;
  for (int i = 0; i < n; ++i) {
    bool in = true;
    for (const MirrorPlane& pl : planes) in = in && X(pl.axis, i) <= pl.at + 1e-9;
    if (in) real.push_back(i);
  }
  Eigen::Matrix3Xd Xr(3, real.size());
  for (size_t k = 0; k < real.size(); ++k) Xr.col(k) = X.col(real[k]);
  const solver::MirrorImages mi = solver::mirror_images(Xr, planes, 2.1 * kL0);
  const int nr = static_cast<int>(real.size()), ng = static_cast<int>(mi.source.size());
  Eigen::Matrix3Xd Xp(3, nr + ng);
  Xp << Xr, mi.x;
  std::vector<std::uint8_t> fp(nr + ng, 0);
  Eigen::Matrix3Xd lp = Eigen::Matrix3Xd::Zero(3, nr + ng);
  for (int k = 0; k < nr; ++k) fp[k] = fixed[real[k]], lp.col(k) = load.col(real[k]);
  solver::Mirror mirror;
  mirror.planes = planes;
  mirror.ghosts = ng;
  mirror.source = mi.source;
  mirror.flip = mi.flip;
  solver::BuildOptions bo;
  bo.mirror = &mirror;
  p.part = solver::build_model(Xp, kL0, 2.1, solver::Material{}, fp, lp, bo);
  p.part.stabilisation = stab;
  p.part.penalty = penalty;
  for (int k = 0; k < nr + ng; ++k) {
    const auto it = index.find(key(Xp.col(k)));
    REQUIRE(it != index.end());  // every image is a particle of the whole body
    p.of.push_back(it->second);
  }
  std::map<std::tuple<int, int, int>, int> part_index;
  for (int k = 0; k < nr; ++k) part_index[key(Xp.col(k))] = k;
  for (int i = 0; i < n; ++i) {
    Eigen::Vector3d y = X.col(i);
    std::uint8_t fl = 0;
    for (const MirrorPlane& pl : planes)
      if (y[pl.axis] > pl.at + 1e-9) y[pl.axis] = 2 * pl.at - y[pl.axis], fl |= 1 << pl.axis;
    p.rep.push_back(part_index.at(key(y)));
    p.flip.push_back(fl);
  }
  return p;
}

// the whole body's field of a symmetric extension of the part's real field q
Eigen::Matrix3Xd extend(const Pair& p, const Eigen::Matrix3Xd& q) {
  Eigen::Matrix3Xd u(3, p.whole.n);
  for (int i = 0; i < p.whole.n; ++i)
    for (int c = 0; c < 3; ++c) u(c, i) = (p.flip[i] >> c & 1 ? -1 : 1) * q(c, p.rep[i]);
  return u;
}

struct Geometry {
  const char* name;
  int ny, nz;
  std::vector<MirrorPlane> planes;
};

std::vector<Geometry> geometries() {
  return {{"plane between layers", 6, 4, {{1, 3 * kL0}}},
          {"plane through a layer", 7, 4, {{1, 3.5 * kL0}}},
          {"two planes", 6, 5, {{1, 3 * kL0}, {2, 2.5 * kL0}}}};
}

}  // namespace

TEST_CASE("a mirrored model has the whole body's neighbourhoods, strains and forces", "[mirror]") {
  for (const Geometry& g : geometries()) {
    for (double stab : {0.0, solver::kDefaultStabilisation, -1.0}) {
      // −1: the default c with the bond-averaged penalty
      const solver::Penalty pen = stab < 0 ? solver::Penalty::bond : solver::Penalty::local;
      stab = std::abs(stab) == 1.0 ? solver::kDefaultStabilisation : stab;
      CAPTURE(g.name, stab, pen == solver::Penalty::bond);
      const Pair p = make_pair(10, g.ny, g.nz, g.planes, stab, pen);
      const int nr = p.part.real();
      REQUIRE(p.part.mirror.ghosts > 0);
      // rows: the same neighbours (by position) and the same A⁻¹
      for (int k = 0; k < nr; ++k) {
        const int i = p.of[k];
        REQUIRE(p.part.offset[k + 1] - p.part.offset[k] ==
                p.whole.offset[i + 1] - p.whole.offset[i]);
        using Col9 = Eigen::Map<const Eigen::Matrix<double, 9, 1>>;
        REQUIRE((Col9(p.part.ainv(k)) - Col9(p.whole.ainv(i))).norm() <=
                1e-9 * Col9(p.whole.ainv(i)).norm());
      }
      // a finite symmetric deformation: the part's H and forces are the whole body's (forces
      // times ω), its energy 1 / 2^planes of the whole's
      Eigen::Matrix3Xd q = test::random_field(p.part.n, 0.03 * kL0, 5);
      solver::zero_fixed(p.part, q);
      const Eigen::Matrix3Xd u = extend(p, q);
      solver::State sp = solver::make_state(p.part), sw = solver::make_state(p.whole);
      sp.u = q, sw.u = u;
      const double ep = solver::compute_stress(p.part, sp).elastic_energy;
      const double ew = solver::compute_stress(p.whole, sw).elastic_energy;
      REQUIRE(ep * p.part.mirror_factor() == Approx(ew).epsilon(1e-10));
      Eigen::Matrix3Xd fp, fw;
      solver::compute_force(p.part, sp, fp);
      solver::compute_force(p.whole, sw, fw);
      double worst = 0, scale = 0, hworst = 0;
      for (int k = 0; k < p.part.n; ++k) {
        const int i = p.of[k];
        hworst = std::max(hworst, (sp.H.col(k) - sw.H.col(i)).norm());
        if (k >= nr) continue;
        Eigen::Vector3d want = p.part.mirror.weight[k] * fw.col(i);
        for (int c = 0; c < 3; ++c)
          if (p.part.fixed[k] >> c & 1) want[c] = 0, fp(c, k) = 0;
        worst = std::max(worst, (fp.col(k) - want).norm());
        scale = std::max(scale, want.norm());
      }
      REQUIRE(hworst < 1e-12);
      // removal energies: those of the whole body's particles
      const Eigen::VectorXd rp = solver::removal_energy(p.part, sp);
      const Eigen::VectorXd rw = solver::removal_energy(p.whole, sw);
      for (int k = 0; k < nr; ++k)
        REQUIRE(std::abs(rp[k] - rw[p.of[k]]) <= 1e-9 * rw.cwiseAbs().maxCoeff());
      REQUIRE(worst < 1e-10 * scale);
      // the tangent: the same relation on a symmetric direction, and symmetric itself
      solver::TangentScratch ts, tw;
      Eigen::Matrix3Xd dq = test::random_field(p.part.n, 1e-3, 6),
                       dq2 = test::random_field(p.part.n, 1e-3, 7);
      solver::zero_fixed(p.part, dq);
      solver::zero_fixed(p.part, dq2);
      Eigen::Matrix3Xd kp, kw, kp2;
      solver::tangent_product(p.part, sp, dq, ts, kp);
      solver::tangent_product(p.whole, sw, extend(p, dq), tw, kw);
      solver::tangent_product(p.part, sp, dq2, ts, kp2);
      worst = 0, scale = 0;
      for (int k = 0; k < nr; ++k) {
        Eigen::Vector3d want = p.part.mirror.weight[k] * kw.col(p.of[k]);
        for (int c = 0; c < 3; ++c)
          if (p.part.fixed[k] >> c & 1) want[c] = 0, kp(c, k) = 0;
        worst = std::max(worst, (kp.col(k) - want).norm());
        scale = std::max(scale, want.norm());
      }
      REQUIRE(worst < 1e-10 * scale);
      solver::zero_fixed(p.part, kp2);
      const double a = (dq.array() * kp2.array()).sum(), b = (dq2.array() * kp.array()).sum();
      REQUIRE(a == Approx(b).epsilon(1e-10));
    }
  }
}

TEST_CASE("a mirrored model's force is the gradient of its energy", "[mirror]") {
  const Pair p = make_pair(8, 7, 5, {{1, 3.5 * kL0}, {2, 2.5 * kL0}}, 1.5);
  Eigen::Matrix3Xd q = test::random_field(p.part.n, 0.02 * kL0, 9);
  solver::zero_fixed(p.part, q);
  solver::State s = solver::make_state(p.part);
  s.u = q;
  solver::compute_stress(p.part, s);
  Eigen::Matrix3Xd f;
  solver::compute_force(p.part, s, f);
  double worst = 0, scale = 0;
  for (int k = 0; k < p.part.real(); k += 3)
    for (int c = 0; c < 3; ++c) {
      if (p.part.fixed[k] >> c & 1) continue;
      const double h = 1e-6 * kL0;
      Eigen::Matrix3Xd up = q, um = q;
      up(c, k) += h, um(c, k) -= h;
      const double grad = (test::energy(p.part, up) - test::energy(p.part, um)) / (2 * h);
      worst = std::max(worst, std::abs(p.part.volume * f(c, k) + grad));
      scale = std::max(scale, std::abs(grad));
    }
  REQUIRE(scale > 0);
  REQUIRE(worst < 1e-6 * scale);
}

TEST_CASE("the symmetric part reaches the whole body's equilibrium and compliance",
          "[mirror][slow]") {
  for (const Geometry& g : geometries()) {
    for (bool linear : {true, false}) {
      CAPTURE(g.name, linear);
      const Pair p = make_pair(40, g.ny, g.nz, g.planes, solver::kDefaultStabilisation);
      solver::NewtonOptions no;
      no.tolerance = 1e-9;
      no.linear = linear;
      no.multigrid.min_particles = 300;  // the multigrid on the part and on the whole
      no.multigrid.coarsest_particles = 60;
      solver::State sp = solver::make_state(p.part), sw = solver::make_state(p.whole);
      solver::NewtonStats np, nw;
      REQUIRE(solver::solve_newton(p.part, sp, no, &np).stop == solver::Stop::converged);
      REQUIRE(solver::solve_newton(p.whole, sw, no, &nw).stop == solver::Stop::converged);
      double worst = 0;
      for (int k = 0; k < p.part.n; ++k)
        worst = std::max(worst, (sp.u.col(k) - sw.u.col(p.of[k])).norm());
      const double umax = sw.u.colwise().norm().maxCoeff();
      INFO("CG part " << np.cg_iterations << ", whole " << nw.cg_iterations);
      REQUIRE(worst < 1e-6 * umax);
      const double cp = p.part.mirror_factor() * (p.part.load.array() * sp.u.array()).sum();
      const double cw = (p.whole.load.array() * sw.u.array()).sum();
      REQUIRE(cp == Approx(cw).epsilon(1e-7));
    }
  }
}

TEST_CASE("a mirrored quadratic-fit model has the whole body's strains, forces and tangent",
          "[mirror][quadratic]") {
  for (const Geometry& g : geometries()) {
    CAPTURE(g.name);
    Pair p = make_pair(10, g.ny, g.nz, g.planes, solver::kQuadraticStabilisation);
    solver::make_quadratic(p.part);
    solver::make_quadratic(p.whole);
    const int nr = p.part.real();
    Eigen::Matrix3Xd q = test::random_field(p.part.n, 0.03 * kL0, 5);
    solver::zero_fixed(p.part, q);
    solver::State sp = solver::make_state(p.part), sw = solver::make_state(p.whole);
    sp.u = q, sw.u = extend(p, q);
    const double ep = solver::compute_stress(p.part, sp).elastic_energy;
    const double ew = solver::compute_stress(p.whole, sw).elastic_energy;
    REQUIRE(ep * p.part.mirror_factor() == Approx(ew).epsilon(1e-10));
    double hworst = 0, cworst = 0;
    for (int k = 0; k < p.part.n; ++k) {
      hworst = std::max(hworst, (sp.H.col(k) - sw.H.col(p.of[k])).norm());
      cworst = std::max(cworst, (sp.Hc.col(k) - sw.Hc.col(p.of[k])).norm() * kL0);
    }
    REQUIRE(hworst < 1e-12);
    REQUIRE(cworst < 1e-12);
    // forces (times ω) and the tangent on a symmetric direction
    auto compare = [&](const Eigen::Matrix3Xd& part, const Eigen::Matrix3Xd& whole) {
      double worst = 0, scale = 0;
      for (int k = 0; k < nr; ++k) {
        Eigen::Vector3d want = p.part.mirror.weight[k] * whole.col(p.of[k]);
        Eigen::Vector3d got = part.col(k);
        for (int c = 0; c < 3; ++c)
          if (p.part.fixed[k] >> c & 1) want[c] = 0, got[c] = 0;
        worst = std::max(worst, (got - want).norm());
        scale = std::max(scale, want.norm());
      }
      INFO("worst " << worst << " of " << scale);
      REQUIRE(scale > 0);
      REQUIRE(worst < 1e-10 * scale);
    };
    Eigen::Matrix3Xd fp, fw;
    solver::compute_force(p.part, sp, fp);
    solver::compute_force(p.whole, sw, fw);
    compare(fp, fw);
    solver::TangentScratch ts, tw;
    Eigen::Matrix3Xd dq = test::random_field(p.part.n, 1e-3, 6);
    solver::zero_fixed(p.part, dq);
    Eigen::Matrix3Xd kp, kw;
    solver::tangent_product(p.part, sp, dq, ts, kp);
    solver::tangent_product(p.whole, sw, extend(p, dq), tw, kw);
    compare(kp, kw);
  }
}
