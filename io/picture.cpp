#include "picture.hpp"

#include <zlib.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numeric>
#include <stdexcept>

namespace hmps::io {

namespace {

// viridis at nine stops
constexpr std::array<std::array<double, 3>, 9> kViridis = {{{68, 1, 84},
                                                            {72, 40, 120},
                                                            {62, 74, 137},
                                                            {49, 104, 142},
                                                            {38, 130, 142},
                                                            {31, 158, 137},
                                                            {53, 183, 121},
                                                            {109, 205, 89},
                                                            {253, 231, 37}}};

// a 3×5 pixel font for numbers: rows top to bottom, 3 bits each (MSB left)
int glyph_row(char ch, int row) {
  static const char* chars = "0123456789.-+e";
  static const int rows[14][5] = {
      {7, 5, 5, 5, 7}, {2, 6, 2, 2, 7}, {7, 1, 7, 4, 7}, {7, 1, 7, 1, 7}, {5, 5, 7, 1, 1},
      {7, 4, 7, 1, 7}, {7, 4, 7, 5, 7}, {7, 1, 1, 1, 1}, {7, 5, 7, 5, 7}, {7, 5, 7, 1, 7},
      {0, 0, 0, 0, 2}, {0, 0, 7, 0, 0}, {0, 2, 7, 2, 0}, {0, 7, 5, 6, 7}};
  for (int k = 0; chars[k]; ++k)
    if (chars[k] == ch) return rows[k][row];
  return 0;
}

void text(Image& im, int x, int y, const std::string& s, int scale) {
  for (char ch : s) {
    for (int r = 0; r < 5; ++r)
      for (int c = 0; c < 3; ++c)
        if (glyph_row(ch, r) >> (2 - c) & 1)
          for (int dy = 0; dy < scale; ++dy)
            for (int dx = 0; dx < scale; ++dx) {
              const int px = x + c * scale + dx, py = y + r * scale + dy;
              if (px < 0 || py < 0 || px >= im.width || py >= im.height) continue;
              std::uint8_t* p = &im.rgb[3 * (static_cast<size_t>(py) * im.width + px)];
              p[0] = p[1] = p[2] = 0;
            }
    x += 4 * scale;
  }
}

std::uint32_t crc32(const std::string& s, size_t begin) {
  static std::array<std::uint32_t, 256> table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t n = 0; n < 256; ++n) {
      std::uint32_t c = n;
      for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[n] = c;
    }
    return t;
  }();
  std::uint32_t c = 0xFFFFFFFFu;
  for (size_t i = begin; i < s.size(); ++i)
    c = table[(c ^ static_cast<std::uint8_t>(s[i])) & 0xFF] ^ (c >> 8);
  return c ^ 0xFFFFFFFFu;
}

void put32(std::string& s, std::uint32_t v) {
  for (int k = 3; k >= 0; --k) s.push_back(static_cast<char>(v >> (8 * k) & 0xFF));
}

void chunk(std::string& png, const char* type, const std::string& data) {
  put32(png, static_cast<std::uint32_t>(data.size()));
  const size_t start = png.size();
  png += type;
  png += data;
  put32(png, crc32(png, start));
}

}  // namespace

std::array<std::uint8_t, 3> viridis(double t) {
  t = std::clamp(std::isfinite(t) ? t : 0.0, 0.0, 1.0) * 8;
  const int k = std::min(7, static_cast<int>(t));
  const double f = t - k;
  std::array<std::uint8_t, 3> c;
  for (int a = 0; a < 3; ++a)
    c[a] =
        static_cast<std::uint8_t>(std::lround(kViridis[k][a] * (1 - f) + kViridis[k + 1][a] * f));
  return c;
}

Image particle_picture(const Eigen::Matrix3Xd& X, const Eigen::VectorXd& value, double size,
                       const PictureOptions& o) {
  const int n = static_cast<int>(X.cols());
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(INFINITY), hi = -lo;
  for (int i = 0; i < n; ++i) lo = lo.cwiseMin(X.col(i)), hi = hi.cwiseMax(X.col(i));
  lo.array() -= size / 2;
  hi.array() += size / 2;
  const Eigen::Vector3d ext = hi - lo;
  int depth = o.view_axis;
  if (depth < 0) {  // the smallest extent, y preferred on a tie
    depth = 1;
    for (int a : {0, 2})
      if (ext[a] < ext[depth] * (1 - 1e-9)) depth = a;
  }
  const int ax = depth == 0 ? 1 : 0, ay = depth == 2 ? 1 : 2;  // image right and up
  double vlo = o.lo, vhi = o.hi;
  if (std::isnan(vlo) && n) vlo = value.minCoeff();
  if (std::isnan(vhi) && n) vhi = value.maxCoeff();
  if (!(vhi > vlo)) vhi = vlo + 1;

  // layout: margin, the view, a gap, the colour bar with its labels
  const int margin = 20, bar = 24, labels = 130;
  const int view_w = std::max(100, o.width - 2 * margin - bar - labels - 20);
  const double scale = view_w / std::max(ext[ax], 1e-300);
  const int view_h = std::max(1, static_cast<int>(std::ceil(ext[ay] * scale)));
  Image im;
  im.width = o.width;
  im.height = std::max(view_h + 2 * margin, 260);
  im.rgb.assign(static_cast<size_t>(im.width) * im.height * 3, 255);
  const int y0 = (im.height - view_h) / 2;

  // painter's order: far particles first (the viewer looks along +depth from below)
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(), [&](int a, int b) { return X(depth, a) > X(depth, b); });
  const int half = std::max(1, static_cast<int>(std::lround(0.5 * size * scale)));
  for (int i : order) {
    const int cx = margin + static_cast<int>((X(ax, i) - lo[ax]) * scale);
    const int cy = y0 + view_h - static_cast<int>((X(ay, i) - lo[ay]) * scale);
    const auto c = viridis((value[i] - vlo) / (vhi - vlo));
    for (int py = std::max(0, cy - half); py < std::min(im.height, cy + half); ++py)
      for (int px = std::max(0, cx - half); px < std::min(im.width, cx + half); ++px) {
        std::uint8_t* p = &im.rgb[3 * (static_cast<size_t>(py) * im.width + px)];
        const bool edge = py == cy - half || px == cx - half;  // a thin darker outline
        for (int a = 0; a < 3; ++a) p[a] = edge ? static_cast<std::uint8_t>(c[a] * 0.7) : c[a];
      }
  }

  draw_colour_bar(im, im.width - margin - labels - bar, margin, bar, im.height - 2 * margin, vlo,
                  vhi);
  return im;
}

void draw_colour_bar(Image& im, int bx, int by, int bar, int bh, double vlo, double vhi) {
  for (int py = 0; py < bh; ++py) {
    const auto c = viridis(1.0 - static_cast<double>(py) / std::max(1, bh - 1));
    for (int px = 0; px < bar; ++px) {
      if (bx + px < 0 || by + py < 0 || bx + px >= im.width || by + py >= im.height) continue;
      std::uint8_t* p = &im.rgb[3 * (static_cast<size_t>(by + py) * im.width + bx + px)];
      p[0] = c[0], p[1] = c[1], p[2] = c[2];
    }
  }
  for (int k = 0; k <= 4; ++k) {
    const double v = vhi - (vhi - vlo) * k / 4.0;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.3e", v);
    const int ty = by + (bh - 1) * k / 4 - 5;
    text(im, bx + bar + 8, std::clamp(ty, 0, std::max(0, im.height - 10)), buf, 2);
  }
}

double lattice_spacing(const Eigen::Matrix3Xd& x) {
  double best = INFINITY;
  std::vector<double> c(x.cols());
  for (int a = 0; a < 3; ++a) {
    for (Eigen::Index i = 0; i < x.cols(); ++i) c[i] = x(a, i);
    std::sort(c.begin(), c.end());
    if (c.empty()) break;
    const double same = 1e-6 * (c.back() - c.front());
    for (size_t i = 1; i < c.size(); ++i)
      if (c[i] - c[i - 1] > same) best = std::min(best, c[i] - c[i - 1]);
  }
  return std::isfinite(best) ? best : NAN;
}

std::string encode_png(const Image& im) {
  std::string png("\x89PNG\r\n\x1a\n", 8);
  std::string ihdr;
  put32(ihdr, static_cast<std::uint32_t>(im.width));
  put32(ihdr, static_cast<std::uint32_t>(im.height));
  ihdr += std::string("\x08\x02\x00\x00\x00", 5);  // 8 bit, RGB, deflate, no filter, no interlace
  chunk(png, "IHDR", ihdr);
  // raw scanlines, each with filter byte 0
  std::string raw;
  raw.reserve(static_cast<size_t>(im.height) * (3 * im.width + 1));
  for (int y = 0; y < im.height; ++y) {
    raw.push_back(0);
    raw.append(reinterpret_cast<const char*>(&im.rgb[3 * static_cast<size_t>(y) * im.width]),
               3 * static_cast<size_t>(im.width));
  }
  // the zlib stream (deflate, level 6: a shaded form compresses about tenfold)
  uLongf zn = compressBound(static_cast<uLong>(raw.size()));
  std::string z(zn, '\0');
  if (compress2(reinterpret_cast<Bytef*>(z.data()), &zn, reinterpret_cast<const Bytef*>(raw.data()),
                static_cast<uLong>(raw.size()), 6) != Z_OK)
    throw std::runtime_error("PNG: zlib compression failed");
  z.resize(zn);
  chunk(png, "IDAT", z);
  chunk(png, "IEND", "");
  return png;
}

}  // namespace hmps::io
