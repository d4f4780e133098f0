#pragma once
/// \file Natural vibration: the lowest frequencies and modes of K0 φ = ω² M φ, matrix-free.

#include <Eigen/Core>
#include <vector>

#include "model.hpp"

namespace hmps::solver {

/// Settings of lowest_frequencies.
struct ModesOptions {
  int modes = 8;                ///< frequencies returned, lowest first
  int lanczos_steps = 60;       ///< Lanczos steps (each one preconditioned CG solve with K0)
  double cg_tolerance = 1e-10;  ///< relative residual of the inner K0 solves [-]
};

/// Result of lowest_frequencies.
struct ModesResult {
  std::vector<double> frequencies;      ///< f_k = ω_k / 2π [Hz], ascending
  std::vector<Eigen::Matrix3Xd> modes;  ///< φ_k (3×n), max |φ| = 1
  /// Per mode, the non-affine share Σ_i Σ_j w |φ_j − φ_i − H_i r0|² / Σ_i Σ_j w |φ_j − φ_i|²
  /// (H_i the least-squares fit of the mode): near 0 for a smooth (physical) mode, near 1 for a
  /// zero-energy (hourglass) pattern that the least-squares F does not see.
  std::vector<double> non_affine;
  long cg_iterations = 0;  ///< inner CG iterations in all
};

/// The lowest natural frequencies of the small-strain model (consistent with the fixed
/// components) with the lumped mass ρ V per particle: M φ = μ K0 φ by Lanczos in the K0 inner
/// product with full re-orthogonalisation (K0⁻¹ by multigrid-preconditioned CG), ω² = 1/μ.
ModesResult lowest_frequencies(const Model& model, const ModesOptions& options = {});

}  // namespace hmps::solver
