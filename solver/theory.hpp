#pragma once
/// \file Closed-form references for the verification cases (small strain).

#include <cmath>

#include "material.hpp"

namespace hmps::solver::theory {

/// Elongation of a bar of length L [m] and section area A [m²] under axial force P [N] [m].
inline double axial_elongation(const Material& m, double P, double L, double A) {
  return P * L / (m.youngs_modulus * A);
}

/// End displacement of a block of length L [m] in pure shear stress τ [Pa]: τ L / G [m].
inline double shear_displacement(const Material& m, double tau, double L) {
  return tau * L / m.shear_modulus();
}

/// Euler–Bernoulli tip deflection of a clamped–free beam, rectangle b × h [m], length L [m],
/// tip load P [N]: P L³ / (3 E I) [m].
inline double cantilever_euler_bernoulli(const Material& m, double P, double L, double b,
                                         double h) {
  const double I = b * h * h * h / 12;
  return P * L * L * L / (3 * m.youngs_modulus * I);
}

/// Cowper's shear coefficient of a rectangle, κ = 10(1+ν)/(12+11ν).
inline double shear_coefficient_rectangle(const Material& m) {
  return 10 * (1 + m.poisson_ratio) / (12 + 11 * m.poisson_ratio);
}

/// Timoshenko tip deflection: Euler–Bernoulli plus P L / (κ G A) [m].
inline double cantilever_timoshenko(const Material& m, double P, double L, double b, double h) {
  return cantilever_euler_bernoulli(m, P, L, b, h) +
         P * L / (shear_coefficient_rectangle(m) * m.shear_modulus() * b * h);
}

}  // namespace hmps::solver::theory
