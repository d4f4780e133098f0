#include "time_step.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <functional>
#include <random>

#include "kernels.hpp"

namespace hmps::solver {

namespace {

// largest eigenvalue of a symmetric operator on the free components, by Lanczos
double lanczos_max(const Model& m,
                   const std::function<void(const Eigen::Matrix3Xd&, Eigen::Matrix3Xd&)>& op) {
  const int steps = std::min<long>(40, std::max<long>(2, m.free_dofs()));
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> uni(-1, 1);
  Eigen::Matrix3Xd q(3, m.n);
  for (int i = 0; i < m.n; ++i)
    for (int c = 0; c < 3; ++c) q(c, i) = uni(rng);
  zero_fixed(m, q);
  q /= q.norm();
  std::vector<Eigen::Matrix3Xd> basis{q};
  std::vector<double> alpha, beta;
  Eigen::Matrix3Xd w(3, m.n);
  for (int k = 0; k < steps; ++k) {
    op(basis.back(), w);
    zero_fixed(m, w);
    const double a = (w.array() * basis.back().array()).sum();
    alpha.push_back(a);
    for (const auto& b : basis)
      w -= (w.array() * b.array()).sum() * b;  // full re-orthogonalisation
    const double nb = w.norm();
    if (nb < 1e-12 * std::abs(a) || k + 1 == steps) break;
    beta.push_back(nb);
    basis.push_back(w / nb);
  }
  const int k = static_cast<int>(alpha.size());
  Eigen::MatrixXd T = Eigen::MatrixXd::Zero(k, k);
  for (int i = 0; i < k; ++i) {
    T(i, i) = alpha[i];
    if (i + 1 < k) T(i, i + 1) = T(i + 1, i) = beta[i];
  }
  return Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd>(T).eigenvalues().maxCoeff();
}

}  // namespace

Spectrum estimate_spectrum(const Model& m) {
  Spectrum sp;
  if (m.n == 0) return sp;
  // elastic: y = −(1/ρ) (∂f/∂u) x at the reference state, by the exact tangent product
  State st = make_state(m);
  compute_stress(m, st);
  TangentScratch scratch;
  auto elastic = [&](const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& y) {
    tangent_product(m, st, x, scratch, y);
    y /= -m.material.density;
  };
  const double lam_el = lanczos_max(m, elastic);
  // viscous: y_i = (2d/(λ n0)) Σ_j w (x_i − x_j)
  const double k = 6.0 / (m.lap_lambda * m.n0);
  auto viscous = [&](const Eigen::Matrix3Xd& x, Eigen::Matrix3Xd& y) {
    y.setZero(3, m.n);
    for (int i = 0; i < m.n; ++i)
      for (int e = m.offset[i]; e < m.offset[i + 1]; ++e)
        y.col(i) += k * m.weight(i, e) * (x.col(i) - x.col(m.neighbor[e]));
  };
  const double lam_v = lanczos_max(m, viscous);
  const double margin = 1.03;
  sp.omega_max = std::sqrt(std::max(lam_el, 0.0) * margin);
  sp.visc_max = std::max(lam_v, 0.0) * margin;
  return sp;
}

double alpha_limit(const Model& m, const Spectrum& sp, double nu) {
  // with dt = α l0/c: (ω α l0/c)² + 2 ν ν_max α l0/c = 4, positive root in α
  const double c = p_wave_speed(m.material);
  const double A = std::pow(sp.omega_max * m.l0 / c, 2);
  const double B = 2 * nu * sp.visc_max * m.l0 / c;
  if (A <= 0) return B > 0 ? 4 / B : 1e300;
  return (-B + std::sqrt(B * B + 16 * A)) / (2 * A);
}

}  // namespace hmps::solver
