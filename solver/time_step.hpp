#pragma once
/// \file Stable time step of symplectic Euler with MPS viscosity, from the model's spectrum.

#include "model.hpp"

namespace hmps::solver {

/// Extreme rates of the linearised model at the reference state.
struct Spectrum {
  double omega_max = 0;  ///< highest angular frequency of the elastic operator [rad/s]
  double visc_max = 0;   ///< highest decay rate of the viscous operator per unit ν [1/(m²)]
};

/// Estimates the spectrum with Lanczos (40 steps, full re-orthogonalisation) on the free
/// components: the elastic operator is the linearised −f/ρ (products by tangent_product), the
/// viscous one is the weighted graph Laplacian (2d/(λ n0)) Σ_j w (v_i − v_j). The largest Ritz
/// value is a lower bound; it is enlarged by a 3 % margin.
Spectrum estimate_spectrum(const Model& model);

/// Largest stable α in dt = α l0 / c (c the P-wave speed) for viscosity ν [m²/s]: the root of
/// (ω_max dt)² + 2 ν ν_max dt = 4, the stability bound of symplectic Euler for one damped mode.
double alpha_limit(const Model& model, const Spectrum& spectrum, double nu);

}  // namespace hmps::solver
