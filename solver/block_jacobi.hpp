#pragma once
/// \file Block Jacobi: the 3×3 diagonal blocks of the stiffness and their inverses (the CG
/// preconditioner of small models and the multigrid smoother).

#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "model.hpp"

namespace hmps::solver {

/// The 3×3 diagonal blocks of the small-strain stiffness K = −V ∂f/∂u at the reference state,
/// exactly: K_ii = V Σ_k [μ |c_ki|² I + (λ + μ) c_ki c_kiᵀ], with c_ki = A_k⁻¹ w0 r0_ki for
/// the neighbours i of k and c_kk = −A_k⁻¹ Σ_j w0 r0_kj. Column-major, 9×n. `rows`: when
/// given (a flag per particle), only the flagged particles' blocks are computed (the same
/// values, summed in the same order), the others stay zero.
Eigen::Matrix<double, 9, Eigen::Dynamic> stiffness_diagonal_blocks(
    const Model& model, const std::vector<std::uint8_t>* rows = nullptr);

/// A symmetric 3×3 block in single precision, stored as its upper triangle (xx, xy, xz, yy, yz,
/// zz): a preconditioner's inverse diagonal block in 24 bytes where an Eigen::Matrix3d takes 72.
/// The rounding makes the preconditioner a slightly different symmetric positive definite
/// operator, which conjugate gradients and the Chebyshev smoother do not mind; its products are
/// in double precision.
struct SymBlock {
  float a[6] = {0, 0, 0, 0, 0, 0};
  /// The block of a symmetric matrix (its off-diagonal pairs averaged).
  static SymBlock of(const Eigen::Matrix3d& m) {
    SymBlock b;
    b.a[0] = static_cast<float>(m(0, 0));
    b.a[1] = static_cast<float>(0.5 * (m(0, 1) + m(1, 0)));
    b.a[2] = static_cast<float>(0.5 * (m(0, 2) + m(2, 0)));
    b.a[3] = static_cast<float>(m(1, 1));
    b.a[4] = static_cast<float>(0.5 * (m(1, 2) + m(2, 1)));
    b.a[5] = static_cast<float>(m(2, 2));
    return b;
  }
  /// The block times v, in double precision.
  template <class V>
  Eigen::Vector3d operator*(const Eigen::MatrixBase<V>& v) const {
    const double x = v[0], y = v[1], z = v[2];
    return {a[0] * x + a[1] * y + a[2] * z, a[1] * x + a[3] * y + a[4] * z,
            a[2] * x + a[4] * y + a[5] * z};
  }
};

/// Inverse 3×3 diagonal blocks of the reference stiffness, with the rows and columns of fixed
/// components replaced by the identity (the block-Jacobi preconditioner), one per particle.
std::vector<SymBlock> block_jacobi_inverse(const Model& model);

}  // namespace hmps::solver
