#pragma once
// Small models for the solver tests.
#include <algorithm>
#include <cmath>
#include <random>

#include "solver/kernels.hpp"
#include "solver/lattice.hpp"
#include "solver/model.hpp"

namespace hmps::test {

/// A box of nx × ny × nz particles of spacing l0 (steel), nothing fixed, no load.
inline solver::Model box_model(int nx, int ny, int nz, double l0 = 0.001, double re = 2.1) {
  solver::Box b{Eigen::Vector3d::Zero(), Eigen::Vector3d(nx, ny, nz) * l0};
  const Eigen::Matrix3Xd X = solver::fill_boxes({b}, l0);
  return solver::build_model(X, l0, re, solver::Material{}, std::vector<std::uint8_t>(X.cols(), 0),
                             Eigen::Matrix3Xd::Zero(3, X.cols()));
}

/// Uniform random matrix in [-a, a].
inline Eigen::Matrix3Xd random_field(int n, double a, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> uni(-a, a);
  Eigen::Matrix3Xd x(3, n);
  for (int i = 0; i < n; ++i)
    for (int c = 0; c < 3; ++c) x(c, i) = uni(rng);
  return x;
}

/// Random per-particle stiffness factors in [0.2, 1] (as on multigrid coarse levels).
inline void random_scale(solver::Model& m, unsigned seed) {
  const Eigen::Matrix3Xd r = random_field(m.n, 0.4, seed);
  m.scale.resize(m.n);
  for (int i = 0; i < m.n; ++i) m.scale[i] = 0.6 + r(0, i);
}

/// Elastic energy W [J] at displacement u.
inline double energy(const solver::Model& m, const Eigen::Matrix3Xd& u) {
  solver::State s = solver::make_state(m);
  s.u = u;
  return solver::compute_stress(m, s).elastic_energy;
}

/// Elastic force per unit volume [N/m³] at displacement u (the stress pass, then the force pass).
inline Eigen::Matrix3Xd force(const solver::Model& m, const Eigen::Matrix3Xd& u) {
  solver::State s = solver::make_state(m);
  s.u = u;
  solver::compute_stress(m, s);
  Eigen::Matrix3Xd f;
  solver::compute_force(m, s, f);
  return f;
}

/// The check V f = −∂W/∂u by central differences (step 1e-6 l0) at every `stride`-th particle.
struct GradientCheck {
  double worst = 0;  ///< max |V f + ∂W/∂u| [N]
  double scale = 0;  ///< max |∂W/∂u| [N]
};
inline GradientCheck force_gradient_check(const solver::Model& m, const Eigen::Matrix3Xd& u,
                                          int stride) {
  const Eigen::Matrix3Xd f = force(m, u);
  GradientCheck g;
  for (int i = 0; i < m.n; i += stride)
    for (int c = 0; c < 3; ++c) {
      const double h = 1e-6 * m.l0;
      Eigen::Matrix3Xd up = u, um = u;
      up(c, i) += h;
      um(c, i) -= h;
      const double grad = (energy(m, up) - energy(m, um)) / (2 * h);
      g.worst = std::max(g.worst, std::abs(m.volume * f(c, i) + grad));
      g.scale = std::max(g.scale, std::abs(grad));
    }
  return g;
}

/// Net force and moment of a force field f at the positions X + u, and their scales.
struct Resultant {
  Eigen::Vector3d force = Eigen::Vector3d::Zero();   ///< Σ f_i
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();  ///< Σ x_i × f_i
  double scale = 0;                                  ///< Σ |f_i|
  double scale_moment = 0;                           ///< Σ |x_i| |f_i|
};
inline Resultant resultant(const solver::Model& m, const Eigen::Matrix3Xd& u,
                           const Eigen::Matrix3Xd& f) {
  const Eigen::Matrix3Xd x = m.X + u;
  Resultant r;
  for (int i = 0; i < m.n; ++i) {
    r.force += f.col(i);
    r.moment += x.col(i).cross(f.col(i));
    r.scale += f.col(i).norm();
    r.scale_moment += x.col(i).norm() * f.col(i).norm();
  }
  return r;
}

}  // namespace hmps::test
