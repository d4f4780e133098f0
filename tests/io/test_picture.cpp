// The headless picture: a valid PNG (signature, chunk CRCs, zlib Adler-32) and colour where the
// particles are.
#include <catch2/catch.hpp>
#include <cstdint>
#include <string>
#include <zlib.h>

#include "io/picture.hpp"

using namespace hmps::io;

namespace {
std::uint32_t be32(const std::string& s, size_t p) {
  return std::uint32_t(std::uint8_t(s[p])) << 24 | std::uint32_t(std::uint8_t(s[p + 1])) << 16 |
         std::uint32_t(std::uint8_t(s[p + 2])) << 8 | std::uint8_t(s[p + 3]);
}
std::uint32_t crc(const std::string& s, size_t b, size_t e) {
  std::uint32_t c = 0xFFFFFFFFu;
  for (size_t i = b; i < e; ++i) {
    c ^= std::uint8_t(s[i]);
    for (int k = 0; k < 8; ++k) c = c & 1 ? 0xEDB88320u ^ (c >> 1) : c >> 1;
  }
  return c ^ 0xFFFFFFFFu;
}
}  // namespace

TEST_CASE("particle pictures are valid PNG files with the field's colours", "[picture]") {
  // a 10 × 1 × 3 row of particles, value rising along x
  Eigen::Matrix3Xd X(3, 30);
  Eigen::VectorXd v(30);
  for (int i = 0; i < 10; ++i)
    for (int k = 0; k < 3; ++k)
      X.col(3 * i + k) = Eigen::Vector3d(i + 0.5, 0.5, k + 0.5), v[3 * i + k] = i;
  PictureOptions o;
  o.width = 400;
  const Image im = particle_picture(X, v, 1.0, o);
  REQUIRE(im.width == 400);
  REQUIRE(im.rgb.size() == size_t(im.width) * im.height * 3);
  // the view's middle row: dark purple at the left end (low), yellow at the right end (high)
  const int y = im.height / 2;
  auto px = [&](int x) { return &im.rgb[3 * (size_t(y) * im.width + x)]; };
  const std::uint8_t* left = px(20 + 12);
  REQUIRE(int(left[2]) > int(left[1]));  // viridis low end: blue above green
  const int right_x = 20 + int((400 - 2 * 20 - 24 - 130 - 20) * 9.5 / 10);
  const std::uint8_t* right = px(right_x);
  REQUIRE(int(right[0]) > 150);
  REQUIRE(int(right[1]) > 150);  // yellow
  const std::string png = encode_png(im);
  REQUIRE(png.compare(0, 8, std::string("\x89PNG\r\n\x1a\n", 8)) == 0);
  // walk the chunks and check every CRC; the IDAT holds the zlib stream
  size_t p = 8;
  std::string types;
  while (p + 12 <= png.size()) {
    const std::uint32_t len = be32(png, p);
    REQUIRE(p + 12 + len <= png.size());
    REQUIRE(crc(png, p + 4, p + 8 + len) == be32(png, p + 8 + len));
    types += png.substr(p + 4, 4) + " ";
    if (png.compare(p + 4, 4, "IDAT") == 0) {
      // the scanlines come back: a filter byte 0 and the pixels, row by row
      uLongf n = uLongf(im.height) * (3 * im.width + 1);
      std::string raw(n, '\0');
      REQUIRE(uncompress(reinterpret_cast<Bytef*>(raw.data()), &n,
                         reinterpret_cast<const Bytef*>(png.data() + p + 8), len) == Z_OK);
      REQUIRE(n == raw.size());
      for (int y = 0; y < im.height; ++y) {
        REQUIRE(raw[size_t(y) * (3 * im.width + 1)] == 0);
        REQUIRE(raw.compare(size_t(y) * (3 * im.width + 1) + 1, 3 * im.width,
                            reinterpret_cast<const char*>(&im.rgb[3 * size_t(y) * im.width]),
                            3 * im.width) == 0);
      }
    }
    if (png.compare(p + 4, 4, "IHDR") == 0) {
      REQUIRE(be32(png, p + 8) == std::uint32_t(im.width));
      REQUIRE(be32(png, p + 12) == std::uint32_t(im.height));
    }
    p += 12 + len;
  }
  REQUIRE(p == png.size());
  REQUIRE(types == "IHDR IDAT IEND ");
}
