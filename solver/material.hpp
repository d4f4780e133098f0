#pragma once
/// \file Isotropic St. Venant–Kirchhoff material.

namespace hmps::solver {

/// Isotropic linear-elastic constants used by the St. Venant–Kirchhoff law.
struct Material {
  double youngs_modulus = 210e9;  ///< E [Pa], > 0
  double poisson_ratio = 0.3;     ///< ν [-], in (-1, 0.5)
  double density = 7850.0;        ///< ρ [kg/m³], > 0

  /// Lamé's first parameter λ [Pa].
  double lame_lambda() const {
    return youngs_modulus * poisson_ratio / ((1 + poisson_ratio) * (1 - 2 * poisson_ratio));
  }
  /// Shear modulus μ = G [Pa].
  double shear_modulus() const { return youngs_modulus / (2 * (1 + poisson_ratio)); }
  /// P-wave modulus λ + 2μ [Pa].
  double p_wave_modulus() const { return lame_lambda() + 2 * shear_modulus(); }
};

/// P-wave speed c = sqrt((λ + 2μ)/ρ) [m/s].
double p_wave_speed(const Material& m);

}  // namespace hmps::solver
