#pragma once
/// \file Block Jacobi: the 3×3 diagonal blocks of the stiffness and their inverses (the CG
/// preconditioner of small models and the multigrid smoother).

#include <Eigen/Core>
#include <vector>

#include "model.hpp"

namespace hmps::solver {

/// The 3×3 diagonal blocks of the small-strain stiffness K = −V ∂f/∂u at the reference state,
/// exactly: K_ii = V Σ_k [μ |c_ki|² I + (λ + μ) c_ki c_kiᵀ], with c_ki = A_k⁻¹ w0 r0_ki for
/// the neighbours i of k and c_kk = −A_k⁻¹ Σ_j w0 r0_kj. Column-major, 9×n.
Eigen::Matrix<double, 9, Eigen::Dynamic> stiffness_diagonal_blocks(const Model& model);

/// Inverse 3×3 diagonal blocks of the reference stiffness, with the rows and columns of fixed
/// components replaced by the identity (the block-Jacobi preconditioner).
std::vector<Eigen::Matrix3d> block_jacobi_inverse(const Model& model);

}  // namespace hmps::solver
