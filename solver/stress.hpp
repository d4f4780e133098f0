#pragma once
/// \file The stress pass: least-squares deformation gradient, St. Venant–Kirchhoff stress
/// and the penalty of the stabilised model; stress of one particle.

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

/// Second Piola–Kirchhoff stress S and F from H for particle i (output and probes).
void stress_at(const Model& model, const State& state, int i, Eigen::Matrix3d& F,
               Eigen::Matrix3d& S);

/// Cauchy stress σ = F S Fᵀ / det F of particle i [Pa].
Eigen::Matrix3d cauchy_at(const Model& model, const State& state, int i);

}  // namespace hmps::solver
