#pragma once
/// \file Output fields of a state: von Mises and Cauchy stress, strain-energy density,
/// removal energy, hourglass indicator (need state.H current, i.e. after compute_stress).

#include "model.hpp"
#include "state.hpp"

namespace hmps::solver {

/// Von Mises stress of the Cauchy stress σ = F S Fᵀ / det F, per particle [Pa] (output only).
Eigen::VectorXd von_mises(const Model& model, const State& state);

/// Cauchy stress per particle, column-major 3×3 [Pa] (output only; needs state.H current).
TensorField cauchy_stress(const Model& model, const State& state);

/// det F = det(I + H) per particle [-] (output only; needs state.H current).
Eigen::VectorXd deformation_determinant(const Model& model, const State& state);

/// Strain-energy density ψ_i = μ E:E + ½ λ (tr E)² of the St. Venant–Kirchhoff model per
/// particle from state.H [J/m³] (the form finder's sensitivity; needs state.H current).
Eigen::VectorXd strain_energy_density(const Model& model, const State& state);

/// Removal energy R_i [J] per real particle: the elastic energy the body loses when particle i
/// is taken out at fixed displacements, R_i = α_i V ψ_i + Σ_{j ∈ N(i)} α_j V (ψ_j − ψ_j⁽⁻ⁱ⁾), where
/// ψ_j⁽⁻ⁱ⁾ is j's energy density (penalty included) with i dropped from its least-squares fit
/// (a rank-one update of A_j⁻¹; a neighbour left with a singular A_j counts all of ψ_j). By the
/// minimum of the potential energy, removing i raises the compliance by at least 2 R_i; V ψ_i
/// alone misses what the neighbours' fits lose. Needs state.H current (after compute_stress);
/// of a mirrored model, R_i is that of removing particle i alone from the whole body. With the
/// bond-averaged penalty ψ_j⁽⁻ⁱ⁾ takes j's own residuals with its new fit (the terms of j's
/// neighbours that contain H_j are kept): no longer exactly the energy lost, nor a strict bound.
Eigen::VectorXd removal_energy(const Model& model, const State& state);

/// Hourglass indicator h_i = |Σ_j w (r_ij − F_i r0_ij)| / Σ_j w [m]: the residual of the local
/// least-squares fit, zero for affine motion (output only).
Eigen::VectorXd hourglass_indicator(const Model& model, const State& state);

}  // namespace hmps::solver
