#pragma once
/// \file Triangle meshes from STL files (ASCII and binary), with closedness checks.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hmps::geometry {

/// An indexed triangle mesh.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;      ///< positions [file units]
  std::vector<std::array<int, 3>> triangles;  ///< vertex indices, counter-clockwise outward
};

/// Largest STL file read [bytes] (1 GiB: 21 million binary triangles).
constexpr std::uintmax_t kMaxStlBytes = std::uintmax_t(1) << 30;

/// Reads an STL file, ASCII or binary (detected from the content), merging identical vertices.
/// Throws std::runtime_error naming the file on unreadable, oversized or malformed input (a
/// vertex that is not a finite number included).
TriangleMesh read_stl(const std::string& file);

/// Writes a binary STL (atomically; throws std::runtime_error with the system's reason).
void write_stl_binary(const std::string& file, const TriangleMesh& mesh);

/// Serialises a binary STL (80-byte header holding `title`, float32 normals and vertices).
std::string stl_binary(const TriangleMesh& mesh, const std::string& title = "hmps binary STL");

/// Serialises an ASCII STL (9 significant digits), with facet normals; `title` names the solid.
std::string stl_ascii(const TriangleMesh& mesh, const std::string& title = "hmps");

/// Edges used by other than exactly two triangles, or twice in the same direction (0: the mesh
/// is closed and consistently oriented).
long open_or_inconsistent_edges(const TriangleMesh& mesh);

/// Signed enclosed volume by the divergence theorem [file units³] (positive when outward).
double signed_volume(const TriangleMesh& mesh);

/// Weld tolerance of prepare_solid, as a share of the bounding-box diagonal.
constexpr double kWeldTolerance = 1e-6;

/// One closed, consistently oriented shell of a solid, its triangles turned outward.
struct Shell {
  TriangleMesh mesh;
  bool cavity = false;  ///< it bounds a hole of the solid (it was inward): subtract it
};

/// What prepare_solid did to a mesh read from a file (for the user's information).
struct SolidRepair {
  double weld_tolerance = 0;  ///< [file units]
  long welded = 0;            ///< vertices merged into another within the tolerance
  long zero_area = 0;         ///< facets dropped because their area is zero
  bool inverted = false;      ///< every shell was inside out: all were turned
  long shells = 0;            ///< closed shells
  long cavities = 0;          ///< shells bounding a hole
};

/// Makes a solid of an STL mesh: welds vertices closer than kWeldTolerance × its bounding-box
/// diagonal, drops zero-area facets, checks that every edge is used by exactly two triangles in
/// opposite directions, and splits it into shells (edge-connected). A mesh whose every shell
/// encloses a negative volume is inside out and is turned; otherwise a negative shell is a
/// cavity. Throws std::runtime_error for an open or inconsistently oriented mesh, or one with
/// no facet of positive area.
std::vector<Shell> prepare_solid(TriangleMesh mesh, SolidRepair* repair = nullptr);

}  // namespace hmps::geometry
