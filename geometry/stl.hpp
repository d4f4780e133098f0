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

/// Writes a binary STL.
void write_stl_binary(const std::string& file, const TriangleMesh& mesh);

/// Serialises an ASCII STL (9 significant digits), with facet normals.
std::string stl_ascii(const TriangleMesh& mesh);

/// Edges used by other than exactly two triangles, or twice in the same direction (0: the mesh
/// is closed and consistently oriented).
long open_or_inconsistent_edges(const TriangleMesh& mesh);

/// Signed enclosed volume by the divergence theorem [file units³] (positive when outward).
double signed_volume(const TriangleMesh& mesh);

}  // namespace hmps::geometry
