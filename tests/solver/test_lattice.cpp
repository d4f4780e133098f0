// Lattices filled into boxes (solver/lattice.cpp): the plain fill and the volume-weighted one.
#include <algorithm>
#include <catch2/catch.hpp>
#include <numeric>
#include <random>

#include "solver/lattice.hpp"

using namespace hmps::solver;

namespace {

double weighted_volume(const WeightedFill& f, double l0) {
  return std::accumulate(f.weight.begin(), f.weight.end(), 0.0) * l0 * l0 * l0;
}

}  // namespace

TEST_CASE("a weighted fill of voxel-aligned boxes is the plain fill with unit weights",
          "[lattice]") {
  const double l0 = 0.02;
  const std::vector<Box> boxes = {{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.2, 0.1, 0.06)},
                                  {Eigen::Vector3d(0.1, 0, 0.04), Eigen::Vector3d(0.16, 0.1, 0.2)}};
  const WeightedFill f = fill_boxes_weighted(boxes, l0);
  const Eigen::Matrix3Xd plain = fill_boxes(boxes, l0);
  REQUIRE(f.X.cols() == plain.cols());
  REQUIRE(f.X == plain);
  REQUIRE(f.weighted == 0);
  for (double w : f.weight) REQUIRE(w == 1.0);
  for (Eigen::Index i = 0; i < f.X.cols(); ++i)
    for (int r = 0; r < 6; ++r) REQUIRE(f.reach(r, i) == 0.5 * l0);
}

TEST_CASE("faces between lattice planes end the outermost particles' material there", "[lattice]") {
  const double l0 = 0.02;
  SECTION("a face through the centres gives them half a voxel, an edge a quarter") {
    // 0.05 = 2.5 l0 along y and z: the centres at 0.05 lie on the faces
    const std::vector<Box> box = {{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.2, 0.05, 0.05)}};
    const WeightedFill f = fill_boxes_weighted(box, l0);
    REQUIRE(fill_boxes(box, l0).cols() == 10 * 2 * 2);  // strictly inside: 2 of 2.5 rows
    REQUIRE(f.X.cols() == 10 * 3 * 3);
    for (Eigen::Index i = 0; i < f.X.cols(); ++i) {
      const int on = (std::abs(f.X(1, i) - 0.05) < 1e-12) + (std::abs(f.X(2, i) - 0.05) < 1e-12);
      CAPTURE(i, on);
      REQUIRE(f.weight[i] == Approx(on == 0 ? 1.0 : on == 1 ? 0.5 : 0.25));
    }
    REQUIRE(weighted_volume(f, l0) == Approx(0.2 * 0.05 * 0.05).epsilon(1e-12));
    REQUIRE(f.weighted == 10 * 5);
  }
  SECTION("any face position: the volume is exact and moves continuously") {
    double last = 0;
    for (double hi : {0.237, 0.24, 0.2401, 0.249, 0.25, 0.2501, 0.259}) {
      CAPTURE(hi);
      const WeightedFill f = fill_boxes_weighted(
          {{Eigen::Vector3d(0, 0.003, 0), Eigen::Vector3d(hi, 0.047, 0.04)}}, l0);
      REQUIRE(weighted_volume(f, l0) == Approx(hi * 0.044 * 0.04).epsilon(1e-12));
      for (double w : f.weight) REQUIRE((w > 0 && w < 2.0 * 2.0 * 2.0));
      REQUIRE(weighted_volume(f, l0) > last);
      last = weighted_volume(f, l0);
    }
  }
  SECTION("boxes that meet on a plane of centres leave no gap") {
    const std::vector<Box> two = {{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, 0.1, 0.1)},
                                  {Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0.1, 0.1, 0.1)}};
    REQUIRE(fill_boxes(two, l0).cols() == 4 * 5 * 5);  // the plain fill drops the row at 0.05
    const WeightedFill f = fill_boxes_weighted(two, l0);
    REQUIRE(f.X.cols() == 5 * 5 * 5);
    REQUIRE(f.weighted == 0);
    REQUIRE(weighted_volume(f, l0) == Approx(0.1 * 0.1 * 0.1).epsilon(1e-12));
  }
  SECTION("a box between two planes of centres extends the material of the sites next to it") {
    // [0, 0.05] ends on the centres at 0.05; [0.05, 0.058] holds no centre and takes them on
    const std::vector<Box> two = {{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, 0.1, 0.1)},
                                  {Eigen::Vector3d(0.05, 0, 0), Eigen::Vector3d(0.058, 0.1, 0.1)},
                                  // far away, holding no centre: no effect
                                  {Eigen::Vector3d(0.3, 0, 0), Eigen::Vector3d(0.305, 0.1, 0.1)}};
    const WeightedFill f = fill_boxes_weighted(two, l0);
    REQUIRE(f.X.cols() == 3 * 5 * 5);
    for (Eigen::Index i = 0; i < f.X.cols(); ++i)
      if (std::abs(f.X(0, i) - 0.05) < 1e-12) REQUIRE(f.weight[i] == Approx(0.9));
    REQUIRE(weighted_volume(f, l0) == Approx(0.058 * 0.1 * 0.1).epsilon(1e-12));
  }
  SECTION("a box of no thickness through a row of centres holds no particle") {
    const WeightedFill f =
        fill_boxes_weighted({{Eigen::Vector3d(0, 0.05, 0), Eigen::Vector3d(0.1, 0.05, 0.1)}}, l0);
    REQUIRE(f.X.cols() == 0);
  }
}

TEST_CASE("random boxes near planes of centres: weights in range, a single box's volume exact",
          "[lattice]") {
  // faces on voxel faces, on planes of centres, or anywhere; one to four boxes per trial
  std::mt19937 rng(7);
  const double l0 = 0.02;
  std::uniform_int_distribution<int> plane(-6, 14), count(1, 4), kind(0, 2);
  std::uniform_real_distribution<double> anywhere(-0.13, 0.29);
  auto coordinate = [&] {
    const int k = kind(rng);
    return k == 0 ? plane(rng) * l0 : k == 1 ? (plane(rng) + 0.5) * l0 : anywhere(rng);
  };
  int exact_checked = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    std::vector<Box> boxes(count(rng));
    for (Box& b : boxes)
      for (int a = 0; a < 3; ++a) {
        const double p = coordinate(), q = coordinate();
        b.lo[a] = std::min(p, q), b.hi[a] = std::max(p, q);
      }
    const WeightedFill f = fill_boxes_weighted(boxes, l0);
    CAPTURE(trial);
    REQUIRE(f.weight.size() == static_cast<size_t>(f.X.cols()));
    if (!f.weight.empty()) {
      const auto [lo, hi] = std::minmax_element(f.weight.begin(), f.weight.end());
      REQUIRE(*lo > 0);
      REQUIRE(*hi < 8);
    }
    // a box that holds a site: its material is its volume (one thinner than l0 between two
    // planes of centres holds none)
    if (boxes.size() == 1 && f.X.cols() > 0) {
      ++exact_checked;
      REQUIRE(weighted_volume(f, l0) ==
              Approx((boxes[0].hi - boxes[0].lo).prod()).epsilon(1e-9).margin(1e-15));
    }
  }
  REQUIRE(exact_checked > 300);
}
