#pragma once
/// \file Triangle-mesh and point-cloud exports beside STL: Wavefront OBJ, binary PLY with
/// per-vertex scalars, glTF 2.0 binary (.glb) with vertex colours, and CSV point clouds.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

namespace hmps::io {

/// A per-vertex (or per-point) scalar: its name, unit and one value per vertex.
struct VertexScalar {
  std::string name;            ///< e.g. "von_mises"
  std::string unit;            ///< e.g. "Pa"
  std::vector<double> values;  ///< one per vertex
};

/// Wavefront OBJ text: `v` lines (9 significant digits), `f` lines (1-based); the comment
/// lines at the top say what it is and in which unit.
std::string obj_text(const std::vector<Eigen::Vector3d>& vertices,
                     const std::vector<std::array<int, 3>>& triangles, const std::string& comment);

/// Binary little-endian PLY: float x, y, z and one float property per scalar; faces as a
/// uchar count and int indices; the comment in the header.
std::string ply_binary(const std::vector<Eigen::Vector3d>& vertices,
                       const std::vector<std::array<int, 3>>& triangles,
                       const std::vector<VertexScalar>& scalars, const std::string& comment);

/// glTF 2.0 binary (one mesh, one node, one primitive): float positions with their bounds,
/// per-vertex normals (area-weighted), uint32 indices and, when `colour_by` has values, a
/// COLOR_0 of viridis between its minimum and maximum; `generator` in the asset. glTF is in
/// metres with y up: `metres_per_unit` scales the positions and the node turns z up to y up.
std::string glb(const std::vector<Eigen::Vector3d>& vertices,
                const std::vector<std::array<int, 3>>& triangles, const VertexScalar& colour_by,
                double metres_per_unit, const std::string& generator);

/// CSV of points with scalar columns: header `x_<unit>,y_<unit>,z_<unit>,<name>_<unit>,...`,
/// one row per point (10 significant digits).
std::string csv_points(const Eigen::Matrix3Xd& points, const std::string& length_unit,
                       const std::vector<VertexScalar>& columns);

}  // namespace hmps::io
