#include <algorithm>
#include <catch2/catch.hpp>

#include "solver/neighbors.hpp"
#include "test_helpers.hpp"

using namespace hmps;

TEST_CASE("cell-list neighbours equal brute force and are symmetric", "[neighbors]") {
  // an irregular cloud: lattice points with jitter, so no pair sits exactly at the radius
  const Eigen::Matrix3Xd X = solver::fill_boxes(
      {solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(0.007, 0.005, 0.004)}}, 0.001);
  const Eigen::Matrix3Xd Y = X + test::random_field(static_cast<int>(X.cols()), 2e-4, 3);
  const double r = 0.0021;
  const solver::NeighborLists nl = solver::find_neighbors(Y, r);
  const int n = static_cast<int>(Y.cols());
  long pairs = 0;
  for (int i = 0; i < n; ++i) {
    std::vector<int> brute;
    for (int j = 0; j < n; ++j)
      if (j != i && (Y.col(j) - Y.col(i)).norm() < r) brute.push_back(j);
    std::vector<int> got(nl.index.begin() + nl.offset[i], nl.index.begin() + nl.offset[i + 1]);
    REQUIRE(got == brute);
    pairs += static_cast<long>(got.size());
    for (int j : got) {
      auto b = nl.index.begin() + nl.offset[j], e = nl.index.begin() + nl.offset[j + 1];
      REQUIRE(std::find(b, e, i) != e);  // symmetric
    }
  }
  REQUIRE(pairs > 0);
}

TEST_CASE("stencil classes and counts on a lattice box", "[model]") {
  const solver::Model m = test::box_model(9, 9, 9, 0.001, 2.1);
  REQUIRE(m.stencil_size == 32);  // |o|² ∈ {1,2,3,4}: 6 + 12 + 8 + 6
  int full = 0;
  for (int i = 0; i < m.n; ++i) {
    const int cnt = m.offset[i + 1] - m.offset[i];
    if (m.kind[i] != solver::StencilKind::partial) {
      REQUIRE(cnt == 32);
      ++full;
    }
  }
  REQUIRE(full == 5 * 5 * 5);    // two layers from each face
  // corner particle: neighbours inside the octant of radius 2.1
  REQUIRE(m.offset[1] - m.offset[0] == 10);
}
