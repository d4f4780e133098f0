#pragma once
/// \file Fixed-radius neighbour search with a uniform cell list.

#include <Eigen/Core>
#include <vector>

namespace hmps::solver {

/// Compressed neighbour lists: the neighbours of particle i are index[offset[i] .. offset[i+1]).
struct NeighborLists {
  std::vector<int> offset;  ///< row starts, n + 1 entries
  std::vector<int> index;   ///< neighbour particle indices, sorted ascending per row
};

/// All pairs i != j with 0 < |x_j - x_i| < radius [m], found with a cell list of cell size
/// radius. Cost O(n) for a lattice; the result is symmetric and exactly reproducible.
NeighborLists find_neighbors(const Eigen::Matrix3Xd& x, double radius);

}  // namespace hmps::solver
