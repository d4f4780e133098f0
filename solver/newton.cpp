#include "newton.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "kernels.hpp"
#include "multigrid.hpp"

namespace hmps::solver {

namespace {

double dot(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  return (a.array() * b.array()).sum();
}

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

Eigen::Matrix<double, 9, Eigen::Dynamic> stiffness_diagonal_blocks(const Model& m) {
  Eigen::Matrix<double, 9, Eigen::Dynamic> D =
      Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, m.n);
  auto alpha = [&](int k) { return m.scale.empty() ? 1.0 : m.scale[k]; };
  double ak = 1;
  auto add = [&](int i, const Eigen::Vector3d& c) {
    Eigen::Map<Eigen::Matrix3d> B(D.col(i).data());
    B += ak * m.volume *
         (m.mu * c.squaredNorm() * Eigen::Matrix3d::Identity() +
          (m.lambda + m.mu) * c * c.transpose());
  };
  for (int k = 0; k < m.n; ++k) {
    ak = alpha(k);
    const Eigen::Map<const Eigen::Matrix3d> Ak(m.Ainv.col(k).data());
    for (int e = m.offset[k]; e < m.offset[k + 1]; ++e)
      add(m.neighbor[e], Ak * m.pair_table.col(m.pair[e]).head<3>());
    add(k, -(Ak * m.wr_sum.col(k)));
  }
  // the penalty's diagonal: V c_s [Σ_j w (α_k + α_j) − α_k gᵀ A_k⁻¹ g − Σ_j α_j w² r0ᵀ A_j⁻¹ r0] I,
  // g = Σ_j w r0
  if (const double cs = m.stab_coef(); cs > 0)
    for (int k = 0; k < m.n; ++k) {
      const Eigen::Map<const Eigen::Matrix3d> Ak(m.Ainv.col(k).data());
      double sum = 0;
      for (int e = m.offset[k]; e < m.offset[k + 1]; ++e) {
        const Eigen::Vector4d t = m.pair_table.col(m.pair[e]);
        const Eigen::Vector3d wr = t.head<3>();
        const int j = m.neighbor[e];
        const Eigen::Map<const Eigen::Matrix3d> Aj(m.Ainv.col(j).data());
        sum += (alpha(k) + alpha(j)) * t[3] - alpha(j) * wr.dot(Aj * wr);
      }
      const Eigen::Vector3d g = m.wr_sum.col(k);
      Eigen::Map<Eigen::Matrix3d>(D.col(k).data()).diagonal().array() +=
          m.volume * cs * (sum - alpha(k) * g.dot(Ak * g));
    }
  // a mirrored model's rows are weighted (kernels: weight_rows); ghosts are fixed
  if (m.mirrored())
    for (int i = 0; i < m.real(); ++i) D.col(i) *= m.mirror.weight[i];
  return D;
}

std::vector<Eigen::Matrix3d> block_jacobi_inverse(const Model& m) {
  const Eigen::Matrix<double, 9, Eigen::Dynamic> D = stiffness_diagonal_blocks(m);
  std::vector<Eigen::Matrix3d> inv(m.n);
  for (int i = 0; i < m.n; ++i) {
    Eigen::Matrix3d B = Eigen::Map<const Eigen::Matrix3d>(D.col(i).data());
    for (int c = 0; c < 3; ++c)
      if (m.fixed[i] >> c & 1) {
        B.row(c).setZero();
        B.col(c).setZero();
        B(c, c) = 1;
      }
    inv[i] = B.inverse();
  }
  return inv;
}

TangentCG::~TangentCG() = default;

TangentCG::TangentCG(const Model& m, Preconditioner pc, const MultigridOptions& mo)
    : m_(m), r_(3, m.n), z_(3, m.n), p_(3, m.n), q_(3, m.n) {
  if (pc == Preconditioner::none) return;
  minv_ = block_jacobi_inverse(m);
  if (pc == Preconditioner::multigrid && m.n >= mo.min_particles &&
      m.stabilisation >= mo.min_stabilisation)
    mg_ = std::make_unique<Multigrid>(m, minv_, mo);
}

Preconditioner TangentCG::kind() const {
  return mg_             ? Preconditioner::multigrid
         : minv_.empty() ? Preconditioner::none
                         : Preconditioner::block_jacobi;
}

void TangentCG::precondition(const Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& z) {
  if (mg_) {
    mg_->apply(r, z);
    return;
  }
  if (minv_.empty()) {
    z = r;
    return;
  }
#pragma omp parallel for schedule(static)
  for (int i = 0; i < m_.n; ++i) z.col(i) = minv_[i] * r.col(i);
  zero_fixed(m_, z);
}

void TangentCG::apply(const State& st, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& out) {
  tangent_product(m_, st, v, scratch_, out);
  out *= -m_.volume;
  zero_fixed(m_, out);
}

long TangentCG::solve(const State& st, const Eigen::Matrix3Xd& b, Eigen::Matrix3Xd& x, double tol,
                      long max_it) {
  x.setZero(3, m_.n);
  if (mg_) mg_->update(st);
  r_ = b;
  zero_fixed(m_, r_);
  precondition(r_, z_);
  p_ = z_;
  double rz = dot(r_, z_);
  const double r0 = r_.norm();
  long k = 0;
  for (; k < max_it && r_.norm() > tol * r0; ++k) {
    apply(st, p_, q_);
    const double pq = dot(p_, q_);
    if (!(pq > 0)) {
      curvature = pq;
      return -1;
    }
    const double a = rz / pq;
    x += a * p_;
    r_ -= a * q_;
    precondition(r_, z_);
    const double rz1 = dot(r_, z_);
    p_ = z_ + (rz1 / rz) * p_;
    rz = rz1;
  }
  return k;
}

StaticResult solve_newton(const Model& m, State& st, const NewtonOptions& o, NewtonStats* stats) {
  StaticResult res;
  NewtonStats local;
  NewtonStats& ns = stats ? *stats : local;
  const double fnorm = o.load_scale * m.load_norm();
  Eigen::Matrix3Xd r(3, m.n), x(3, m.n), z(3, m.n), u0(3, m.n);
  TangentScratch scratch;
  StressSums ss;
  TangentCG cg(m, o.preconditioner, o.multigrid);
  // linear: the tangent at the reference state, and the residual f_ext − K0 u
  State ref;
  if (o.linear) {
    ref = make_state(m);
    compute_stress(m, ref);
  }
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
    res.last.step = ns.newton_iterations;
    res.last.residual = rel;
    res.last.load_scale = o.load_scale;
    res.last.elastic = ss.elastic_energy;
    res.last.min_det = ss.min_det;
    res.last.external_work = o.load_scale * (m.load.array() * st.u.array()).sum();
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
    // conjugate gradients on K x = r, K = −V ∂f/∂u, from x = 0
    // forcing term: Newton aims a decade below the target; a linear solve hits it in one go
    const double cg_tol = o.linear ? std::min(0.5, std::max(1e-14, 0.5 * o.tolerance / rel))
                                   : std::min(0.1, std::max(1e-14, 0.1 * o.tolerance / rel));
    const long k = cg.solve(tan, r, x, cg_tol, o.max_cg);
    if (k < 0) {
      res.stop = Stop::diverged;
      res.message = "diverged: the tangent stiffness is not positive definite (p.Kp = " +
                    std::to_string(cg.curvature) + ") at Newton iteration " + std::to_string(it) +
                    "; the structure may have lost stability";
      return res;
    }
    ns.cg_iterations += k;
    ++ns.newton_iterations;
    // backtracking line search on the residual norm
    u0 = st.u;
    double step = 1;
    bool accepted = false;
    for (int ls = 0; ls <= o.line_search; ++ls, step *= 0.5) {
      st.u = u0 + step * x;
      const double rn1 = eval(z);
      if (rn1 < rn) {
        rn = rn1;
        r = z;
        accepted = true;
        break;
      }
    }
    if (!accepted) {
      st.u = u0;
      res.stop = Stop::diverged;
      res.message =
          "diverged: no step along the Newton direction reduces the residual at "
          "Newton iteration " +
          std::to_string(it);
      return res;
    }
  }
  res.stop = Stop::step_limit;
  res.message = "Newton iteration limit " + std::to_string(o.max_newton) + " reached (residual " +
                std::to_string(res.last.residual) + ")";
  return res;
}

StaticResult solve_newton_path(const Model& m, State& st, double from, double to,
                               const PathOptions& o, NewtonStats* stats, const PathObserver& obs) {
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
      solve_newton(m, st, lin, &inc);
    }
    StaticResult r = solve_newton(m, st, no, &inc);
    if (r.stop != Stop::converged && (lambda > 0 || !std::isnan(lambda_prev))) {
      st.u = u_ok;  // the predictor can overshoot: retry from the last equilibrium
      r = solve_newton(m, st, no, &inc);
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
