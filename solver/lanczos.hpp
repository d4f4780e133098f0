#pragma once
/// \file Lanczos in the inner product of the small-strain stiffness K0 (natural frequencies,
/// linearised buckling).

#include <Eigen/Core>
#include <functional>
#include <vector>

#include "model.hpp"

namespace hmps::solver {

/// B v for a symmetric operator B on displacement fields (3×n, fixed components zero).
using FieldOperator = std::function<void(const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& out)>;

/// Ritz pairs of B φ = μ K0 φ.
struct K0LanczosResult {
  bool ok = false;                      ///< false: K0 is not positive definite (not supported)
  long cg_iterations = 0;               ///< CG iterations of the K0 solves
  Eigen::VectorXd mu;                   ///< Ritz values μ, ascending
  Eigen::MatrixXd y;                    ///< their eigenvectors in the Lanczos basis (columns)
  std::vector<Eigen::Matrix3Xd> basis;  ///< the K0-orthonormal Lanczos vectors
  /// The Ritz vector of μ[e] as a displacement field, scaled to a largest component of 1.
  Eigen::Matrix3Xd ritz_vector(int e) const;
};

/// Lanczos on K0⁻¹ B from `start` in the K0 inner product with full re-orthogonalisation, at
/// most `steps` steps (and no more than the free components); each step solves K0 w = B q by
/// multigrid-preconditioned CG to the relative residual `cg_tolerance`. `progress`, when set, is
/// called after each step with (steps done, steps planned, CG iterations so far).
K0LanczosResult k0_lanczos(const Model& model, const FieldOperator& B, Eigen::Matrix3Xd start,
                           int steps, double cg_tolerance,
                           const std::function<void(int, int, long)>& progress = {});

}  // namespace hmps::solver
