#include "static_solve.hpp"

#include <cmath>
#include <sstream>

#include "kernels.hpp"
#include "model.hpp"

namespace hmps::solver {

double load_scale_at(const StaticOptions& o, double t) {
  if (o.strategy == Strategy::load_increment && o.ramp_time > 0)
    return std::min(1.0, t / o.ramp_time);
  return 1.0;
}

namespace {

// FIRE: symplectic Euler on the undamped forces; after each step the velocity is mixed toward
// the force direction, v ← (1 − a) v + a |v| F/|F|; after 5 downhill steps (P = F·v > 0) dt grows
// by 1.1 up to o.dt and a shrinks by 0.99; an uphill step zeroes v, halves dt and resets a = 0.1
StaticResult solve_fire(const Model& m, State& st, const StaticOptions& o,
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
    if (observer && !observer(info, st)) {
      res.stop = Stop::step_limit;
      res.message = "aborted by observer at step " + std::to_string(st.step);
      return res;
    }
    if (st.step % o.check_interval == 0 && info.residual < o.tolerance &&
        info.kinetic_ratio < o.tolerance) {
      res.stop = Stop::converged;
      std::ostringstream os;
      os << "converged (FIRE): residual " << info.residual << " and kinetic ratio "
         << info.kinetic_ratio << " below " << o.tolerance << " at step " << st.step;
      res.message = os.str();
      return res;
    }
  }
  res.stop = Stop::step_limit;
  std::ostringstream os;
  os << "step limit " << o.max_steps << " reached without convergence (FIRE, residual "
     << res.last.residual << ", tolerance " << o.tolerance << ")";
  res.message = os.str();
  return res;
}

}  // namespace

StaticResult solve_static(const Model& m, State& st, const StaticOptions& o,
                          const StepObserver& observer) {
  if (o.strategy == Strategy::fire) return solve_fire(m, st, o, observer);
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
    if (observer && !observer(info, st)) {
      res.stop = Stop::step_limit;
      res.message = "aborted by observer at step " + std::to_string(st.step);
      return res;
    }
    const bool full_load = p.load_scale >= 1.0;
    if (full_load && (st.step % o.check_interval == 0) && info.residual < o.tolerance &&
        info.kinetic_ratio < o.tolerance) {
      res.stop = Stop::converged;
      std::ostringstream os;
      os << "converged: residual " << info.residual << " and kinetic ratio " << info.kinetic_ratio
         << " below " << o.tolerance << " at step " << st.step;
      res.message = os.str();
      return res;
    }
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
