#pragma once
/// \file The tangent products: K du (material and initial stress) and K_G du (initial
/// stress of a given stress field), matrix-free.

#include "model.hpp"
#include "state.hpp"

namespace hmps::solver {

/// Scratch of tangent_product, allocated once per model.
struct TangentScratch {
  /// δ(P A⁻¹) in State::Q's layout (three columns padded to four, then 4 unused rows) [Pa/m³]
  Eigen::Matrix<double, 16, Eigen::Dynamic> dQ;
  Eigen::Matrix3Xd dg;  ///< δ of the penalty Laplacian [N/m⁴ · m] (stabilised models)
  Eigen::Matrix<double, 9, Eigen::Dynamic> dH;  ///< δH per particle (bond-averaged penalty) [-]
  Eigen::Matrix3Xd du;  ///< δu with its ghost columns set (mirrored models) [m]
  Eigen::Matrix<double, 27, Eigen::Dynamic> dPR;  ///< δ of State::PR (quadratic-fit models)
};

/// Directional derivative of the elastic force per unit volume at the stresses of `state`
/// (state.H current, i.e. after compute_stress; a state with empty H, such as State{}, is the
/// reference state H = 0): df = (∂f/∂u) du [N/m⁴ · m]. Exact (analytic):
/// δH = [Σ_j (δu_j − δu_i) ⊗ w r0] A⁻¹, δE = ½(δHᵀF + FᵀδH), δS = 2μ δE + λ tr(δE) I,
/// δP = δH S + F δS, then the force formula with δP A⁻¹. The stiffness K = −V ∂f/∂u is
/// symmetric. Writes `df` (3×n); parallel over particles.
void tangent_product(const Model& model, const State& state, const Eigen::Matrix3Xd& du,
                     TangentScratch& scratch, Eigen::Matrix3Xd& df);

/// Initial-stress (geometric) part of the tangent: the force formula on δQ_i = δH_i S_i A_i⁻¹,
/// with δH from du as in tangent_product and S (9×n, column-major 3×3 [Pa]) a given stress
/// field (linearised buckling: the small-strain stress of the pre-buckling solution). The
/// geometric stiffness is K_G = −V ∂(this)/∂u. Writes `df` (3×n).
void geometric_product(const Model& model, const TensorField& S, const Eigen::Matrix3Xd& du,
                       TangentScratch& scratch, Eigen::Matrix3Xd& df);

}  // namespace hmps::solver
