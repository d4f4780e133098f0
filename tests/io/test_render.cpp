// The shaded surface renderer: a cube seen in the iso view shows three faces in three shades,
// the plan view one face filling a square, and the background stays white.
#include <catch2/catch.hpp>
#include <cmath>
#include <set>

#include "io/picture.hpp"
#include "io/render.hpp"

using namespace hmps::io;

namespace {

// a unit cube's 12 triangles, counter-clockwise outward
void cube(std::vector<Eigen::Vector3d>& v, std::vector<std::array<int, 3>>& t) {
  for (int i = 0; i < 8; ++i) v.emplace_back(i & 1, (i >> 1) & 1, (i >> 2) & 1);
  t = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
       {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
}

}  // namespace

TEST_CASE("a cube renders with its visible faces in distinct shades on white", "[render]") {
  std::vector<Eigen::Vector3d> v;
  std::vector<std::array<int, 3>> t;
  cube(v, t);
  RenderOptions o;
  o.width = 200;
  const Image iso = surface_picture(v, t, o);
  REQUIRE(iso.width == 200);
  REQUIRE(iso.rgb.size() == size_t(iso.width) * iso.height * 3);
  // corner pixel: background
  REQUIRE(iso.rgb[0] == 255);
  std::set<int> shades;
  long covered = 0;
  for (size_t p = 0; p < iso.rgb.size(); p += 3)
    if (iso.rgb[p] < 250) ++covered, shades.insert(iso.rgb[p] / 8);
  REQUIRE(covered > 0.2 * iso.width * iso.height);
  REQUIRE(shades.size() >= 3);  // three faces, three shades (edges add in-between values)
  // plan: the top face alone, a square of one shade, the image as tall as wide
  o.view = View::plan;
  const Image plan = surface_picture(v, t, o);
  REQUIRE(plan.height == plan.width);
  const std::uint8_t centre = plan.rgb[(size_t(plan.height / 2) * plan.width + plan.width / 2) * 3];
  REQUIRE(centre < 250);
  REQUIRE(plan.rgb[(size_t(plan.height / 4) * plan.width + plan.width / 4) * 3] == centre);
  REQUIRE_THROWS_AS(view_from_name("top"), std::invalid_argument);
}

TEST_CASE("particles render as shaded cubes in their field's colours, from any view", "[render]") {
  // an L of particles: a row of 6 along x (value 0 … 5) and a column of 3 on its far end
  Eigen::Matrix3Xd X(3, 8);
  Eigen::VectorXd v(8);
  for (int i = 0; i < 6; ++i) X.col(i) = Eigen::Vector3d(i + 0.5, 0.5, 0.5), v[i] = i;
  for (int k = 1; k <= 2; ++k) X.col(5 + k) = Eigen::Vector3d(5.5, 0.5, k + 0.5), v[5 + k] = 5;
  CubesOptions o;
  o.render.width = 600;
  o.render.view = View::side;  // looking along +y: x right, z up
  const Image im = particle_cubes_picture(X, v, 1.0, o);
  REQUIRE(im.width == 600);
  // the view is 600 − 24 − 130 − 40 = 406 px wide, the image's left part; the first cube (low
  // end of viridis: blue above green) at the left, the column's top (high: yellow) at the right
  auto at = [&](double fx, double fy) {
    const int vw = 406, vh = im.height;
    return &im.rgb[3 * (size_t(fy * vh) * im.width + size_t(fx * vw))];
  };
  bool blue = false, yellow = false;
  for (int y = 0; y < im.height; ++y) {
    const std::uint8_t* l = &im.rgb[3 * (size_t(y) * im.width + 40)];
    blue = blue || (l[2] > l[1] && l[2] > 60 && l[0] < 120);
    const std::uint8_t* r = &im.rgb[3 * (size_t(y) * im.width + 370)];
    yellow = yellow || (r[0] > 150 && r[1] > 150 && r[2] < 120);
  }
  REQUIRE(blue);
  REQUIRE(yellow);
  // above the row at the left there is no particle: white
  const std::uint8_t* empty = at(0.1, 0.2);
  REQUIRE((empty[0] == 255 && empty[1] == 255 && empty[2] == 255));
  // the colour bar on the right: yellow at its top, purple at its bottom
  const std::uint8_t* top = &im.rgb[3 * (size_t(21) * im.width + 406 + 20 + 10)];
  REQUIRE((top[0] > 200 && top[1] > 200));
  // cubes tile without gaps or seams: a 2 × 2 × 2 block looks like one cube of twice the size
  Eigen::Matrix3Xd B(3, 8);
  for (int i = 0; i < 8; ++i)
    B.col(i) = Eigen::Vector3d(i & 1, i >> 1 & 1, i >> 2 & 1) + Eigen::Vector3d::Constant(0.5);
  Eigen::Matrix3Xd one(3, 1);
  one.col(0) = Eigen::Vector3d::Constant(1.0);
  CubesOptions iso;
  iso.render.width = 300;
  iso.lo = 0, iso.hi = 1;
  const Image a = particle_cubes_picture(B, Eigen::VectorXd::Zero(8), 1.0, iso);
  const Image b = particle_cubes_picture(one, Eigen::VectorXd::Zero(1), 2.0, iso);
  REQUIRE(a.height == b.height);
  long differ = 0;
  for (size_t p = 0; p < a.rgb.size(); ++p) differ += std::abs(int(a.rgb[p]) - int(b.rgb[p])) > 8;
  REQUIRE(differ < 0.002 * a.rgb.size());  // edge pixels of the supersampling aside
  // per-triangle colours must match the triangles
  std::vector<Eigen::Vector3d> cv;
  std::vector<std::array<int, 3>> ct;
  cube(cv, ct);
  RenderOptions bad;
  bad.triangle_colours.resize(3);
  REQUIRE_THROWS_AS(surface_picture(cv, ct, bad), std::invalid_argument);
}

TEST_CASE("the lattice spacing of stored positions ignores their round-off", "[picture]") {
  Eigen::Matrix3Xd X(3, 6);
  for (int i = 0; i < 6; ++i) X.col(i) = Eigen::Vector3d(0.25 * (i % 3), 0.25 * (i / 3), 0.1);
  REQUIRE(lattice_spacing(X) == Approx(0.25));
  X(0, 4) += 1e-9;  // a frame's position stored with round-off
  X(1, 2) -= 3e-8;
  REQUIRE(lattice_spacing(X) == Approx(0.25).epsilon(1e-6));
  REQUIRE(std::isnan(lattice_spacing(X.leftCols(1))));
}
