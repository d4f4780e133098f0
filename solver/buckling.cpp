#include "buckling.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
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

double southwell_load_factor(const std::vector<double>& lam, const std::vector<double>& amp,
                             double l1) {
  double sx = 0, sy = 0, sxx = 0, sxy = 0;
  int cnt = 0;
  for (size_t k = 0; k < lam.size(); ++k)
    if (lam[k] > 0.3 * l1 && lam[k] < 0.95 * l1) {
      const double x = amp[k], y = amp[k] / lam[k];
      sx += x, sy += y, sxx += x * x, sxy += x * y, ++cnt;
    }
  const double slope = cnt >= 2 ? (cnt * sxy - sx * sy) / (cnt * sxx - sx * sx) : NAN;
  return 1 / slope;
}

double takeoff_load_factor(const std::vector<double>& lam, const std::vector<double>& amp,
                           double l1) {
  const double slope0 = lam.size() > 1 ? amp[1] / lam[1] * (1 - lam[1] / l1) : NAN;
  for (size_t k = 1; k < lam.size(); ++k)
    if (std::abs(amp[k]) > 10 * std::abs(slope0) * lam[k]) return lam[k];
  return NAN;
}

ImperfectPath imperfect_path(const Model& m, const BucklingResult& br,
                             const ImperfectPathOptions& o) {
  const auto t0 = std::chrono::steady_clock::now();
  Model mi = m;
  const Eigen::Matrix3Xd& phi = br.modes[0];
  mi.load += o.imperfection * m.load.norm() / phi.norm() * phi;
  const double l1 = br.load_factors[0];
  // the particles where mode 1 peaks, and the load direction
  std::vector<int> peak;
  for (int i = 0; i < m.n; ++i)
    if (phi.col(i).norm() >= 0.99) peak.push_back(i);
  auto amplitude = [&](const State& st) {
    double s = 0;
    for (int i : peak) s += st.u.col(i).dot(phi.col(i)) / phi.col(i).squaredNorm();
    return s / static_cast<double>(peak.size());
  };
  const Eigen::Vector3d dir = m.load.rowwise().sum().normalized();
  auto lateral = [&](const State& st) {
    double s = 0;
    for (int i : peak) s += (st.u.col(i) - st.u.col(i).dot(dir) * dir).norm();
    return s / static_cast<double>(peak.size());
  };
  ImperfectPath p;
  p.load_factor = {0}, p.amplitude = {0}, p.lateral = {0};
  p.state = make_state(mi);
  PathOptions po;
  po.initial_step = 0.05;
  po.newton.tolerance = 1e-8;
  po.newton.max_cg = 5000;  // near the critical load a failing increment is cut back quickly
  po.newton.max_newton = 15;
  p.result =
      solve_newton_path(mi, p.state, 0, o.to * l1, po, nullptr, [&](double lf, const State& x) {
        p.load_factor.push_back(lf);
        p.amplitude.push_back(amplitude(x));
        p.lateral.push_back(lateral(x));
        if (o.progress) o.progress(lf, p.amplitude.back());
      });
  p.southwell = southwell_load_factor(p.load_factor, p.amplitude, l1);
  p.takeoff = takeoff_load_factor(p.load_factor, p.amplitude, l1);
  p.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return p;
}

}  // namespace hmps::solver
