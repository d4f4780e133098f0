#include "modes.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "kernels.hpp"
#include "newton.hpp"

namespace hmps::solver {

namespace {
double dot(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) { return a.cwiseProduct(b).sum(); }
}  // namespace

ModesResult lowest_frequencies(const Model& m, const ModesOptions& o) {
  ModesResult res;
  State ref = make_state(m);
  compute_stress(m, ref);  // H = 0: the tangent is K0
  TangentCG cg(m, Preconditioner::multigrid);
  const double mass = m.material.density * m.volume;
  auto apply_m = [&](const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& out) {
    out = mass * v;
    zero_fixed(m, out);
  };
  const int steps =
      static_cast<int>(std::min<long>(o.lanczos_steps, std::max<long>(2, m.free_dofs())));
  std::vector<Eigen::Matrix3Xd> Q, KQ;
  Eigen::Matrix3Xd q(3, m.n), w(3, m.n), kq(3, m.n), g(3, m.n);
  for (int i = 0; i < m.n; ++i)
    q.col(i) = Eigen::Vector3d(std::sin(0.37 * i + 0.1), std::cos(0.91 * i), std::sin(1.7 * i + 2));
  zero_fixed(m, q);
  cg.apply(ref, q, kq);
  double nq = std::sqrt(dot(q, kq));
  q /= nq, kq /= nq;
  std::vector<double> alpha, beta;
  for (int j = 0; j < steps; ++j) {
    Q.push_back(q);
    KQ.push_back(kq);
    apply_m(q, g);
    alpha.push_back(dot(q, g));
    const long it = cg.solve(ref, g, w, o.cg_tolerance, 100000);
    if (it < 0) return res;  // K0 not positive definite: the model is not supported
    res.cg_iterations += it;
    for (int pass = 0; pass < 2; ++pass)
      for (size_t i = 0; i < Q.size(); ++i) w -= dot(KQ[i], w) * Q[i];
    cg.apply(ref, w, kq);
    const double b = std::sqrt(std::max(0.0, dot(w, kq)));
    if (!(b > 1e-14 * std::abs(alpha.back())) || j + 1 == steps) break;
    beta.push_back(b);
    q = w / b;
    kq /= b;
  }
  const int k = static_cast<int>(alpha.size());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
  for (int i = 0; i < k; ++i) T(i, i) = alpha[i];
  for (int i = 0; i + 1 < k; ++i) T(i, i + 1) = T(i + 1, i) = beta[i];
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(T);
  // largest μ = 1/ω² first
  for (int e = k - 1; e >= 0 && static_cast<int>(res.frequencies.size()) < o.modes; --e) {
    const double mu = es.eigenvalues()[e];
    if (!(mu > 0)) break;
    res.frequencies.push_back(1 / std::sqrt(mu) / (2 * M_PI));
    Eigen::Matrix3Xd phi = Eigen::Matrix3Xd::Zero(3, m.n);
    for (int i = 0; i < k; ++i) phi += es.eigenvectors()(i, e) * Q[i];
    phi /= phi.cwiseAbs().maxCoeff();
    // non-affine share of the mode
    State s = make_state(m);
    s.u = phi;
    compute_stress(m, s);
    double na = 0, all = 0;
    for (int i = 0; i < m.n; ++i) {
      const Eigen::Map<const Eigen::Matrix3d> H(s.H.data() + 9 * i);
      for (int e2 = m.offset[i]; e2 < m.offset[i + 1]; ++e2) {
        const int j = m.neighbor[e2];
        const double wgt = m.weight(e2);
        const Eigen::Vector3d du = phi.col(j) - phi.col(i);
        na += wgt * (du - H * m.r0(e2)).squaredNorm();
        all += wgt * du.squaredNorm();
      }
    }
    res.non_affine.push_back(all > 0 ? na / all : 0);
    res.modes.push_back(phi);
  }
  return res;
}

}  // namespace hmps::solver
