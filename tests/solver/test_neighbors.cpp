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
  REQUIRE(full == 5 * 5 * 5);  // two layers from each face
  // corner particle: neighbours inside the octant of radius 2.1
  REQUIRE(m.offset[1] - m.offset[0] == 10);
}

TEST_CASE("a bond filter keeps only the pairs it accepts", "[model]") {
  const solver::Model full = test::box_model(6, 6, 6, 0.001, 2.1);
  const Eigen::Matrix3Xd X = full.X;
  // keep the 26-neighbour cube, drop the pairs two spacings apart along an axis
  solver::BuildOptions bo;
  bo.keep = [&X](int i, int j) { return (X.col(j) - X.col(i)).norm() < 1.9e-3; };
  const solver::Model m =
      solver::build_model(X, 0.001, 2.1, solver::Material{}, std::vector<std::uint8_t>(X.cols(), 0),
                          Eigen::Matrix3Xd::Zero(3, X.cols()), bo);
  for (int i = 0; i < m.n; ++i) {
    int expect = 0;
    for (int e = full.offset[i]; e < full.offset[i + 1]; ++e)
      expect += (X.col(full.neighbor[e]) - X.col(i)).norm() < 1.9e-3;
    REQUIRE(m.offset[i + 1] - m.offset[i] == expect);
    for (int e = m.offset[i]; e < m.offset[i + 1]; ++e) {
      const int j = m.neighbor[e];
      REQUIRE((X.col(j) - X.col(i)).norm() < 1.9e-3);
      REQUIRE(std::find(m.neighbor.begin() + m.offset[j], m.neighbor.begin() + m.offset[j + 1],
                        i) != m.neighbor.begin() + m.offset[j + 1]);
    }
  }
}

TEST_CASE("lifted moment matrices: a one-layer sheet gets a model with exact in-plane gradients",
          "[model]") {
  const double l0 = 0.001;
  const Eigen::Matrix3Xd X =
      solver::fill_boxes({solver::Box{Eigen::Vector3d::Zero(), Eigen::Vector3d(6, 5, 1) * l0}}, l0);
  const int n = static_cast<int>(X.cols());
  auto build = [&](bool lift) {
    solver::BuildOptions bo;
    bo.regularise_moments = lift;
    return solver::build_model(X, l0, 2.1, solver::Material{}, std::vector<std::uint8_t>(n, 0),
                               Eigen::Matrix3Xd::Zero(3, n), bo);
  };
  REQUIRE_THROWS_AS(build(false), solver::ModelError);  // every A_i is singular across the sheet
  const solver::Model m = build(true);
  REQUIRE(m.Ainv.allFinite());
  // an in-plane affine field u = G X: H = G at every particle, no strain across the sheet
  Eigen::Matrix3d G = Eigen::Matrix3d::Zero();
  G << 1e-3, 2e-3, 0, -1e-3, 3e-3, 0, 4e-3, -2e-3, 0;
  solver::State s = solver::make_state(m);
  s.u = G * X;
  solver::compute_stress(m, s);
  for (int i = 0; i < n; ++i)
    REQUIRE((Eigen::Map<const Eigen::Matrix3d>(s.H.col(i).data()) - G).norm() < 1e-12);
}

TEST_CASE("a model from given neighbour lists equals the searched one", "[model]") {
  const solver::Model a = test::box_model(7, 6, 5, 0.001, 2.1);
  const solver::NeighborLists nl = solver::find_neighbors(a.X, a.re * (1 - 1e-9));
  solver::BuildOptions bo;
  bo.neighbors = &nl;
  const solver::Model b = solver::build_model(a.X, a.l0, 2.1, a.material, a.fixed, a.load, bo);
  REQUIRE(b.offset == a.offset);
  REQUIRE(b.neighbor == a.neighbor);
  REQUIRE(b.pair == a.pair);
  REQUIRE(b.pair_offset == a.pair_offset);
  REQUIRE(b.Ainv == a.Ainv);
  REQUIRE(b.moment_col == a.moment_col);
  // only the partial rows store pair ids and moment matrices
  long partial_entries = 0, partial_rows = 0;
  for (int i = 0; i < a.n; ++i)
    if (a.kind[i] != solver::StencilKind::full) {
      partial_entries += a.offset[i + 1] - a.offset[i];
      ++partial_rows;
      REQUIRE(a.moment_col[i] >= 0);
    } else {
      REQUIRE(a.moment_col[i] == -1);
    }
  REQUIRE(static_cast<long>(a.pair.size()) == partial_entries);
  REQUIRE(partial_entries < a.entries());
  REQUIRE(a.Ainv.cols() == partial_rows);
  REQUIRE(a.wr_sum.cols() == partial_rows);
  REQUIRE(partial_rows < a.n);
  // every row's A_i⁻¹ (the full rows take the stencil's) against its own sum Σ w r0 r0ᵀ, and
  // every entry's r0 (from its pair id, implied or stored) against the positions
  for (int i = 0; i < a.n; ++i) {
    Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
    for (int e = a.offset[i]; e < a.offset[i + 1]; ++e) {
      const Eigen::Vector3d r = a.r0(i, e);
      REQUIRE((r - (a.X.col(a.neighbor[e]) - a.X.col(i))).norm() < 1e-12 * a.l0);
      A += a.weight(i, e) * r * r.transpose();
    }
    const Eigen::Map<const Eigen::Matrix3d> Ai(a.ainv(i));
    REQUIRE((Ai * A - Eigen::Matrix3d::Identity()).norm() < 1e-12);
    // and its Σ w r0 (zero for the full rows)
    Eigen::Vector3d wr = Eigen::Vector3d::Zero();
    for (int e = a.offset[i]; e < a.offset[i + 1]; ++e) wr += a.weight(i, e) * a.r0(i, e);
    REQUIRE((Eigen::Map<const Eigen::Vector3d>(a.wr(i)) - wr).norm() < 1e-12 * a.l0);
  }
}
