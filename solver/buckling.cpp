#include "buckling.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "kernels.hpp"
#include "newton.hpp"

namespace hmps::solver {

namespace {
double dot(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) { return a.cwiseProduct(b).sum(); }
}  // namespace

BucklingResult linear_buckling(const Model& m, const BucklingOptions& o) {
  BucklingResult res;
  // pre-buckling: the small-strain solution and its stress
  State ref = make_state(m);
  compute_stress(m, ref);  // H = 0: the tangent at the reference is K0
  State pre = make_state(m);
  NewtonOptions lin;
  lin.linear = true;
  lin.tolerance = o.static_tolerance;
  NewtonStats ls;
  const StaticResult sr = solve_newton(m, pre, lin, &ls);
  res.cg_iterations += ls.cg_iterations;
  if (sr.stop != Stop::converged) {
    res.message = "the pre-buckling solve failed: " + sr.message;
    return res;
  }
  res.prebuckling = pre.u;
  TensorField S(9, m.n);
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Map<const Eigen::Matrix3d> H(pre.H.data() + 9 * i);
    const Eigen::Matrix3d eps = 0.5 * (H + H.transpose());
    Eigen::Matrix3d s = 2 * m.mu * eps;
    s.diagonal().array() += m.lambda * eps.trace();
    Eigen::Map<Eigen::Matrix3d>(S.col(i).data()) = s;
    if (!res.compressed)
      res.compressed = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(eps).eigenvalues()[0] < 0;
  }
  if (!res.compressed) {
    res.message = "no particle is in compression: nothing can buckle under this load";
    return res;
  }
  TangentScratch scratch;
  auto kg = [&](const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& out) {
    geometric_product(m, S, v, scratch, out);
    out *= -m.volume;
    zero_fixed(m, out);
  };
  TangentCG cg(m, Preconditioner::multigrid);

  // Lanczos for K_G φ = μ K0 φ in the K0 inner product
  const int steps = std::min<long>(o.lanczos_steps, std::max<long>(2, m.free_dofs()));
  std::vector<Eigen::Matrix3Xd> Q, KQ;  // basis and K0 times basis
  Eigen::Matrix3Xd q = Eigen::Matrix3Xd::Zero(3, m.n), w(3, m.n), kq(3, m.n), g(3, m.n);
  // start: a smooth vector (the pre-buckling shape plus a lateral perturbation)
  for (int i = 0; i < m.n; ++i)
    q.col(i) = pre.u.col(i) + Eigen::Vector3d(0.3, 0.7, 0.5) * pre.u.norm() /
                                  std::sqrt(double(m.n)) * std::sin(7.1 * i);
  zero_fixed(m, q);
  cg.apply(ref, q, kq);
  double nq = std::sqrt(dot(q, kq));
  q /= nq, kq /= nq;
  std::vector<double> alpha, beta;
  for (int j = 0; j < steps; ++j) {
    Q.push_back(q);
    KQ.push_back(kq);
    kg(q, g);
    alpha.push_back(dot(q, g));
    const long it = cg.solve(ref, g, w, o.cg_tolerance, 100000);
    if (it < 0) {
      res.message = "K0 is not positive definite: the structure is not supported";
      return res;
    }
    res.cg_iterations += it;
    if (o.progress) o.progress(j + 1, steps, res.cg_iterations);
    // full re-orthogonalisation in the K0 inner product: w -= Σ q_i (q_iᵀ K0 w)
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
  // most negative μ first ↔ smallest positive λ = −1/μ
  for (int e = 0; e < k && static_cast<int>(res.load_factors.size()) < o.modes; ++e) {
    const double mu = es.eigenvalues()[e];
    if (!(mu < 0)) break;
    res.load_factors.push_back(-1 / mu);
    Eigen::Matrix3Xd phi = Eigen::Matrix3Xd::Zero(3, m.n);
    for (int i = 0; i < k; ++i) phi += es.eigenvectors()(i, e) * Q[i];
    phi /= phi.cwiseAbs().maxCoeff();
    res.modes.push_back(phi);
  }
  if (res.load_factors.empty()) {
    res.message = "no buckling mode: the load does not compress the structure";
    return res;
  }
  // indicator: the released initial-stress energy of mode 1 per particle
  {
    const Eigen::Matrix3Xd& phi = res.modes[0];
    kg(phi, g);  // K_G φ; per particle φ_i · (K_G φ)_i splits φᵀ K_G φ (not exactly local)
    res.indicator = Eigen::VectorXd::Zero(m.n);
    double sum = 0;
    for (int i = 0; i < m.n; ++i) {
      const double e = -phi.col(i).dot(g.col(i));
      res.indicator[i] = std::max(0.0, e);
      sum += res.indicator[i];
    }
    if (sum > 0) res.indicator /= sum;
  }
  res.ok = true;
  return res;
}

}  // namespace hmps::solver
