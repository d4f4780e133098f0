#include <omp.h>

#include <Eigen/Dense>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <iomanip>

#include "solver/dynamics.hpp"
#include "solver/time_step.hpp"
#include "test_helpers.hpp"

using namespace hmps;

namespace {

// band of the discrete energy over an undamped run from a random velocity field, relative to
// its initial value. Symplectic Euler conserves E_k = ½ m |v^{k+1}|² + ½ u^kᵀ K u^{k+1} exactly
// for a linear system (small amplitude here), with ½ u^kᵀ K u^{k+1} = −½ V u^k · f(u^{k+1}).
std::pair<double, double> energy_band(const solver::Model& m, double alpha, long steps,
                                      double v0 = 1e-3, std::pair<double, double>* tail = nullptr) {
  solver::State s = solver::make_state(m);
  s.v = test::random_field(m.n, v0, 21);
  // no rigid motion: a free body drifting and turning would leave the small-amplitude (linear)
  // regime in which the quadratic form below is the conserved energy
  if (std::none_of(m.fixed.begin(), m.fixed.end(), [](auto f) { return f != 0; })) {
    const Eigen::Vector3d xc = m.X.rowwise().mean();
    s.v.colwise() -= Eigen::Vector3d(s.v.rowwise().mean());
    Eigen::Vector3d L = Eigen::Vector3d::Zero();
    Eigen::Matrix3d I = Eigen::Matrix3d::Zero();
    for (int i = 0; i < m.n; ++i) {
      const Eigen::Vector3d r = m.X.col(i) - xc;
      L += r.cross(Eigen::Vector3d(s.v.col(i)));
      I += r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
    }
    const Eigen::Vector3d w = I.inverse() * L;
    for (int i = 0; i < m.n; ++i) s.v.col(i) -= w.cross(Eigen::Vector3d(m.X.col(i) - xc));
  }
  solver::StepParams p;
  p.dt = alpha * m.l0 / solver::p_wave_speed(m.material);
  double e0 = -1, lo = 1e300, hi = 0, ke_prev = 0;
  Eigen::Matrix3Xd u_prev = s.u, u_before = s.u;
  for (long k = 0; k < steps; ++k) {
    solver::compute_stress(m, s);
    u_prev = s.u;
    const solver::StepSums ss = solver::force_and_update(m, s, p);  // s.f = f(u^k)
    if (k > 0) {
      // completes E_{k-1} = ½ m |v^k|² − ½ V u^{k-1} · f(u^k)
      const double e = ke_prev - 0.5 * m.volume * (u_before.array() * s.f.array()).sum();
      if (e0 < 0) e0 = e;
      lo = std::min(lo, e / e0);
      hi = std::max(hi, e / e0);
      if (tail && k >= steps - steps / 5) {  // the band of the last fifth of the run
        tail->first = std::min(tail->first, e / e0);
        tail->second = std::max(tail->second, e / e0);
      }
      if (!std::isfinite(e) || hi > 1e6) break;
    }
    u_before = u_prev;
    ke_prev = ss.kinetic;
  }
  return {lo, hi};
}

}  // namespace

TEST_CASE("undamped energy stays bounded over a long run", "[dynamics][slow]") {
  solver::Model m = test::box_model(6, 5, 5);
  m.stabilisation = GENERATE(0.0, solver::kDefaultStabilisation);
  const solver::Spectrum sp = solver::estimate_spectrum(m);
  const double alpha = 0.8 * solver::alpha_limit(m, sp, 0.0);
  std::pair<double, double> tail{1e300, 0};
  const auto [lo, hi] = energy_band(m, alpha, 100000, 1e-3, &tail);
  INFO(std::setprecision(12) << "c = " << m.stabilisation << ": energy band over 100,000 steps ["
                             << lo << ", " << hi << "], over the last 20,000 [" << tail.first
                             << ", " << tail.second << "] at alpha " << alpha);
  // symplectic Euler conserves this quadratic form exactly in the linear regime: only rounding
  // and the 1e-7 strains' nonlinearity remain. Measured: c = 0 within [−1e-7, +1.2e-6] with a
  // creep of about 1e-6 over the run, c = 3.5 within ±1e-7 (and 3 % bands before the rigid
  // motion was removed from the initial velocities)
  REQUIRE(lo > 1 - 1e-5);
  REQUIRE(hi < 1 + 1e-5);
  REQUIRE(tail.first > 1 - 1e-5);
  REQUIRE(tail.second < 1 + 1e-5);
}

TEST_CASE("the computed stability limit separates stable from unstable steps", "[dynamics]") {
  const solver::Model m = test::box_model(6, 5, 5);
  const solver::Spectrum sp = solver::estimate_spectrum(m);
  const double limit = solver::alpha_limit(m, sp, 0.0);
  INFO("alpha limit (with its 3 % margin on omega^2) = " << limit);
  // the calibration notes measured alpha_crit = 1.17 for re = 2.1 on a beam
  REQUIRE(limit > 1.0);
  REQUIRE(limit < 1.3);
  const auto below = energy_band(m, 0.97 * limit, 5000);
  REQUIRE(below.second < 1.1);
  const auto above = energy_band(m, 1.10 * limit, 5000);
  REQUIRE(above.second > 1e3);
}

TEST_CASE("one and two threads give bit-identical results", "[dynamics]") {
  const solver::Model m = test::box_model(12, 10, 9);
  REQUIRE(m.n > 2 * solver::kBlockSize);  // several blocks, so both threads work
  auto run = [&](int threads) {
    omp_set_num_threads(threads);
    solver::State s = solver::make_state(m);
    s.v = test::random_field(m.n, 1e-3, 4);
    solver::StepParams p;
    p.dt = 0.5 * m.l0 / solver::p_wave_speed(m.material);
    p.visc = 1e4;
    double sums = 0;
    for (int k = 0; k < 200; ++k) {
      sums += solver::compute_stress(m, s).elastic_energy;
      sums += solver::force_and_update(m, s, p).kinetic;
    }
    return std::make_pair(s.u, sums);
  };
  const auto one = run(1);
  const auto two = run(2);
  omp_set_num_threads(omp_get_num_procs());
  REQUIRE((one.first - two.first).cwiseAbs().maxCoeff() == 0.0);
  REQUIRE(one.second == two.second);
}

TEST_CASE("MPS viscosity damps relative motion only", "[dynamics]") {
  const solver::Model m = test::box_model(5, 5, 5);
  solver::State s = solver::make_state(m);
  s.v.colwise() = Eigen::Vector3d(1, 2, 3);  // rigid translation
  solver::StepParams p;
  p.dt = 1e-8;
  p.visc = 1e6;
  solver::compute_stress(m, s);
  solver::force_and_update(m, s, p);
  REQUIRE((s.v.colwise() - Eigen::Vector3d(1, 2, 3)).cwiseAbs().maxCoeff() < 1e-12);
}

namespace {

// a coarse clamped cantilever, loaded at its tip
solver::Model loaded_cantilever() {
  const double l0 = 0.004;
  const Eigen::Matrix3Xd X = solver::fill_boxes(
      {solver::Box{Eigen::Vector3d(-2 * l0, 0, 0), Eigen::Vector3d(0.04, 0.012, 0.012)}}, l0);
  std::vector<std::uint8_t> fixed(X.cols(), 0);
  Eigen::Matrix3Xd load = Eigen::Matrix3Xd::Zero(3, X.cols());
  for (int i = 0; i < X.cols(); ++i) {
    if (X(0, i) < 0) fixed[i] = solver::kFixX | solver::kFixY | solver::kFixZ;
    if (X(0, i) > 0.04 - l0) load(2, i) = -100.0;
  }
  return solver::build_model(X, l0, 2.1, solver::Material{}, fixed, load);
}

}  // namespace

TEST_CASE("a run above the stability limit is stopped as diverged", "[dynamics]") {
  const solver::Model m = loaded_cantilever();
  const solver::Spectrum sp = solver::estimate_spectrum(m);
  solver::DynamicOptions o;
  o.nu = 0.5;
  o.dt = 1.3 * solver::alpha_limit(m, sp, o.nu) * m.l0 / solver::p_wave_speed(m.material);
  o.max_steps = 100000;
  solver::State s = solver::make_state(m);
  const solver::StaticResult r = solver::solve_dynamic(m, s, o);
  INFO(r.message);
  REQUIRE(r.stop == solver::Stop::diverged);
  REQUIRE_THAT(r.message, Catch::Contains("time step"));
  REQUIRE(r.last.step < 5000);  // caught early, long before NaN
}

TEST_CASE("a run that hits the step limit says so", "[dynamics]") {
  const solver::Model m = loaded_cantilever();
  const solver::Spectrum sp = solver::estimate_spectrum(m);
  solver::DynamicOptions o;
  o.nu = 0.5;
  o.dt = 0.8 * solver::alpha_limit(m, sp, o.nu) * m.l0 / solver::p_wave_speed(m.material);
  o.max_steps = 300;
  solver::State s = solver::make_state(m);
  const solver::StaticResult r = solver::solve_dynamic(m, s, o);
  REQUIRE(r.stop == solver::Stop::step_limit);
  REQUIRE(r.last.step == 300);
  REQUIRE_THAT(r.message, Catch::Contains("step limit 300 reached"));
}
