#pragma once
/// \file The force pass: the elastic force of the stress pass, and the force pass fused
/// with the symplectic Euler step (MPS viscosity included).

#include "model.hpp"
#include "state.hpp"

namespace hmps::solver {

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

}  // namespace hmps::solver
