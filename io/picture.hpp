#pragma once
/// \file Headless pictures of particle fields: an orthographic view of the particles as coloured
/// squares with a colour bar, written as PNG (no dependencies).

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace hmps::io {

/// Settings of particle_picture.
struct PictureOptions {
  int width = 1200;  ///< image width [px]; the height follows the view's aspect ratio
  /// Axis looked along (0 x, 1 y, 2 z); −1: the axis of the smallest extent (y on a tie), so
  /// that a beam along x bending in z is seen from the side.
  int view_axis = -1;
  double lo = NAN, hi = NAN;  ///< colour range; NaN: the field's minimum and maximum
};

/// An RGB image, row-major from the top, 3 bytes per pixel.
struct Image {
  int width = 0, height = 0;
  std::vector<std::uint8_t> rgb;
};

/// Renders particles at `points` [m] (3×n) as squares of side `size` [m] coloured by `value`
/// (viridis, lo → hi), nearer particles over farther ones, with a labelled colour bar on the
/// right (range in the field's unit, e.g. Pa).
Image particle_picture(const Eigen::Matrix3Xd& points, const Eigen::VectorXd& value, double size,
                       const PictureOptions& options = {});

/// Draws a vertical viridis colour bar `bar` px wide and `height` px high with its top left
/// corner at (x, y), hi at the top, lo at the bottom, with five labels to its right (about
/// 130 px; the field's unit, e.g. Pa).
void draw_colour_bar(Image& image, int x, int y, int bar, int height, double lo, double hi);

/// The spacing of the lattice on which `points` (3×n) lie: the smallest gap between distinct
/// coordinates along an axis, gaps below 1e-6 of the axis's extent counted as the same
/// coordinate (round-off of stored positions); NaN when no two coordinates differ.
double lattice_spacing(const Eigen::Matrix3Xd& points);

/// The viridis colour map at t in [0, 1] (clamped; NaN → 0) as 8-bit RGB.
std::array<std::uint8_t, 3> viridis(double t);

/// The image as a PNG file's bytes (8-bit RGB, zlib-compressed).
std::string encode_png(const Image& image);

}  // namespace hmps::io
