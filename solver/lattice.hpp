#pragma once
/// \file Cubic particle lattices filled into boxes.

#include <Eigen/Core>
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

/// The particle limit of a run when none is given: what the memory holds at about 12 kB per
/// particle (the 128 × 64 × 64 form-finding run peaked at 6.2 GB for 524,288), at most
/// kDefaultMaxParticles.
double default_particle_limit();

}  // namespace hmps::solver
