#include "render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace hmps::io {

namespace {

// the camera's right, up and backward (toward the viewer) unit vectors
struct Camera {
  Eigen::Vector3d right, up, back;
};

Camera camera(View view, const Eigen::Vector3d& extent) {
  // the longest horizontal extent runs along x or y
  const bool along_x = extent.x() >= extent.y();
  const Eigen::Vector3d z = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d back;
  switch (view) {
    case View::plan:
      return {Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), z};
    case View::side:
      back = along_x ? Eigen::Vector3d(0, -1, 0) : Eigen::Vector3d(1, 0, 0);
      break;
    case View::front:
      back = along_x ? Eigen::Vector3d(1, 0, 0) : Eigen::Vector3d(0, 1, 0);
      break;
    case View::iso:
      back = along_x ? Eigen::Vector3d(0.55, -1, 0.75) : Eigen::Vector3d(1, 0.55, 0.75);
      break;
  }
  back.normalize();
  const Eigen::Vector3d right = z.cross(back).normalized();
  return {right, back.cross(right), back};
}

}  // namespace

View view_from_name(const std::string& name) {
  if (name == "iso") return View::iso;
  if (name == "side") return View::side;
  if (name == "plan") return View::plan;
  if (name == "front") return View::front;
  throw std::invalid_argument("unknown view \"" + name + "\" (iso, side, plan, front)");
}

Image surface_picture(const std::vector<Eigen::Vector3d>& V,
                      const std::vector<std::array<int, 3>>& T, const RenderOptions& o) {
  Image im;
  im.width = std::max(16, o.width);
  // bounds and the camera frame
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (const auto& v : V) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  if (V.empty()) lo.setZero(), hi.setOnes();
  const Camera cam = camera(o.view, hi - lo);
  // projected coordinates: u right, w up, depth toward the viewer
  std::vector<Eigen::Vector3d> p(V.size());
  Eigen::Vector2d plo(INFINITY, INFINITY), phi(-INFINITY, -INFINITY);
  for (size_t i = 0; i < V.size(); ++i) {
    p[i] = {cam.right.dot(V[i]), cam.up.dot(V[i]), cam.back.dot(V[i])};
    plo = plo.cwiseMin(p[i].head<2>()), phi = phi.cwiseMax(p[i].head<2>());
  }
  if (V.empty()) plo.setZero(), phi.setOnes();
  const Eigen::Vector2d span = (phi - plo).cwiseMax(1e-300);
  const double margin = 0.04;
  const int ss = 2;  // supersampling per axis
  const int W = im.width * ss;
  const double scale = W * (1 - 2 * margin) / std::max(span.x(), 1e-3 * span.y());
  im.height = std::clamp(int(std::ceil((span.y() * scale / ss + 2 * margin * im.width))), 16,
                         4 * im.width);
  const int H = im.height * ss;
  const double ou = 0.5 * (W - span.x() * scale), ow = 0.5 * (H - span.y() * scale);
  std::vector<float> depth(size_t(W) * H, -std::numeric_limits<float>::infinity());
  std::vector<float> shade(size_t(W) * H, -1.0f);
  // the light: over the viewer's left shoulder
  const Eigen::Vector3d light = (cam.back + 0.6 * cam.up - 0.5 * cam.right).normalized();
  for (const auto& t : T) {
    const Eigen::Vector3d& a = V[t[0]];
    Eigen::Vector3d n = (V[t[1]] - a).cross(V[t[2]] - a);
    if (!(n.squaredNorm() > 0)) continue;
    n.normalize();
    // two-sided Lambert with some ambient light
    const float s = float(0.22 + 0.78 * std::abs(n.dot(light)));
    Eigen::Vector2d q[3];
    double d[3];
    for (int k = 0; k < 3; ++k) {
      q[k] = {ou + (p[t[k]].x() - plo.x()) * scale, H - (ow + (p[t[k]].y() - plo.y()) * scale)};
      d[k] = p[t[k]].z();
    }
    const double area = (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[1] - q[0]).y() * (q[2] - q[0]).x();
    if (std::abs(area) < 1e-12) continue;
    const int x0 = std::max(0, int(std::floor(std::min({q[0].x(), q[1].x(), q[2].x()}))));
    const int x1 = std::min(W - 1, int(std::ceil(std::max({q[0].x(), q[1].x(), q[2].x()}))));
    const int y0 = std::max(0, int(std::floor(std::min({q[0].y(), q[1].y(), q[2].y()}))));
    const int y1 = std::min(H - 1, int(std::ceil(std::max({q[0].y(), q[1].y(), q[2].y()}))));
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x) {
        const Eigen::Vector2d c(x + 0.5, y + 0.5);
        double b[3];
        for (int k = 0; k < 3; ++k) {
          const Eigen::Vector2d& e0 = q[(k + 1) % 3];
          const Eigen::Vector2d& e1 = q[(k + 2) % 3];
          b[k] = ((e1 - e0).x() * (c - e0).y() - (e1 - e0).y() * (c - e0).x()) / area;
        }
        if (b[0] < 0 || b[1] < 0 || b[2] < 0) continue;
        const float z = float(b[0] * d[0] + b[1] * d[1] + b[2] * d[2]);
        const size_t at = size_t(y) * W + x;
        if (z > depth[at]) depth[at] = z, shade[at] = s;
      }
  }
  // down-sample: surface pixels shaded, the background white
  im.rgb.assign(size_t(im.width) * im.height * 3, 255);
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      for (int ch = 0; ch < 3; ++ch) {
        double sum = 0;
        for (int j = 0; j < ss; ++j)
          for (int i = 0; i < ss; ++i) {
            const float s = shade[size_t(y * ss + j) * W + (x * ss + i)];
            sum += s < 0 ? 1.0 : std::min(1.0, s * o.colour[ch]);
          }
        im.rgb[(size_t(y) * im.width + x) * 3 + ch] =
            static_cast<std::uint8_t>(std::lround(255 * sum / (ss * ss)));
      }
  return im;
}

}  // namespace hmps::io
