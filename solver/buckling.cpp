#include "buckling.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "kernels.hpp"
#include "lanczos.hpp"
#include "newton.hpp"

namespace hmps::solver {

BucklingResult linear_buckling(const Model& m, const BucklingOptions& o) {
  BucklingResult res;
  // pre-buckling: the small-strain solution and its stress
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
  double peak = 0, most_compressive = 0;  // largest |principal stress|, most negative one [Pa]
  for (int i = 0; i < m.n; ++i) {
    const Eigen::Map<const Eigen::Matrix3d> H(pre.H.data() + 9 * i);
    const Eigen::Matrix3d eps = 0.5 * (H + H.transpose());
    Eigen::Matrix3d s = 2 * m.mu * eps;
    s.diagonal().array() += m.lambda * eps.trace();
    Eigen::Map<Eigen::Matrix3d>(S.col(i).data()) = s;
    const Eigen::Vector3d ps = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(s).eigenvalues();
    peak = std::max(peak, ps.cwiseAbs().maxCoeff());
    most_compressive = std::min(most_compressive, ps[0]);
  }
  // a member is in compression where a principal stress is negative beyond round-off and
  // solver tolerance: 1e-3 of the largest principal stress (strain would not do: a bar in
  // tension contracts laterally)
  res.compressed = most_compressive < -o.compression_threshold * peak;
  res.compression_ratio = peak > 0 ? -most_compressive / peak : 0;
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
  // Lanczos for K_G φ = μ K0 φ in the K0 inner product, from a smooth vector (the pre-buckling
  // shape plus a lateral perturbation)
  Eigen::Matrix3Xd q(3, m.n), g(3, m.n);
  for (int i = 0; i < m.n; ++i)
    q.col(i) = pre.u.col(i) + Eigen::Vector3d(0.3, 0.7, 0.5) * pre.u.norm() /
                                  std::sqrt(double(m.n)) * std::sin(7.1 * i);
  const K0LanczosResult lz = k0_lanczos(m, kg, q, o.lanczos_steps, o.cg_tolerance, o.progress);
  res.cg_iterations += lz.cg_iterations;
  if (!lz.ok) {
    res.message = "K0 is not positive definite: the structure is not supported";
    return res;
  }
  // most negative μ first ↔ smallest positive λ = −1/μ
  for (int e = 0; e < lz.mu.size() && static_cast<int>(res.load_factors.size()) < o.modes; ++e) {
    const double mu = lz.mu[e];
    if (!(mu < 0)) break;
    res.load_factors.push_back(-1 / mu);
    res.modes.push_back(lz.ritz_vector(e));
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
