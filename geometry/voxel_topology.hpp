#pragma once
/// \file The topology of a union of voxels: pieces, tunnels and cavities (Betti numbers).

#include <Eigen/Core>
#include <vector>

namespace hmps::geometry {

/// Betti numbers of the union of closed unit cubes (voxels) as a solid body.
struct VoxelTopology {
  long pieces = 0;    ///< β0: connected components (voxels touching at a face, edge or corner)
  long tunnels = 0;   ///< β1: independent handles (a ring has one; the genus of a solid piece)
  long cavities = 0;  ///< β2: enclosed voids (void voxels face-connected among themselves only)
  long euler = 0;     ///< χ = β0 − β1 + β2 of the cubical complex [-]
};

/// The topology of the voxels at lattice indices `voxels` (each cube [i, i + 1] × … along the
/// three axes; duplicates are ignored): χ by counting the union's vertices, edges, faces and
/// cubes, β0 by 26-connectivity, β2 by the 6-connected components of the complement that do
/// not reach the outside, β1 = β0 + β2 − χ.
VoxelTopology voxel_topology(const std::vector<Eigen::Vector3i>& voxels);

}  // namespace hmps::geometry
