#include "static_solve.hpp"

#include <cmath>
#include <sstream>

#include "kernels.hpp"

namespace hmps::solver {

double load_scale_at(const StaticOptions& o, double t) {
  if (o.strategy == Strategy::load_increment && o.ramp_time > 0)
    return std::min(1.0, t / o.ramp_time);
  return 1.0;
}

StaticResult solve_static(const Model& m, State& st, const StaticOptions& o,
                          const StepObserver& observer) {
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
      os << "converged: residual " << info.residual << " and kinetic ratio "
         << info.kinetic_ratio << " below " << o.tolerance << " at step " << st.step;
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
