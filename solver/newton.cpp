#include "newton.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <sstream>

#include "kernels.hpp"

namespace hmps::solver {

namespace {

void mask(const Model& m, Eigen::Matrix3Xd& x) {
  for (int i = 0; i < m.n; ++i)
    if (m.fixed[i])
      for (int c = 0; c < 3; ++c)
        if (m.fixed[i] >> c & 1) x(c, i) = 0;
}

double dot(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) {
  return (a.array() * b.array()).sum();
}

// residual V f(u) + f_ext on the free components; returns its norm and the stress-pass sums
double residual(const Model& m, State& st, Eigen::Matrix3Xd& r, StressSums* sums = nullptr) {
  const StressSums ss = compute_stress(m, st);
  if (sums) *sums = ss;
  compute_force(m, st, r);
  r = m.volume * r + m.load;
  mask(m, r);
  return ss.finite ? r.norm() : INFINITY;
}

}  // namespace

Eigen::Matrix<double, 9, Eigen::Dynamic> stiffness_diagonal_blocks(const Model& m) {
  Eigen::Matrix<double, 9, Eigen::Dynamic> D = Eigen::Matrix<double, 9, Eigen::Dynamic>::Zero(9, m.n);
  auto add = [&](int i, const Eigen::Vector3d& c) {
    Eigen::Map<Eigen::Matrix3d> B(D.col(i).data());
    B += m.volume * (m.mu * c.squaredNorm() * Eigen::Matrix3d::Identity() +
                     (m.lambda + m.mu) * c * c.transpose());
  };
  for (int k = 0; k < m.n; ++k) {
    const Eigen::Map<const Eigen::Matrix3d> Ak(m.Ainv.col(k).data());
    for (int e = m.offset[k]; e < m.offset[k + 1]; ++e)
      add(m.neighbor[e], Ak * m.pair_table.col(m.pair[e]).head<3>());
    add(k, -(Ak * m.wr_sum.col(k)));
  }
  // the penalty's diagonal: V c_s [2 Σ_j w − gᵀ A_k⁻¹ g − Σ_j w² r0ᵀ A_j⁻¹ r0] I, g = Σ_j w r0
  if (const double cs = m.stab_coef(); cs > 0)
    for (int k = 0; k < m.n; ++k) {
      const Eigen::Map<const Eigen::Matrix3d> Ak(m.Ainv.col(k).data());
      double sum = 0;
      for (int e = m.offset[k]; e < m.offset[k + 1]; ++e) {
        const Eigen::Vector4d t = m.pair_table.col(m.pair[e]);
        const Eigen::Vector3d wr = t.head<3>();
        const Eigen::Map<const Eigen::Matrix3d> Aj(m.Ainv.col(m.neighbor[e]).data());
        sum += 2 * t[3] - wr.dot(Aj * wr);
      }
      const Eigen::Vector3d g = m.wr_sum.col(k);
      Eigen::Map<Eigen::Matrix3d>(D.col(k).data()).diagonal().array() +=
          m.volume * cs * (sum - g.dot(Ak * g));
    }
  return D;
}

StaticResult solve_newton(const Model& m, State& st, const NewtonOptions& o, NewtonStats* stats) {
  StaticResult res;
  NewtonStats local;
  NewtonStats& ns = stats ? *stats : local;
  const double fnorm = m.load_norm();
  Eigen::Matrix3Xd r(3, m.n), x(3, m.n), p(3, m.n), q(3, m.n), z(3, m.n), u0(3, m.n);
  TangentScratch scratch;
  StressSums ss;
  // block-Jacobi preconditioner: inverse diagonal blocks on the free components
  std::vector<Eigen::Matrix3d> Minv;
  if (o.block_jacobi) {
    const Eigen::Matrix<double, 9, Eigen::Dynamic> D = stiffness_diagonal_blocks(m);
    Minv.resize(m.n);
    for (int i = 0; i < m.n; ++i) {
      Eigen::Matrix3d B = Eigen::Map<const Eigen::Matrix3d>(D.col(i).data());
      for (int c = 0; c < 3; ++c)
        if (m.fixed[i] >> c & 1) {
          B.row(c).setZero();
          B.col(c).setZero();
          B(c, c) = 1;
        }
      Minv[i] = B.inverse();
    }
  }
  auto precondition = [&](const Eigen::Matrix3Xd& r_in, Eigen::Matrix3Xd& z_out) {
    if (Minv.empty()) {
      z_out = r_in;
      return;
    }
    for (int i = 0; i < m.n; ++i) z_out.col(i) = Minv[i] * r_in.col(i);
    mask(m, z_out);
  };
  // linear: the tangent at the reference state, and the residual f_ext − K0 u
  State ref;
  if (o.linear) {
    ref = make_state(m);
    compute_stress(m, ref);
  }
  const State& tan = o.linear ? ref : st;
  auto eval = [&](Eigen::Matrix3Xd& out) {
    if (!o.linear) return residual(m, st, out, &ss);
    tangent_product(m, ref, st.u, scratch, out);
    out = m.volume * out + m.load;
    mask(m, out);
    return out.allFinite() ? out.norm() : INFINITY;
  };
  double rn = eval(r);
  auto fill = [&](double rel) {
    res.last.step = ns.newton_iterations;
    res.last.residual = rel;
    res.last.load_scale = 1;
    res.last.elastic = ss.elastic_energy;
    res.last.min_det = ss.min_det;
    res.last.external_work = (m.load.array() * st.u.array()).sum();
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
    x.setZero();
    Eigen::Matrix3Xd rc = r, zc(3, m.n);
    precondition(rc, zc);
    p = zc;
    double rz = dot(rc, zc);
    const double r0 = r.norm();
    long k = 0;
    for (; k < o.max_cg && rc.norm() > cg_tol * r0; ++k) {
      tangent_product(m, tan, p, scratch, q);
      q *= -m.volume;
      mask(m, q);
      const double pq = dot(p, q);
      if (!(pq > 0)) {
        res.stop = Stop::diverged;
        res.message = "diverged: the tangent stiffness is not positive definite (p.Kp = " +
                      std::to_string(pq) + ") at Newton iteration " + std::to_string(it) +
                      "; the structure may have lost stability";
        return res;
      }
      const double a = rz / pq;
      x += a * p;
      rc -= a * q;
      precondition(rc, zc);
      const double rz1 = dot(rc, zc);
      p = zc + (rz1 / rz) * p;
      rz = rz1;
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
      res.message = "diverged: no step along the Newton direction reduces the residual at "
                    "Newton iteration " + std::to_string(it);
      return res;
    }
  }
  res.stop = Stop::step_limit;
  res.message = "Newton iteration limit " + std::to_string(o.max_newton) + " reached (residual " +
                std::to_string(res.last.residual) + ")";
  return res;
}

}  // namespace hmps::solver
