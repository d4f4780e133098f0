#pragma once
/// \file Particle sets → closed, checked triangle surfaces → STL.

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "io/output.hpp"
#include "stl.hpp"

namespace hmps::geometry {

/// Which surface of the particles is extracted.
enum class SurfaceStyle {
  smooth,    ///< a faired level set of the cube union, its volume kept (the default)
  staircase  ///< the cube union itself: axis-aligned faces with bevelled edges
};

/// Settings of the surface extraction.
struct SurfaceOptions {
  SurfaceStyle style = SurfaceStyle::smooth;  ///< smooth or staircase
  /// Mean-curvature-flow steps of OpenVDB's LevelSetFilter on the cube union's distance field
  /// (smooth style; each moves the surface by at most half a meshing voxel), each followed by
  /// the constraint that the surface stays within max_offset of the cube union.
  int smoothing_steps = 16;
  /// Largest distance of the smooth surface from the cube union's [l0] (smooth style): below
  /// 0.5, every particle centre stays inside; 0.35 covers the corners of a 45° staircase.
  double max_offset = 0.4;
  int closing_steps = 0;  ///< morphological closing steps before smoothing (fill one-voxel gaps)
  /// Whether the smoothed level set is offset to enclose the particles' volume n l0³ again
  /// (mean-curvature flow shrinks convex parts).
  bool keep_volume = true;
  /// OpenVDB volumeToMesh adaptivity in [0, 1]: 0 keeps every meshing voxel's polygon, larger
  /// values merge polygons on flat parts (fewer triangles).
  double adaptivity = 0.0;
  /// Subvoxels per particle and axis of the meshing grid. Odd values put each particle centre
  /// on a meshing voxel's centre, where the smooth style's constraint holds it inside. The
  /// staircase isosurface bevels edges by a fraction of a meshing voxel: with 2, a 2 × 2 l0
  /// strut keeps about 93 % of its section.
  int refinement = 3;
  /// Allowed mean normal offset of the surface from the particles' cube union, in units of l0:
  /// the check is |V_mesh − V_particles| ≤ offset_tolerance · A_mesh · l0. The isosurface bevels
  /// edges and corners by a fraction of a meshing voxel, so a fixed volume ratio would fail thin
  /// members while being loose for bulky ones; for a 20 l0 cube 0.1 allows 3 %, for a 100 l0
  /// cube 0.6 %, for a 2 × 2 l0 strut 20 % (measured: −6.7 % at refinement 2).
  double offset_tolerance = 0.1;
  /// Allowed largest distance between the smooth surface and the cube union's, in units of l0
  /// (measured both ways at the vertices of each; the constraint holds max_offset at the
  /// meshing voxels' centres, the isosurface between them may exceed it by up to half a
  /// meshing voxel, l0 / (2 refinement)).
  double max_offset_tolerance = 0.6;
};

/// An extracted surface and how far it lies from the particles' cube union.
struct ExtractedSurface {
  TriangleMesh mesh;           ///< vertices [m], counter-clockwise outward
  double max_offset = 0;       ///< largest distance to the cube union's surface [m] (smooth)
  long particles_outside = 0;  ///< particle centres outside the surface (smooth)
};

/// Occupancy of the particles (cubes of side l0 at the centres x [m], sampled at `refinement`
/// subvoxels per axis) → staircase: the cube union's exact distance at the subvoxel centres;
/// smooth: OpenVDB's topologyToLevelSet, mean-curvature flow (LevelSetFilter) and a volume-
/// restoring offset → isosurface by OpenVDB's volumeToMesh, quads split into triangles.
ExtractedSurface extract_surface(const Eigen::Matrix3Xd& x, double l0,
                                 const SurfaceOptions& options);

/// The checks of an exported mesh.
struct MeshReport {
  bool manifold = false;             ///< the soup became a 2-manifold without duplicating vertices
  bool closed = false;               ///< no border edges
  bool outward = false;              ///< oriented to bound its volume (positive volume)
  bool self_intersecting = true;     ///< any pair of faces intersects
  long shells = 0;                   ///< connected components
  long genus = 0;                    ///< total genus, from V − E + F per shell
  long vertices = 0, triangles = 0;  ///< counts after repair
  double volume = 0;                 ///< enclosed volume [m³]
  double area = 0;                   ///< surface area [m²]
  /// Whether every check passes (volume checked by the caller against the particle volume).
  bool ok() const { return manifold && closed && outward && !self_intersecting; }
};

/// Repairs (duplicate points, degenerate faces), orients and checks the mesh with CGAL's
/// Polygon Mesh Processing; replaces `mesh` with the oriented result.
MeshReport check_and_orient(TriangleMesh& mesh);

/// Whether two non-adjacent triangles of a closed, consistently oriented mesh intersect (CGAL
/// Polygon Mesh Processing, exact predicates).
bool self_intersects(const TriangleMesh& mesh);

/// CGAL's isotropic remeshing toward edge length `target_edge` [m] (`iterations` passes),
/// preserving the volume's boundary; the result must be checked again with check_and_orient.
void isotropic_remesh(TriangleMesh& mesh, double target_edge, int iterations = 3);

/// What export_surface did.
struct SurfaceExport {
  MeshReport report;           ///< checks of the exported (oriented) mesh
  double particle_volume = 0;  ///< n l0³ [m³]
  double volume_error = 0;     ///< V_mesh / V_particles − 1 [-]
  double mean_offset_l0 = 0;   ///< |V_mesh − V_particles| / (A_mesh l0) [-]
  double max_offset_l0 = 0;    ///< largest distance to the cube union's surface / l0 [-]
  long particles_outside = 0;  ///< particle centres outside the surface
  bool volume_ok = false;      ///< mean and largest offsets within their tolerances
  bool written = false;        ///< the STL was written
  TriangleMesh mesh;           ///< the checked mesh, in the STL's units (options.scale)
  /// Whether every check passes.
  bool ok() const { return report.ok() && volume_ok; }
};

/// Settings of export_surface beyond the extraction's.
struct ExportOptions {
  SurfaceOptions surface;  ///< extraction settings
  double remesh_edge = 0;  ///< isotropic remeshing target edge [m]; 0: off
  double scale = 1;        ///< STL units per metre (1000 for mm)
  std::string unit = "m";  ///< the STL's length unit, named in its header
  bool ascii = false;      ///< ASCII instead of binary STL
};

/// Extracts, repairs, orients and checks the surface of the particles (cubes of side l0 at x
/// [m]) and, only when every check passes and `file` is not empty, writes it as STL to `file`
/// atomically (vertices times options.scale). Throws std::runtime_error when the file cannot be
/// written.
SurfaceExport export_surface(const Eigen::Matrix3Xd& x, double l0, const ExportOptions& options,
                             const std::filesystem::path& file);

/// For each vertex v [m], the value of the nearest particle of the lattice (centres x [m] at
/// (ijk + ½) l0); NaN where no particle lies within 2 l0 in any axis.
std::vector<double> nearest_particle_values(const std::vector<Eigen::Vector3d>& vertices,
                                            const Eigen::Matrix3Xd& x, const Eigen::VectorXd& value,
                                            double l0);

/// The export's checks as a JSON object (particles, l0, mesh counts, checks, volumes, offsets),
/// lengths, areas and volumes in `unit` (l0 in metres as given).
nlohmann::json mesh_report_json(const SurfaceExport& ex, double l0, const SurfaceOptions& options,
                                const io::LengthUnit& unit = {});

}  // namespace hmps::geometry
