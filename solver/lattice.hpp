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

}  // namespace hmps::solver
