#pragma once
/// \file Headless shaded pictures of triangle surfaces: an orthographic z-buffer rasteriser with
/// Lambert shading and 2 × 2 supersampling (no dependencies), for reports and closing notes.

#include <Eigen/Core>
#include <array>
#include <string>
#include <vector>

#include "picture.hpp"

namespace hmps::io {

/// Where a surface picture looks from (z is up).
enum class View {
  iso,    ///< from (+x, −y, +z) above the front right, the usual axonometric view
  side,   ///< horizontally, across the longest horizontal extent (a bridge seen from the side)
  plan,   ///< from above, down −z
  front,  ///< horizontally, along the longest horizontal extent
};

/// The view named "iso", "side", "plan" or "front"; throws std::invalid_argument otherwise.
View view_from_name(const std::string& name);

/// Settings of surface_picture.
struct RenderOptions {
  int width = 1200;  ///< image width [px]; the height follows the view's aspect ratio
  View view = View::iso;
  std::array<double, 3> colour = {0.82, 0.80, 0.76};  ///< surface albedo, RGB in [0, 1]
  /// Albedo per triangle (RGB in [0, 1]); empty: `colour` everywhere.
  std::vector<std::array<double, 3>> triangle_colours;
};

/// Renders the triangles (vertex indices into `vertices`, any consistent length unit) shaded by
/// a light over the viewer's left shoulder, on a white background, nearest surface visible.
Image surface_picture(const std::vector<Eigen::Vector3d>& vertices,
                      const std::vector<std::array<int, 3>>& triangles,
                      const RenderOptions& options = {});

/// Renders particles as cubes of side `size` centred at `points` (3×n), each with its albedo
/// `colours[i]` (RGB in [0, 1]), shaded as surface_picture shades, from `options.view`; only the
/// faces between a particle and an empty lattice site are drawn, the sites taken from
/// `lattice` (3×n, default `points`: the reference positions of a deformed frame).
Image coloured_cubes_picture(const Eigen::Matrix3Xd& points,
                             const std::vector<std::array<double, 3>>& colours, double size,
                             const RenderOptions& options = {},
                             const Eigen::Matrix3Xd* lattice = nullptr);

/// Settings of particle_cubes_picture.
struct CubesOptions {
  RenderOptions render;       ///< width (the whole image's, colour bar included) and view
  double lo = NAN, hi = NAN;  ///< colour range; NaN: the field's minimum and maximum
};

/// coloured_cubes_picture with the colours of `value` (viridis, lo → hi) and a labelled colour
/// bar on the right; `size` is the lattice spacing in `points`' unit.
Image particle_cubes_picture(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& value,
                             double size, const CubesOptions& options = {},
                             const Eigen::Matrix3Xd* lattice = nullptr);

}  // namespace hmps::io
