#pragma once
/// \file The HMPS passes: deformation gradient and stress, force, fused symplectic update.

#include "model.hpp"
#include "state.hpp"

namespace hmps::solver {

/// Sums of the stress pass.
struct StressSums {
  double elastic_energy = 0;  ///< W = Σ V ψ(E_i) [J]
  double min_det = 1;         ///< min_i det F_i [-]
  bool finite = true;         ///< every F_i and stress finite
};

/// Stress pass: H_i = [Σ_j (u_j − u_i) ⊗ w0_ij r0_ij] A_i⁻¹ (so F_i = I + H_i, the weighted
/// least-squares deformation gradient), Green–Lagrange E_i, St. Venant–Kirchhoff S_i,
/// P_i = F_i S_i, and Q_i = P_i A_i⁻¹. Writes state.H and state.Q; parallel over particles.
/// With a stabilised model (c_s = model.stab_coef() > 0) Q_i = P_i A_i⁻¹ − c_s H_i and
/// state.g = 2 c_s Σ_j w (u_j − u_i): the force formula then yields the exact gradient of the
/// penalty, f_i += c_s Σ_j w [2(u_j − u_i) − (H_i + H_j) r0_ij] (H_i is the least-squares fit,
/// so the penalty is stationary in H), and the energy includes ½ c_s V Σ_j w |d_ij|².
/// A mirrored model (Model::mirror) first sets the ghosts' displacements from their sources,
/// copies the sources' H and Q reflected to the ghosts, and weights ψ_i by ω_i.
StressSums compute_stress(const Model& model, State& state);

/// Elastic force per unit volume f_i = Σ_j w0_ij (P_i A_i⁻¹ + P_j A_j⁻¹) r0_ij [N/m³] from
/// state.Q, i.e. −(1/V) ∂W/∂x_i. Writes `f` (3×n). A mirrored model's rows are weighted by ω_i
/// (the ghosts' rows zero), i.e. the gradient of its ω-weighted energy.
void compute_force(const Model& model, const State& state, Eigen::Matrix3Xd& f);

/// Parameters of one fused step.
struct StepParams {
  double dt = 0;          ///< time step [s]
  double load_scale = 1;  ///< factor on model.load this step [-]
  double visc = 0;        ///< ν_mps · 2d / (λ n0) [1/s]; 0 skips the viscosity pass
};

/// Sums of the fused force-and-update pass.
struct StepSums {
  double residual2 = 0;  ///< Σ over free components of (V f_i + load_scale·load_i)² [N²]
  double kinetic = 0;    ///< ½ Σ m |v^{k+1}|² [J]
  double work = 0;       ///< Σ load_scale·load_i · (u^{k+1} − u^k) [J]
  bool finite = true;    ///< all new velocities finite
};

/// Force pass fused with symplectic Euler: from state.Q (computed by compute_stress at u^k),
/// f_i (elastic) plus MPS viscosity ρ ν (2d/(λ n0)) Σ_j (v_j − v_i) w0_ij, then
/// v^{k+1} = v^k + dt a^k with fixed components zeroed, u^{k+1} = u^k + dt v^{k+1}.
/// Writes state.f (elastic part), state.v and state.u; advances time and step.
StepSums force_and_update(const Model& model, State& state, const StepParams& params);

/// Von Mises stress of the Cauchy stress σ = F S Fᵀ / det F, per particle [Pa] (output only).
Eigen::VectorXd von_mises(const Model& model, const State& state);

/// Second Piola–Kirchhoff stress S and F from H for particle i (output and probes).
void stress_at(const Model& model, const State& state, int i, Eigen::Matrix3d& F,
               Eigen::Matrix3d& S);

/// Cauchy stress σ = F S Fᵀ / det F of particle i [Pa].
Eigen::Matrix3d cauchy_at(const Model& model, const State& state, int i);

/// Cauchy stress per particle, column-major 3×3 [Pa] (output only; needs state.H current).
TensorField cauchy_stress(const Model& model, const State& state);

/// Strain-energy density ψ_i = μ E:E + ½ λ (tr E)² of the St. Venant–Kirchhoff model per
/// particle from state.H [J/m³] (the form finder's sensitivity; needs state.H current).
Eigen::VectorXd strain_energy_density(const Model& model, const State& state);

/// Removal energy R_i [J] per real particle: the elastic energy the body loses when particle i
/// is taken out at fixed displacements, R_i = α_i V ψ_i + Σ_{j ∈ N(i)} α_j V (ψ_j − ψ_j⁽⁻ⁱ⁾), where
/// ψ_j⁽⁻ⁱ⁾ is j's energy density (penalty included) with i dropped from its least-squares fit
/// (a rank-one update of A_j⁻¹; a neighbour left with a singular A_j counts all of ψ_j). By the
/// minimum of the potential energy, removing i raises the compliance by at least 2 R_i; V ψ_i
/// alone misses what the neighbours' fits lose. Needs state.H current (after compute_stress);
/// of a mirrored model, R_i is that of removing particle i alone from the whole body.
Eigen::VectorXd removal_energy(const Model& model, const State& state);

/// Hourglass indicator h_i = |Σ_j w (r_ij − F_i r0_ij)| / Σ_j w [m]: the residual of the local
/// least-squares fit, zero for affine motion (output only).
Eigen::VectorXd hourglass_indicator(const Model& model, const State& state);

}  // namespace hmps::solver

namespace hmps::solver {

/// Scratch of tangent_product, allocated once per model.
struct TangentScratch {
  /// δ(P A⁻¹) in State::Q's layout (three columns padded to four, then 4 unused rows) [Pa/m³]
  Eigen::Matrix<double, 16, Eigen::Dynamic> dQ;
  Eigen::Matrix3Xd dg;  ///< δ of the penalty Laplacian [N/m⁴ · m] (stabilised models)
  Eigen::Matrix3Xd du;  ///< δu with its ghost columns set (mirrored models) [m]
};

/// Directional derivative of the elastic force per unit volume at the stresses of `state`
/// (state.H current, i.e. after compute_stress): df = (∂f/∂u) du [N/m⁴ · m]. Exact (analytic):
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
