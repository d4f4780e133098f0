#pragma once
/// \file The quadratic-fit model (Fit::quadratic): per particle, the displacement gradient H_i
/// and Hessian from one second-order weighted least-squares fit of the neighbours, exact for
/// quadratic fields at every particle (the first-order fit is exact only for linear ones, and
/// at a free surface its one-sided stencil averages a bending strain over the stencil).
///
/// Energy density of particle i (St. Venant–Kirchhoff, C the isotropic elasticity tensor):
///   ψ_i = ½ E:C:E + (l0²/24) Σ_d D_d:C:D_d,   E = ½(FᵀF − I),   D_d = sym(Fᵀ K_d),
/// K_d = ∂F/∂x_d from the fitted Hessian: the voxel integral of a strain that varies linearly
/// over the voxel (a one-point rule alone underestimates the bending energy of a member t
/// particles thick by the factor 1 − 1/t²). The zero-energy patterns are held by the
/// bond-averaged penalty ½ c_s Σ_j w |u_j − u_i − ½ (H_i + H_j) r0|², which vanishes for
/// quadratic fields (c_s = Model::stab_coef()).
///
/// The gradient weights are not antisymmetric between the two ends of a pair, so the force
/// pass gathers through QuadraticFit::reverse. Mirror images (a ghost's row is its source's,
/// reflected) and stiffness factors (ψ_i times α_i, the penalty's pair terms times
/// (α_i + α_j) / 2) are supported; the multigrid's coarse levels stay first-order.

#include "model.hpp"
#include "state.hpp"
#include "stress.hpp"
#include "tangent.hpp"

namespace hmps::solver {

/// Makes `model` (built by build_model) the
/// quadratic-fit model: sets Model::fit and Model::quad (per particle a 9×9 moment fit; the
/// Hessian directions a stencil cannot resolve, e.g. across a member two particles thick, are
/// left out of the fit and counted in QuadraticFit::unresolved). Throws ModelError when the
/// neighbour lists are not symmetric.
void make_quadratic(Model& model);

/// compute_stress for a quadratic-fit model: writes state.H, state.PR, state.g (the penalty's
/// direct force per unit volume [N/m³]); returns the energy Σ V ψ_i plus the penalty [J].
StressSums quadratic_stress(const Model& model, State& state);

/// Elastic force per unit volume of particle i [N/m³] from state.PR and state.g (after
/// quadratic_stress): f_i = −Σ_k ∂ψ_k/∂u_i + g_i.
void quadratic_force_at(const Model& model, const State& state, int i, double* f);

/// tangent_product for a quadratic-fit model: df = (∂f/∂u) du at the state (exact).
void quadratic_tangent(const Model& model, const State& state, const Eigen::Matrix3Xd& du,
                       TangentScratch& scratch, Eigen::Matrix3Xd& df);

/// geometric_product for a quadratic-fit model: the initial-stress term δH S of the
/// St. Venant–Kirchhoff part (the strain-gradient term's initial stress, of relative order
/// l0² κ / ε, is left out).
void quadratic_geometric(const Model& model, const TensorField& S, const Eigen::Matrix3Xd& du,
                         TangentScratch& scratch, Eigen::Matrix3Xd& df);

/// Energy per unit volume of each particle [J/m³] (its ψ_i and its row's penalty; a ghost: its
/// source's), after quadratic_stress: the form finder's strain-energy sensitivity.
Eigen::VectorXd quadratic_energy_density(const Model& model, const State& state);

/// The 3×3 diagonal blocks of the reference stiffness of a quadratic-fit model (the penalty's
/// by its direct part only), column-major, 9×n: the block-Jacobi preconditioner's.
Eigen::Matrix<double, 9, Eigen::Dynamic> quadratic_diagonal_blocks(const Model& model);

}  // namespace hmps::solver
