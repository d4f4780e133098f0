#include "dynamics.hpp"

#include <cmath>
#include <sstream>

#include "block_jacobi.hpp"
#include "kernels.hpp"
#include "model.hpp"

namespace hmps::solver {

double load_scale_at(const DynamicOptions& o, double t) {
  if (o.strategy == Strategy::load_increment && o.ramp_time > 0)
    return std::min(1.0, t / o.ramp_time);
  return 1.0;
}

namespace {

// the end of a step of every explicit strategy: the observer may abort the run, or it converges
// (residual and ratio below the tolerance at full load); true when the solve stops here. `tag`
// names the strategy in the message ("" or " (FIRE)"), `ratio` the second measure.
bool end_of_step(const char* tag, const char* ratio, bool full_load, const StepInfo& info,
                 const DynamicOptions& o, const StepObserver& observer, const State& st,
                 StaticResult& res) {
  if (observer && !observer(info, st)) {
    res.stop = Stop::step_limit;
    res.message = "aborted by observer at step " + std::to_string(st.step);
    return true;
  }
  if (full_load && st.step % o.check_interval == 0 && info.residual < o.tolerance &&
      info.kinetic_ratio < o.tolerance) {
    res.stop = Stop::converged;
    std::ostringstream os;
    os << "converged" << tag << ": residual " << info.residual << " and " << ratio << " "
       << info.kinetic_ratio << " below " << o.tolerance << " at step " << st.step;
    res.message = os.str();
    return true;
  }
  return false;
}

// FIRE and ADR reached the step limit: the failure and its message naming `strategy`
StaticResult& at_step_limit(const char* strategy, const DynamicOptions& o, StaticResult& res) {
  res.stop = Stop::step_limit;
  std::ostringstream os;
  os << "step limit " << o.max_steps << " reached without convergence (" << strategy
     << ", residual " << res.last.residual << ", tolerance " << o.tolerance << ")";
  res.message = os.str();
  return res;
}

// FIRE: symplectic Euler on the undamped forces; after each step the velocity is mixed toward
// the force direction, v ← (1 − a) v + a |v| F/|F|; after 5 downhill steps (P = F·v > 0) dt grows
// by 1.1 up to o.dt and a shrinks by 0.99; an uphill step zeroes v, halves dt and resets a = 0.1
StaticResult solve_fire(const Model& m, State& st, const DynamicOptions& o,
                        const StepObserver& observer) {
  StaticResult res;
  const double load_norm = m.load_norm();
  const double mass = m.material.density * m.volume;
  Eigen::Matrix3Xd F(3, m.n);
  double dt = 0.5 * o.dt, a = 0.1;
  int downhill = 0;
  double work = 0;
  for (long k = 0; k < o.max_steps; ++k) {
    const StressSums ss = compute_stress(m, st);
    compute_force(m, st, F);
    F = m.volume * F + m.load;
    zero_fixed(m, F);
    const double fn = F.norm(), vn = st.v.norm();
    const double P = (F.array() * st.v.array()).sum();
    if (P > 0) {
      if (fn > 0) st.v = (1 - a) * st.v + (a * vn / fn) * F;
      if (++downhill > 5) dt = std::min(1.1 * dt, o.dt), a *= 0.99;
    } else {
      st.v.setZero();
      dt *= 0.5;
      a = 0.1;
      downhill = 0;
    }
    st.v += (dt / mass) * F;
    zero_fixed(m, st.v);
    work += dt * (m.load.array() * st.v.array()).sum();
    st.u += dt * st.v;
    st.time += dt;
    ++st.step;
    const double kinetic = 0.5 * mass * st.v.squaredNorm();
    StepInfo info;
    info.step = st.step;
    info.time = st.time;
    info.load_scale = 1;
    info.kinetic = kinetic;
    info.elastic = ss.elastic_energy;
    info.external_work = work;
    info.residual = load_norm > 0 ? fn / load_norm : 0.0;
    info.kinetic_ratio =
        ss.elastic_energy > 0 ? std::sqrt(kinetic / ss.elastic_energy) : (kinetic > 0 ? 1 : 0);
    info.min_det = ss.min_det;
    res.last = info;
    if (!ss.finite || !std::isfinite(fn) || ss.min_det <= 0 || dt < 1e-6 * o.dt) {
      res.stop = Stop::diverged;
      std::ostringstream why;
      why << "diverged (FIRE) at step " << st.step << ": "
          << (ss.min_det <= 0    ? "a particle inverted (det F <= 0)"
              : dt < 1e-6 * o.dt ? "the time step collapsed (every step uphill)"
                                 : "non-finite values");
      res.message = why.str();
      if (observer) observer(info, st);
      return res;
    }
    if (end_of_step(" (FIRE)", "kinetic ratio", true, info, o, observer, st, res)) return res;
  }
  return at_step_limit("FIRE", o, res);
}

// ADR: unit time step; fictitious diagonal masses λ_c = (ρ_max / 4) D_c with D the diagonal of
// the small-strain stiffness and ρ_max a bound on the spectrum of D⁻¹K (power iteration × 1.2,
// standing in for Kilic–Madenci's Gershgorin row sums, which a matrix-free K does not give);
// damping c = 2 √(uᵀ ¹K u / uᵀu) with the local stiffness ¹K_c = −ΔF_c / (λ_c Δu̇_c)
StaticResult solve_adr(const Model& m, State& st, const DynamicOptions& o,
                       const StepObserver& observer) {
  StaticResult res;
  const double load_norm = m.load_norm();
  // diagonal of K0 per component and the bound on D⁻¹K
  const Eigen::Matrix<double, 9, Eigen::Dynamic> D9 = stiffness_diagonal_blocks(m);
  Eigen::Matrix3Xd D(3, m.n);
  for (int i = 0; i < m.n; ++i)
    for (int c = 0; c < 3; ++c) D(c, i) = D9(4 * c, i);
  State ref = make_state(m);
  compute_stress(m, ref);
  TangentScratch sc;
  Eigen::Matrix3Xd v(3, m.n), kv(3, m.n);
  for (int i = 0; i < m.n; ++i)
    v.col(i) = Eigen::Vector3d(std::sin(1.1 * i), std::cos(0.3 * i + 1), std::sin(2.3 * i + 0.5));
  zero_fixed(m, v);
  double rho = 0;
  for (int k = 0; k < 20; ++k) {
    v /= v.norm();
    tangent_product(m, ref, v, sc, kv);
    kv *= -m.volume;
    zero_fixed(m, kv);
    v = kv.cwiseQuotient(D);
    zero_fixed(m, v);
    rho = v.norm();
  }
  const Eigen::Matrix3Xd lam = (0.25 * 1.2 * rho) * D;
  Eigen::Matrix3Xd F(3, m.n), F_old(3, m.n), vel = Eigen::Matrix3Xd::Zero(3, m.n);
  double work = 0;
  for (long k = 0; k < o.max_steps; ++k) {
    const StressSums ss = compute_stress(m, st);
    compute_force(m, st, F);
    F = m.volume * F + m.load;
    zero_fixed(m, F);
    const double fn = F.norm();
    // damping from the local stiffness of the last step
    double c = 0;
    if (k > 0) {
      double num = 0, den = 0;
      for (int i = 0; i < m.n; ++i)
        for (int a = 0; a < 3; ++a) {
          const double dv = vel(a, i);
          if (dv == 0) continue;
          const double k1 = -(F(a, i) - F_old(a, i)) / (lam(a, i) * dv);
          num += st.u(a, i) * k1 * st.u(a, i);
          den += st.u(a, i) * st.u(a, i);
        }
      if (den > 0 && num > 0) c = std::min(2 * std::sqrt(num / den), 1.9);
    }
    if (k == 0)
      vel = 0.5 * F.cwiseQuotient(lam);
    else
      vel = ((2 - c) * vel + 2 * F.cwiseQuotient(lam)) / (2 + c);
    zero_fixed(m, vel);
    F_old = F;
    work += (m.load.array() * vel.array()).sum();
    st.u += vel;
    st.time += 1;
    ++st.step;
    StepInfo info;
    info.step = st.step;
    info.time = st.time;
    info.load_scale = 1;
    info.elastic = ss.elastic_energy;
    info.external_work = work;
    info.residual = load_norm > 0 ? fn / load_norm : 0.0;
    // a fictitious kinetic ratio: the step against the displacement
    info.kinetic_ratio = st.u.norm() > 0 ? vel.norm() / st.u.norm() : 1;
    info.min_det = ss.min_det;
    res.last = info;
    if (!ss.finite || !std::isfinite(fn) || ss.min_det <= 0) {
      res.stop = Stop::diverged;
      res.message =
          "diverged (ADR) at step " + std::to_string(st.step) +
          (ss.min_det <= 0 ? ": a particle inverted (det F <= 0)" : ": non-finite values");
      if (observer) observer(info, st);
      return res;
    }
    if (end_of_step(" (ADR)", "step ratio", true, info, o, observer, st, res)) return res;
  }
  return at_step_limit("ADR", o, res);
}

}  // namespace

StaticResult solve_dynamic(const Model& m, State& st, const DynamicOptions& o,
                           const StepObserver& observer) {
  if (o.strategy == Strategy::fire) return solve_fire(m, st, o, observer);
  if (o.strategy == Strategy::adr) return solve_adr(m, st, o, observer);
  StaticResult res;
  const double load_norm = m.load_norm();
  const double visc = o.nu * 6.0 / (m.lap_lambda * m.n0);
  StepParams p;
  p.dt = o.dt;
  p.visc = visc;
  double work = 0;
  for (long k = 0; k < o.max_steps; ++k) {
    const StressSums ss = compute_stress(m, st);
    p.load_scale = load_scale_at(o, st.time + o.dt);
    const StepSums s = force_and_update(m, st, p);
    work += s.work;

    StepInfo info;
    info.step = st.step;
    info.time = st.time;
    info.load_scale = p.load_scale;
    info.kinetic = s.kinetic;
    info.elastic = ss.elastic_energy;
    info.external_work = work;
    info.residual = load_norm > 0 ? std::sqrt(s.residual2) / (p.load_scale * load_norm) : 0.0;
    info.kinetic_ratio =
        ss.elastic_energy > 0 ? std::sqrt(s.kinetic / ss.elastic_energy) : (s.kinetic > 0 ? 1 : 0);
    info.min_det = ss.min_det;
    res.last = info;

    // divergence: non-finite values, inverted particles, energy not supplied by the load
    // (the message is only built when one of them fires: no per-step allocation)
    const bool nonfinite = !ss.finite || !s.finite;
    const bool inverted = ss.min_det <= 0;
    const double energy = s.kinetic + ss.elastic_energy;
    const bool runaway =
        st.step > 10 && energy > 0 && energy > o.divergence_ratio * std::max(work, 0.0);
    if (nonfinite || inverted || runaway) {
      std::ostringstream why;
      if (nonfinite)
        why << "non-finite values at step " << st.step;
      else if (inverted)
        why << "det F = " << ss.min_det << " <= 0 (a particle inverted) at step " << st.step;
      else
        why << "energy (kinetic " << s.kinetic << " J + elastic " << ss.elastic_energy
            << " J) exceeds " << o.divergence_ratio << "x the external work " << work
            << " J at step " << st.step;
      res.stop = Stop::diverged;
      res.message = "diverged: " + why.str() +
                    "; likely cause: time step too large for the viscosity (lower alpha or nu)";
      if (observer) observer(info, st);
      return res;
    }
    if (end_of_step("", "kinetic ratio", p.load_scale >= 1.0, info, o, observer, st, res))
      return res;
  }
  res.stop = Stop::step_limit;
  std::ostringstream os;
  os << "step limit " << o.max_steps << " reached without convergence (residual "
     << res.last.residual << ", kinetic ratio " << res.last.kinetic_ratio << ", tolerance "
     << o.tolerance << ")";
  res.message = os.str();
  return res;
}

}  // namespace hmps::solver
