#include "modes.hpp"

#include <Eigen/Dense>
#include <cmath>

#include "kernels.hpp"
#include "lanczos.hpp"

namespace hmps::solver {

ModesResult lowest_frequencies(const Model& m, const ModesOptions& o) {
  ModesResult res;
  const double mass = m.material.density * m.volume;
  auto apply_m = [&](const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& out) {
    out = mass * v;
    zero_fixed(m, out);
  };
  Eigen::Matrix3Xd q(3, m.n);
  for (int i = 0; i < m.n; ++i)
    q.col(i) = Eigen::Vector3d(std::sin(0.37 * i + 0.1), std::cos(0.91 * i), std::sin(1.7 * i + 2));
  const K0LanczosResult lz = k0_lanczos(m, apply_m, q, o.lanczos_steps, o.cg_tolerance);
  res.cg_iterations = lz.cg_iterations;
  if (!lz.ok) return res;  // K0 not positive definite: the model is not supported
  // largest μ = 1/ω² first
  for (int e = static_cast<int>(lz.mu.size()) - 1;
       e >= 0 && static_cast<int>(res.frequencies.size()) < o.modes; --e) {
    const double mu = lz.mu[e];
    if (!(mu > 0)) break;
    res.frequencies.push_back(1 / std::sqrt(mu) / (2 * M_PI));
    const Eigen::Matrix3Xd phi = lz.ritz_vector(e);
    // non-affine share of the mode
    State s = make_state(m);
    s.u = phi;
    compute_stress(m, s);
    double na = 0, all = 0;
    for (int i = 0; i < m.n; ++i) {
      const Eigen::Map<const Eigen::Matrix3d> H(s.H.data() + 9 * i);
      for (int e2 = m.offset[i]; e2 < m.offset[i + 1]; ++e2) {
        const int j = m.neighbor[e2];
        const double wgt = m.weight(i, e2);
        const Eigen::Vector3d du = phi.col(j) - phi.col(i);
        na += wgt * (du - H * m.r0(i, e2)).squaredNorm();
        all += wgt * du.squaredNorm();
      }
    }
    res.non_affine.push_back(all > 0 ? na / all : 0);
    res.modes.push_back(phi);
  }
  return res;
}

}  // namespace hmps::solver
