#include "newton.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>

#include "cg.hpp"
#include "kernels.hpp"

namespace hmps::solver {

namespace {

// residual V f(u) + f_ext on the free components; returns its norm and the stress-pass sums
double residual(const Model& m, State& st, Eigen::Matrix3Xd& r, StressSums* sums, double scale) {
  const StressSums ss = compute_stress(m, st);
  if (sums) *sums = ss;
  compute_force(m, st, r);
  r = m.volume * r + scale * m.load;
  zero_fixed(m, r);
  return ss.finite ? r.norm() : INFINITY;
}

}  // namespace

StepInfo static_step_info(const Model& m, const State& st, const StressSums& ss, int newton,
                          double residual, double load_scale) {
  StepInfo info;
  info.step = newton;
  info.residual = residual;
  info.load_scale = load_scale;
  info.elastic = ss.elastic_energy;
  info.min_det = ss.min_det;
  info.external_work = load_scale * (m.load.array() * st.u.array()).sum();
  return info;
}

double newton_forcing(const NewtonOptions& o, double rel) {
  const double f = o.linear ? 0.5 : 0.1;
  return std::min(f, std::max(1e-14, f * o.tolerance / rel));
}

std::string newton_no_descent_message(int iteration) {
  return "diverged: no step along the Newton direction reduces the residual at Newton "
         "iteration " +
         std::to_string(iteration);
}

std::string newton_limit_message(int max_newton, double residual) {
  return "Newton iteration limit " + std::to_string(max_newton) + " reached (residual " +
         std::to_string(residual) + ")";
}

StaticResult solve_newton(const Model& m, State& st, const NewtonOptions& o, NewtonStats* stats,
                          TangentCG* reuse) {
  StaticResult res;
  NewtonStats local;
  NewtonStats& ns = stats ? *stats : local;
  const double fnorm = o.load_scale * m.load_norm();
  Eigen::Matrix3Xd r(3, m.n), x(3, m.n);  // residual, Newton step (no copies: see below)
  StressSums ss;
  std::unique_ptr<TangentCG> own;
  if (!reuse) own = std::make_unique<TangentCG>(m, o.preconditioner, o.multigrid);
  TangentCG& cg = reuse ? *reuse : *own;
  TangentScratch& scratch = cg.scratch();
  // linear: the tangent at the reference state (an empty state: H = 0, see tangent_product),
  // and the residual f_ext − K0 u
  const State ref;
  const State& tan = o.linear ? ref : st;
  auto eval = [&](Eigen::Matrix3Xd& out) {
    if (!o.linear) return residual(m, st, out, &ss, o.load_scale);
    tangent_product(m, ref, st.u, scratch, out);
    out = m.volume * out + o.load_scale * m.load;
    zero_fixed(m, out);
    return out.allFinite() ? out.norm() : INFINITY;
  };
  double rn = eval(r);
  auto fill = [&](double rel) {
    res.last = static_step_info(m, st, ss, ns.newton_iterations, rel, o.load_scale);
  };
  for (int it = 0; it <= o.max_newton; ++it) {
    const double rel = fnorm > 0 ? rn / fnorm : 0;
    fill(rel);
    if (rel < o.tolerance) {
      if (o.linear) {
        ss = compute_stress(m, st);  // H at the solution, for outputs
        res.last.elastic = ss.elastic_energy;
        res.last.min_det = ss.min_det;
      }
      res.stop = Stop::converged;
      std::ostringstream os;
      os << "converged: residual " << rel << " below " << o.tolerance << " after "
         << ns.newton_iterations << " Newton iterations and " << ns.cg_iterations
         << " CG iterations";
      res.message = os.str();
      return res;
    }
    if (it == o.max_newton) break;
    // conjugate gradients on K x = r, K = −V ∂f/∂u, from x = 0 (r becomes the CG's residual)
    const long k = cg.solve(tan, r, x, newton_forcing(o, rel), o.max_cg);
    if (k < 0) {
      res.stop = Stop::diverged;
      res.message = "diverged: the tangent stiffness is not positive definite (p.Kp = " +
                    std::to_string(cg.curvature) + ") at Newton iteration " + std::to_string(it) +
                    "; the structure may have lost stability";
      return res;
    }
    ns.cg_iterations += k;
    ++ns.newton_iterations;
    // backtracking line search on the residual norm, in place: u moves from its start by
    // step · x, and each trial's residual goes into r (no copy of u or r is kept)
    double step = 1, taken = 0;
    bool accepted = false;
    for (int ls = 0; ls <= o.line_search; ++ls, step *= 0.5) {
      st.u += (step - taken) * x;
      taken = step;
      const double rn1 = eval(r);
      if (rn1 < rn) {
        rn = rn1;
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      st.u -= taken * x;
      res.stop = Stop::diverged;
      res.message = newton_no_descent_message(it);
      return res;
    }
  }
  res.stop = Stop::step_limit;
  res.message = newton_limit_message(o.max_newton, res.last.residual);
  return res;
}

StaticResult solve_newton_path(const Model& m, State& st, double from, double to,
                               const PathOptions& o, NewtonStats* stats, const PathObserver& obs,
                               TangentCG* reuse) {
  std::unique_ptr<TangentCG> own;
  if (!reuse) own = std::make_unique<TangentCG>(m, o.newton.preconditioner, o.newton.multigrid);
  TangentCG* cg = reuse ? reuse : own.get();
  NewtonStats local;
  NewtonStats& ns = stats ? *stats : local;
  StaticResult res;
  res.stop = Stop::converged;
  double lambda = from, step = o.initial_step * (to - from);
  Eigen::Matrix3Xd u_ok = st.u, u_prev;
  double lambda_prev = NAN;  // the equilibrium before u_ok (secant predictor)
  while (lambda < to) {
    const double next = std::min(to, lambda + step);
    NewtonOptions no = o.newton;
    no.load_scale = next;
    NewtonStats inc;
    // predictor: the secant through the last two equilibria; with one, the converged state
    // scaled to the new load (exact for a linear response); from the unloaded state, the
    // small-strain solution
    if (!std::isnan(lambda_prev)) {
      st.u = u_ok + (u_ok - u_prev) * ((next - lambda) / (lambda - lambda_prev));
    } else if (lambda > 0) {
      st.u = u_ok * (next / lambda);
    } else {
      NewtonOptions lin = no;
      lin.linear = true;
      st.u = u_ok;
      solve_newton(m, st, lin, &inc, cg);
    }
    StaticResult r = solve_newton(m, st, no, &inc, cg);
    if (r.stop != Stop::converged && (lambda > 0 || !std::isnan(lambda_prev))) {
      st.u = u_ok;  // the predictor can overshoot: retry from the last equilibrium
      r = solve_newton(m, st, no, &inc, cg);
    }
    ns.newton_iterations += inc.newton_iterations;
    ns.cg_iterations += inc.cg_iterations;
    if (r.stop == Stop::converged) {
      lambda_prev = lambda;
      u_prev = u_ok;
      lambda = next;
      u_ok = st.u;
      res = r;
      if (obs) obs(lambda, st);
      if (inc.newton_iterations <= o.fast_iterations) step *= 1.5;
      continue;
    }
    st.u = u_ok;
    step *= 0.5;
    if (step < o.min_step * (to - from)) {
      res = r;
      res.stop = Stop::diverged;
      std::ostringstream os;
      const StressSums ss = compute_stress(m, st);
      // where the last equilibrium is most compressed: the particle with the smallest det F
      int worst = 0;
      double dmin = INFINITY;
      for (int i = 0; i < m.n; ++i) {
        const double d =
            (Eigen::Matrix3d::Identity() + Eigen::Map<const Eigen::Matrix3d>(st.H.data() + 9 * i))
                .determinant();
        if (d < dmin) dmin = d, worst = i;
      }
      os << "the load path stops at load factor " << lambda << " (" << r.message
         << "); increments below " << o.min_step << " of the range fail; smallest det F "
         << ss.min_det << " at the particle at (" << m.X(0, worst) << ", " << m.X(1, worst) << ", "
         << m.X(2, worst) << ") m";
      res.message = os.str();
      res.last.load_scale = lambda;
      return res;
    }
  }
  return res;
}

}  // namespace hmps::solver
