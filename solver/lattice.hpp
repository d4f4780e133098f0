#pragma once
/// \file Cubic particle lattices filled into boxes.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace hmps::solver {

/// Axis-aligned box [m]; a lattice cell centre c is inside when lo < c < hi componentwise.
struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();  ///< lower corner [m]
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();  ///< upper corner [m]
  /// Whether point p [m] lies strictly inside, with a tolerance tol [m] that widens the box.
  bool contains(const Eigen::Vector3d& p, double tol = 0.0) const {
    return (p.array() > lo.array() - tol).all() && (p.array() < hi.array() + tol).all();
  }
};

/// A 64-bit key of an integer lattice index k (each component in [−2²⁰, 2²⁰), 21 bits each),
/// for hash maps of lattice sites; distinct indices in that range have distinct keys.
inline std::int64_t lattice_key(const Eigen::Vector3i& k) {
  const std::int64_t b = std::int64_t(1) << 20;
  return ((std::int64_t(k[0]) + b) << 42) | ((std::int64_t(k[1]) + b) << 21) |
         (std::int64_t(k[2]) + b);
}

/// Cell centres (k + 1/2) l0, k integer, of the global cubic lattice of spacing l0 [m] that lie
/// inside at least one box. Each centre appears once; ordered by (k_x, k_y, k_z) with k_z
/// fastest, so the order is exactly reproducible. Returns a 3×n matrix [m].
Eigen::Matrix3Xd fill_boxes(const std::vector<Box>& boxes, double l0);

/// Upper bound of the number of centres fill_boxes returns (the sum over the boxes, without
/// allocating); +inf or NaN for boxes beyond any lattice.
double estimate_box_sites(const std::vector<Box>& boxes, double l0);

/// Default particle limit of an input (`--max-particles`): at most 2 × 10⁷.
constexpr double kDefaultMaxParticles = 2e7;

/// This machine's physical memory [bytes] (0 when unknown).
double physical_memory();

/// Memory of a form-finding run per lattice site [bytes]: the 128 × 64 × 64 cantilever peaked
/// at 6.2 GB for 524,288 sites.
constexpr double kFormFindBytesPerParticle = 12e3;

/// Memory of a static analysis per particle [bytes]: `hmps bench memory` measured 1.47 kB (a
/// Newton solve with multigrid CG, 10⁶ and 10⁷ particles), with a margin.
constexpr double kAnalysisBytesPerParticle = 2e3;

/// The particle limit of a run when none is given: what the memory holds at
/// `bytes_per_particle`, at most kDefaultMaxParticles.
double default_particle_limit(double bytes_per_particle = kFormFindBytesPerParticle);

}  // namespace hmps::solver
