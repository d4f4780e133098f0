#include "simp.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>

#include "filter.hpp"
#include "inner.hpp"
#include "update.hpp"

namespace hmps::formfinding {

SimpResult simp_reference(const Sites& s, const Settings& settings,
                          const solver::Material& material, const SimpOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  SimpResult r;
  // the design variables: design sites that are not frozen; the rest stay at 1
  std::vector<std::uint8_t> free(s.n, 0);
  long n_free = 0, n_fixed_design = 0;
  for (int i = 0; i < s.n; ++i) {
    free[i] = s.role[i] == 0 && !s.frozen[i];
    n_free += free[i];
    n_fixed_design += s.role[i] == 0 && s.frozen[i];
  }
  const double target = settings.target_volume_fraction * double(s.design_sites);
  const double free_target = std::max(0.0, target - double(n_fixed_design));
  Eigen::VectorXd x = Eigen::VectorXd::Ones(s.n);
  for (int i = 0; i < s.n; ++i)
    if (free[i]) x[i] = n_free ? free_target / double(n_free) : 1.0;
  // the physical densities: projected filtered variables on free sites, 1 elsewhere
  double beta = o.max_sharpness > 0 ? 1.0 : 0.0;
  const double eta = 0.5;
  auto project = [&](double t) {
    if (beta == 0) return t;
    const double d = std::tanh(beta * eta) + std::tanh(beta * (1 - eta));
    return (std::tanh(beta * eta) + std::tanh(beta * (t - eta))) / d;
  };
  auto project_slope = [&](double t) {
    if (beta == 0) return 1.0;
    const double d = std::tanh(beta * eta) + std::tanh(beta * (1 - eta));
    const double th = std::tanh(beta * (t - eta));
    return beta * (1 - th * th) / d;
  };
  Eigen::VectorXd tilde(s.n);  // the filtered variables of the current design
  auto physical = [&](const Eigen::VectorXd& v) {
    tilde = filter_sensitivity(s, v);  // the density filter: the same weighted mean
    Eigen::VectorXd rho(s.n);
    for (int i = 0; i < s.n; ++i) rho[i] = free[i] ? project(tilde[i]) : 1.0;
    return rho;
  };
  auto free_volume = [&](const Eigen::VectorXd& rho) {
    double v = 0;
    for (int i = 0; i < s.n; ++i) v += free[i] ? rho[i] : 0.0;
    return v;
  };

  const std::vector<std::uint8_t> all(s.n, 1);
  std::vector<Eigen::Matrix3Xd> warm(s.loads.size(), Eigen::Matrix3Xd::Zero(3, s.n));
  InnerOptions io;
  io.linear = true;
  io.tolerance = settings.inner_tolerance;
  io.stabilisation = settings.stabilisation;
  io.removal_energy = false;  // V ψ⁰_i, the unscaled strain energy
  const double p = o.penalty, rmin = o.min_stiffness;
  Eigen::VectorXd rho = physical(x);
  int at_beta = 0;  // iterations at the current β
  for (int k = 0; k < o.max_iterations; ++k) {
    // solve the grey design
    io.site_scale.resize(s.n);
    for (int i = 0; i < s.n; ++i) io.site_scale[i] = rmin + (1 - rmin) * std::pow(rho[i], p);
    const InnerResult ir = analyse(s, all, material, io, warm);
    r.cg += ir.cg;
    if (!ir.ok) {
      r.message = "SIMP iteration " + std::to_string(k) + ": " + ir.message;
      return r;
    }
    r.grey_objective = ir.objective;
    r.history.push_back(ir.objective);
    r.iterations = k + 1;
    // ∂C/∂ρ̄_i = −2 V ψ⁰_i ∂scale_i/∂ρ̄_i, chained through the projection and the filter,
    // symmetric; the volume's likewise
    physical(x);  // tilde of the design just solved
    Eigen::VectorXd dc(s.n), dv(s.n);
    for (int i = 0; i < s.n; ++i) {
      const double slope = free[i] ? project_slope(tilde[i]) : 0.0;
      dc[i] = -2 * ir.sensitivity[i] * p * (1 - rmin) * std::pow(rho[i], p - 1) * slope;
      dv[i] = slope;
    }
    Eigen::VectorXd dcx = filter_transpose(s, dc);
    Eigen::VectorXd dvx = filter_transpose(s, dv);
    symmetrize(s, dcx);
    symmetrize(s, dvx);
    // optimality criteria: x_new = x sqrt(−∂C/∂x / (λ ∂V/∂x)) within the move limit and [0, 1],
    // λ by bisection so that the filtered design meets the volume
    Eigen::VectorXd xn = x;
    double lo = 0, hi = 1e9;
    for (int b = 0; b < 200 && hi - lo > 1e-6 * (lo + hi); ++b) {
      const double mid = 0.5 * (lo + hi);
      for (int i = 0; i < s.n; ++i) {
        if (!free[i]) continue;
        const double be = std::sqrt(std::max(0.0, -dcx[i]) / (mid * std::max(dvx[i], 1e-30)));
        xn[i] = std::clamp(x[i] * be, std::max(0.0, x[i] - o.move), std::min(1.0, x[i] + o.move));
      }
      (free_volume(physical(xn)) > free_target ? lo : hi) = mid;
    }
    double change = 0;
    for (int i = 0; i < s.n; ++i) change = std::max(change, std::abs(xn[i] - x[i]));
    x = xn;
    rho = physical(x);
    if (o.progress) {
      long grey = 0;
      for (int i = 0; i < s.n; ++i) grey += free[i] && rho[i] > 0.1 && rho[i] < 0.9;
      std::fprintf(stderr,
                   "simp %3d: beta %g, objective %.6g J, change %.4f, volume %.4f, grey %.3f of "
                   "the variables, CG %ld\n",
                   k, beta, ir.objective, change,
                   (free_volume(rho) + n_fixed_design) / s.design_sites,
                   double(grey) / double(std::max(1L, n_free)), ir.cg);
    }
    // sharpen the projection once this β has converged or had its iterations
    ++at_beta;
    const bool sharpest = beta == 0 || beta >= o.max_sharpness;
    if (change < o.tolerance && sharpest) {
      r.converged = true;
      break;
    }
    if (!sharpest && (change < o.tolerance || at_beta >= o.projection_interval)) {
      beta = std::min(2 * beta, o.max_sharpness);
      at_beta = 0;
      rho = physical(x);
    }
  }
  r.density = rho;

  // threshold: the densest whole orbits, then the BESO loop's cleanup (islands, one-particle
  // sheets; a cut-off frozen site reconnected along the shortest path through the domain); the
  // threshold's count is searched (bracketed, then bisected; what the cleanup takes depends on
  // whether a member closes) until the form has the target's count to within an orbit, the
  // closest of twelve passes
  Eigen::VectorXd rank = rho;
  symmetrize(s, rank);
  const long wanted = std::lround(target);
  auto threshold = [&](long count, std::vector<std::uint8_t>& solid) {
    UpdateOptions uo;
    uo.target_design = count;
    uo.max_addition_ratio = 1;
    solid = all;
    std::vector<std::uint8_t> pinned = s.frozen;
    beso_update(s, rank, uo, pinned, solid);
    CleanupOptions co;
    co.min_moment_ratio = settings.min_moment_ratio;
    return cleanup(s, co, pinned, solid, &all).problem;
  };
  long best = -1, lo = -1, hi = -1, count = wanted;
  for (int pass = 0; pass < 12; ++pass) {
    std::vector<std::uint8_t> solid;
    if (const std::string problem = threshold(count, solid); !problem.empty()) {
      r.message = "the thresholded SIMP design: " + problem;
      return r;
    }
    const long got = solid_design(s, solid);
    if (best < 0 || std::abs(got - wanted) < std::abs(best - wanted)) best = got, r.solid = solid;
    if (std::abs(got - wanted) <= 2) break;
    (got < wanted ? lo : hi) = count;
    const long next = lo >= 0 && hi >= 0 ? (lo + hi) / 2 : count + (wanted - got);
    if (next == count || (lo >= 0 && hi >= 0 && hi - lo <= 1)) break;
    count = std::max(0L, next);
  }
  InnerOptions black;
  black.linear = true;
  black.tolerance = settings.inner_tolerance;
  black.stabilisation = settings.stabilisation;
  std::vector<Eigen::Matrix3Xd> warm0(s.loads.size(), Eigen::Matrix3Xd::Zero(3, s.n));
  const InnerResult ir = analyse(s, r.solid, material, black, warm0);
  r.cg += ir.cg;
  if (!ir.ok) {
    r.message = "the thresholded SIMP design: " + ir.message;
    return r;
  }
  r.thresholded_objective = ir.objective;
  r.ok = true;
  r.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace hmps::formfinding
