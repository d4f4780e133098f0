#include "render.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <unordered_set>

#include "solver/lattice.hpp"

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
  if (!o.triangle_colours.empty() && o.triangle_colours.size() != T.size())
    throw std::invalid_argument("surface_picture: one colour per triangle expected");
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
  im.height =
      std::clamp(int(std::ceil((span.y() * scale / ss + 2 * margin * im.width))), 16, 4 * im.width);
  const int H = im.height * ss;
  const double ou = 0.5 * (W - span.x() * scale), ow = 0.5 * (H - span.y() * scale);
  std::vector<float> depth(size_t(W) * H, -std::numeric_limits<float>::infinity());
  std::vector<float> shade(size_t(W) * H, -1.0f);
  std::vector<int> owner(o.triangle_colours.empty() ? 0 : size_t(W) * H, -1);  // triangle drawn
  // the light: over the viewer's left shoulder
  const Eigen::Vector3d light = (cam.back + 0.6 * cam.up - 0.5 * cam.right).normalized();
  for (size_t ti = 0; ti < T.size(); ++ti) {
    const auto& t = T[ti];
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
    const double area =
        (q[1] - q[0]).x() * (q[2] - q[0]).y() - (q[1] - q[0]).y() * (q[2] - q[0]).x();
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
        if (z > depth[at]) {
          depth[at] = z, shade[at] = s;
          if (!owner.empty()) owner[at] = static_cast<int>(ti);
        }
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
            const size_t at = size_t(y * ss + j) * W + (x * ss + i);
            const float s = shade[at];
            const double albedo =
                owner.empty() || owner[at] < 0 ? o.colour[ch] : o.triangle_colours[owner[at]][ch];
            sum += s < 0 ? 1.0 : std::min(1.0, s * albedo);
          }
        im.rgb[(size_t(y) * im.width + x) * 3 + ch] =
            static_cast<std::uint8_t>(std::lround(255 * sum / (ss * ss)));
      }
  return im;
}

Image coloured_cubes_picture(const Eigen::Matrix3Xd& X,
                             const std::vector<std::array<double, 3>>& colours, double size,
                             const RenderOptions& o, const Eigen::Matrix3Xd* lattice) {
  const Eigen::Matrix3Xd& L = lattice ? *lattice : X;
  const Eigen::Index n = X.cols();
  if (static_cast<Eigen::Index>(colours.size()) != n || L.cols() != n)
    throw std::invalid_argument(
        "coloured_cubes_picture: one colour and site per particle expected");
  // lattice keys of the sites, for the exposed-face test
  Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  if (n) origin = L.rowwise().minCoeff();
  auto key = [&](Eigen::Index i) {
    return Eigen::Vector3i(((L.col(i) - origin) / size).array().round().cast<int>());
  };
  const auto pack = solver::lattice_key;
  std::unordered_set<std::int64_t> site;
  site.reserve(2 * n);
  for (Eigen::Index i = 0; i < n; ++i) site.insert(pack(key(i)));
  // the exposed faces: two triangles each, outward
  std::vector<Eigen::Vector3d> V;
  std::vector<std::array<int, 3>> T;
  RenderOptions ro = o;
  ro.triangle_colours.clear();
  const double h = size / 2;
  for (Eigen::Index i = 0; i < n; ++i) {
    const Eigen::Vector3i k = key(i);
    for (int a = 0; a < 3; ++a)
      for (int side : {-1, 1}) {
        Eigen::Vector3i q = k;
        q[a] += side;
        if (site.count(pack(q))) continue;
        // the face's corners, counter-clockwise seen from outside (e_b × e_c = e_a)
        const int b = (a + 1) % 3, c = (a + 2) % 3;
        const int base = static_cast<int>(V.size());
        for (const auto& uv : {std::array<double, 2>{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
          Eigen::Vector3d p = X.col(i);
          p[a] += side * h;
          p[b] += uv[0] * h;
          p[c] += side * uv[1] * h;
          V.push_back(p);
        }
        T.push_back({base, base + 1, base + 2});
        T.push_back({base, base + 2, base + 3});
        ro.triangle_colours.push_back(colours[i]);
        ro.triangle_colours.push_back(colours[i]);
      }
  }
  return surface_picture(V, T, ro);
}

Image particle_cubes_picture(const Eigen::Matrix3Xd& X, const Eigen::VectorXd& value, double size,
                             const CubesOptions& o, const Eigen::Matrix3Xd* lattice) {
  const Eigen::Index n = X.cols();
  double vlo = o.lo, vhi = o.hi;
  if (std::isnan(vlo) && n) vlo = value.minCoeff();
  if (std::isnan(vhi) && n) vhi = value.maxCoeff();
  if (!(vhi > vlo)) vhi = vlo + 1;
  std::vector<std::array<double, 3>> colours(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const auto rgb = viridis((value[i] - vlo) / (vhi - vlo));
    colours[i] = {rgb[0] / 255.0, rgb[1] / 255.0, rgb[2] / 255.0};
  }
  // the view on the left, the colour bar with its labels on the right
  const int margin = 20, bar = 24, labels = 130;
  RenderOptions ro = o.render;
  ro.width = std::max(100, o.render.width - bar - labels - 2 * margin);
  const Image view = coloured_cubes_picture(X, colours, size, ro, lattice);
  Image im;
  im.width = view.width + bar + labels + 2 * margin;
  im.height = std::max(view.height, 260);
  im.rgb.assign(size_t(im.width) * im.height * 3, 255);
  const int y0 = (im.height - view.height) / 2;
  for (int y = 0; y < view.height; ++y)
    std::copy_n(&view.rgb[size_t(y) * view.width * 3], size_t(view.width) * 3,
                &im.rgb[(size_t(y + y0) * im.width) * 3]);
  draw_colour_bar(im, view.width + margin, margin, bar, im.height - 2 * margin, vlo, vhi);
  return im;
}

}  // namespace hmps::io
