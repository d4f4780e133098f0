// The shaded surface renderer: a cube seen in the iso view shows three faces in three shades,
// the plan view one face filling a square, and the background stays white.
#include <catch2/catch.hpp>
#include <set>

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
