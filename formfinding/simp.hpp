#pragma once
/// \file A SIMP reference optimiser on the particle lattice: densities with a density filter
/// and optimality-criteria updates, then thresholded to a black-and-white form. The quality
/// bench compares the BESO forms with it (the density method of the topology-optimisation
/// codes, on the same lattice, inner model and filter radius).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "settings.hpp"
#include "sites.hpp"
#include "solver/material.hpp"

namespace hmps::formfinding {

/// Settings of simp_reference.
struct SimpOptions {
  double penalty = 3;           ///< p of the stiffness factor ρ_min + (1 − ρ_min) ρ^p [-]
  double min_stiffness = 1e-3;  ///< ρ_min, the stiffness factor of an empty site [-]
  double move = 0.2;            ///< most change of a design variable per iteration [-]
  int max_iterations = 250;     ///< OC iterations at most
  /// Stop once no design variable changes by more than this in an iteration (at the last
  /// projection sharpness) [-].
  double tolerance = 0.01;
  /// Heaviside projection of the filtered density, ρ̄ = (tanh βη + tanh β(ρ̃ − η)) /
  /// (tanh βη + tanh β(1 − η)) with η = ½, β doubled from 1 every projection_interval
  /// iterations (or once converged at that β) up to max_sharpness: a black-and-white design,
  /// so that thresholding changes little; max_sharpness 0: no projection (ρ̄ = ρ̃).
  double max_sharpness = 16;
  int projection_interval = 40;  ///< iterations per β at most
  bool progress = false;         ///< one line per iteration on stderr
};

/// What simp_reference found.
struct SimpResult {
  bool ok = false;            ///< every inner solve converged
  std::string message;        ///< why not
  Eigen::VectorXd density;    ///< per site, the physical (filtered) density of the last design [-]
  double grey_objective = 0;  ///< objective of the last grey design [J]
  /// The thresholded form: the frozen sites and the design sites of the highest densities (whole
  /// mirror orbits) to the target volume fraction, then cleaned up as the BESO loop cleans its
  /// forms (islands and one-particle sheets removed).
  std::vector<std::uint8_t> solid;
  double thresholded_objective = 0;  ///< objective of the thresholded form [J]
  int iterations = 0;                ///< OC iterations done
  bool converged = false;            ///< the change fell below the tolerance
  std::vector<double> history;       ///< objective per iteration [J]
  long cg = 0;                       ///< CG iterations of all inner solves
  double wall_s = 0;                 ///< wall time [s]
};

/// Minimises the objective Σ weight_c · compliance_c (small strain) over per-site densities ρ
/// at settings.target_volume_fraction of the design sites: every site solid, its stiffness
/// (and self-weight) scaled by ρ_min + (1 − ρ_min) ρ^p (solver::Model::scale); ρ the projected
/// density filter of the design variables over settings.filter_radius (the weights of
/// Sites::filter_*); frozen sites at ρ = 1. Sensitivity ∂C/∂ρ_i = −p (1 − ρ_min) ρ_i^{p−1} · 2 V
/// ψ⁰_i (ψ⁰ the St. Venant–Kirchhoff energy density of the unscaled material; the non-affine
/// penalty's share of the energy is left out), chained through the projection and the filter,
/// averaged over mirror orbits; OC update with a move limit, its multiplier by bisection on the
/// filtered volume.
SimpResult simp_reference(const Sites& sites, const Settings& settings,
                          const solver::Material& material, const SimpOptions& options = {});

}  // namespace hmps::formfinding
