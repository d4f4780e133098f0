#include "lanczos.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "cg.hpp"
#include "kernels.hpp"

namespace hmps::solver {

namespace {
double dot(const Eigen::Matrix3Xd& a, const Eigen::Matrix3Xd& b) { return a.cwiseProduct(b).sum(); }
}  // namespace

Eigen::Matrix3Xd K0LanczosResult::ritz_vector(int e) const {
  Eigen::Matrix3Xd phi = Eigen::Matrix3Xd::Zero(3, basis.empty() ? 0 : basis[0].cols());
  for (int i = 0; i < static_cast<int>(basis.size()); ++i) phi += y(i, e) * basis[i];
  const double top = phi.cwiseAbs().maxCoeff();
  return top > 0 ? Eigen::Matrix3Xd(phi / top) : phi;
}

K0LanczosResult k0_lanczos(const Model& m, const FieldOperator& B, Eigen::Matrix3Xd q, int steps,
                           double cg_tolerance,
                           const std::function<void(int, int, long)>& progress) {
  K0LanczosResult res;
  State ref = make_state(m);
  compute_stress(m, ref);  // H = 0: the tangent at the reference is K0
  TangentCG cg(m, Preconditioner::multigrid);
  steps = static_cast<int>(std::min<long>(steps, std::max<long>(2, m.free_dofs())));
  std::vector<Eigen::Matrix3Xd> KQ;  // K0 times the basis
  Eigen::Matrix3Xd w(3, m.n), kq(3, m.n), g(3, m.n);
  zero_fixed(m, q);
  cg.apply(ref, q, kq);
  const double nq = std::sqrt(dot(q, kq));
  q /= nq, kq /= nq;
  std::vector<double> alpha, beta;
  for (int j = 0; j < steps; ++j) {
    res.basis.push_back(q);
    KQ.push_back(kq);
    B(q, g);
    alpha.push_back(dot(q, g));
    const long it = cg.solve(ref, g, w, cg_tolerance, 100000);
    if (it < 0) return res;
    res.cg_iterations += it;
    if (progress) progress(j + 1, steps, res.cg_iterations);
    // full re-orthogonalisation in the K0 inner product: w -= Σ q_i (q_iᵀ K0 w)
    for (int pass = 0; pass < 2; ++pass)
      for (size_t i = 0; i < res.basis.size(); ++i) w -= dot(KQ[i], w) * res.basis[i];
    cg.apply(ref, w, kq);
    const double b = std::sqrt(std::max(0.0, dot(w, kq)));
    if (!(b > 1e-14 * std::abs(alpha.back())) || j + 1 == steps) break;
    beta.push_back(b);
    q = w / b;
    kq /= b;
  }
  // the tridiagonal projection and its eigenpairs
  const int k = static_cast<int>(alpha.size());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
  for (int i = 0; i < k; ++i) T(i, i) = alpha[i];
  for (int i = 0; i + 1 < k; ++i) T(i, i + 1) = T(i + 1, i) = beta[i];
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(T);
  res.mu = es.eigenvalues();
  res.y = es.eigenvectors();
  res.ok = true;
  return res;
}

}  // namespace hmps::solver
