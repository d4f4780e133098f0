#pragma once
/// \file Closed-form references for the verification cases (small strain).

#include <cmath>
#include <utility>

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

/// The inextensible, shear-rigid elastica of a clamped–free beam under a tip load that keeps its
/// direction (perpendicular to the undeformed axis), load parameter k = P L² / (E I). Solves
/// θ'' = −k cos θ on s ∈ [0, 1] (θ(0) = 0, θ'(1) = 0) by shooting on θ'(0) (bisection, RK4 with
/// 4000 steps). Returns (w/L, u/L): the tip's deflection along the load and its displacement
/// along the axis (negative: the tip moves toward the clamp).
inline std::pair<double, double> elastica_tip(double k) {
  if (k == 0) return {0.0, 0.0};
  struct End {
    double dtheta, x, y;
  };
  auto shoot = [&](double c) {
    const int n = 4000;
    const double h = 1.0 / n;
    double t = 0, p = c, x = 0, y = 0;
    for (int i = 0; i < n; ++i) {
      // state (θ, θ', x, y)' = (θ', −k cos θ, cos θ, sin θ)
      const double k1t = p, k1p = -k * std::cos(t), k1x = std::cos(t), k1y = std::sin(t);
      const double t2 = t + 0.5 * h * k1t, p2 = p + 0.5 * h * k1p;
      const double k2t = p2, k2p = -k * std::cos(t2), k2x = std::cos(t2), k2y = std::sin(t2);
      const double t3 = t + 0.5 * h * k2t, p3 = p + 0.5 * h * k2p;
      const double k3t = p3, k3p = -k * std::cos(t3), k3x = std::cos(t3), k3y = std::sin(t3);
      const double t4 = t + h * k3t, p4 = p + h * k3p;
      const double k4t = p4, k4p = -k * std::cos(t4), k4x = std::cos(t4), k4y = std::sin(t4);
      t += h / 6 * (k1t + 2 * k2t + 2 * k3t + k4t);
      p += h / 6 * (k1p + 2 * k2p + 2 * k3p + k4p);
      x += h / 6 * (k1x + 2 * k2x + 2 * k3x + k4x);
      y += h / 6 * (k1y + 2 * k2y + 2 * k3y + k4y);
    }
    return End{p, x, y};
  };
  // θ'(0) = k x_tip lies in (0, k]; θ'(1) grows with θ'(0)
  double lo = 0, hi = k;
  for (int it = 0; it < 80; ++it) {
    const double mid = 0.5 * (lo + hi);
    (shoot(mid).dtheta > 0 ? hi : lo) = mid;
  }
  const End e = shoot(0.5 * (lo + hi));
  return {e.y, e.x - 1};
}

/// Sway buckling of a portal frame with clamped bases, columns of height H and a beam of span B
/// (centre lines, rigid joints, the same EI everywhere, a load P on top of each column): the
/// beam bends antisymmetrically and holds each column top with a rotational spring 6EI/B; the
/// column, clamped at its base and free to sway, then buckles at k = √(P/EI) with
/// tan(kH) = −kH B / (6H). Returns kH ∈ (π/2, π) (π/2: no beam, π: a rigid beam); the critical
/// load per column is (kH)² EI / H².
inline double portal_sway_kh(double H, double B) {
  double lo = M_PI / 2 + 1e-12, hi = M_PI - 1e-12;  // tan x + x B/(6H) rises from −∞ to +
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    (std::tan(mid) + mid * B / (6 * H) > 0 ? hi : lo) = mid;
  }
  return 0.5 * (lo + hi);
}

/// Post-buckling of the inextensible elastica of a clamped–free column under an axial end load
/// that keeps its direction (Timoshenko and Gere, §2.7): with k = sin(α/2), α the tip rotation,
/// P / Pcr = (2 K(k) / π)² and the tip's lateral deflection δ / L = 2k / K(k), its axial
/// displacement (L − y) / L = 2 − 2 E(k) / K(k) (K, E complete elliptic integrals). For a load
/// ratio P / Pcr ≥ 1 returns (δ / L, (L − y) / L), solving for k by bisection; (0, 0) below 1.
inline std::pair<double, double> column_elastica(double load_ratio) {
  if (load_ratio <= 1) return {0.0, 0.0};
  double lo = 0, hi = 1 - 1e-15;  // P / Pcr rises from 1 to ∞ with k
  for (int it = 0; it < 200; ++it) {
    const double mid = 0.5 * (lo + hi);
    const double r = std::pow(2 * std::comp_ellint_1(mid) / M_PI, 2);
    (r > load_ratio ? hi : lo) = mid;
  }
  const double k = 0.5 * (lo + hi), K = std::comp_ellint_1(k), E = std::comp_ellint_2(k);
  return {2 * k / K, 2 - 2 * E / K};
}

}  // namespace hmps::solver::theory
