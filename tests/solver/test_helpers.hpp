#pragma once
// Small models for the solver tests.
#include <random>

#include "solver/kernels.hpp"
#include "solver/lattice.hpp"
#include "solver/model.hpp"

namespace hmps::test {

/// A box of nx × ny × nz particles of spacing l0 (steel), nothing fixed, no load.
inline solver::Model box_model(int nx, int ny, int nz, double l0 = 0.001, double re = 2.1) {
  solver::Box b{Eigen::Vector3d::Zero(), Eigen::Vector3d(nx, ny, nz) * l0};
  const Eigen::Matrix3Xd X = solver::fill_boxes({b}, l0);
  return solver::build_model(X, l0, re, solver::Material{},
                             std::vector<std::uint8_t>(X.cols(), 0),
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

}  // namespace hmps::test
