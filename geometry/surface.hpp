#pragma once
/// \file Particle sets → closed, checked triangle surfaces → STL.

#include <Eigen/Core>
#include <string>

#include "stl.hpp"

namespace hmps::geometry {

/// Settings of the surface extraction.
struct SurfaceOptions {
  int smoothing_steps = 0;  ///< level-set smoothing iterations of OpenVDB's topologyToLevelSet
  int closing_steps = 0;    ///< morphological closing steps (fill one-voxel gaps)
  double volume_tolerance = 0.03;  ///< allowed |V_mesh / V_particles − 1| [-]
};

/// Occupancy level set of the particles (cubes of side l0 at the centres x [m]) → isosurface by
/// OpenVDB's volumeToMesh, quads split into triangles. Vertices in metres.
TriangleMesh extract_surface(const Eigen::Matrix3Xd& x, double l0, const SurfaceOptions& options);

/// The checks of an exported mesh.
struct MeshReport {
  bool manifold = false;            ///< the soup became a 2-manifold without duplicating vertices
  bool closed = false;              ///< no border edges
  bool outward = false;             ///< oriented to bound its volume (positive volume)
  bool self_intersecting = true;    ///< any pair of faces intersects
  long shells = 0;                  ///< connected components
  long genus = 0;                   ///< total genus, from V − E + F per shell
  long vertices = 0, triangles = 0; ///< counts after repair
  double volume = 0;                ///< enclosed volume [m³]
  /// Whether every check passes (volume checked by the caller against the particle volume).
  bool ok() const { return manifold && closed && outward && !self_intersecting; }
};

/// Repairs (duplicate points, degenerate faces), orients and checks the mesh with CGAL's
/// Polygon Mesh Processing; replaces `mesh` with the oriented result.
MeshReport check_and_orient(TriangleMesh& mesh);

}  // namespace hmps::geometry
