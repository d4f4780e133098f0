// Form finding: the sensitivity filter and the symmetrisation.
#include <algorithm>
#include <catch2/catch.hpp>
#include <random>

#include "fixtures.hpp"
#include "formfinding/filter.hpp"

using namespace hmps;
using namespace hmps::formfinding;
using namespace hmps::test;

TEST_CASE("the filter preserves constants and symmetrize makes mirror images equal",
          "[formfinding]") {
  json dj = cantilever(16, 0.5);
  dj["symmetry"] = {{{"axis", "y"}, {"at", 0.5}}};
  const io::Domain d = write_domain(dj, "filter");
  const Sites s = sites_of(d);
  REQUIRE(!s.filter.cell_site.empty());  // a box domain: the grid, not stored lists
  const Eigen::VectorXd one = Eigen::VectorXd::Ones(s.n);
  REQUIRE((filter_sensitivity(s, one) - one).cwiseAbs().maxCoeff() < 1e-14);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> uni(0, 1);
  Eigen::VectorXd a(s.n);
  for (int i = 0; i < s.n; ++i) a[i] = uni(rng);
  symmetrize(s, a);
  int pairs = 0;
  for (int i = 0; i < s.n; ++i)
    for (int j = 0; j < s.n; ++j)
      if (s.ijk[j] == Eigen::Vector3i(s.ijk[i][0], 7 - s.ijk[i][1], s.ijk[i][2])) {
        REQUIRE(a[i] == a[j]);
        ++pairs;
      }
  REQUIRE(pairs == s.n);
}

TEST_CASE("filter_transpose is the adjoint of the filter", "[formfinding]") {
  const Sites s = sites_of(write_domain(cantilever(16, 0.5), "filter_adjoint"));
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> uni(-1, 1);
  Eigen::VectorXd x(s.n), d(s.n);
  for (int i = 0; i < s.n; ++i) x[i] = uni(rng), d[i] = uni(rng);
  // ⟨F x, d⟩ = ⟨x, Fᵀ d⟩ for random x and d
  const double lhs = filter_sensitivity(s, x).dot(d), rhs = x.dot(filter_transpose(s, d));
  REQUIRE(lhs == Approx(rhs).epsilon(1e-12));
  // and column by column: Fᵀ applied to the unit vector at i is row i of F transposed
  Eigen::VectorXd e = Eigen::VectorXd::Zero(s.n);
  e[37] = 1;
  const Eigen::VectorXd col = filter_transpose(s, e);
  for (int j : {0, 36, 37, 38, 100})
    REQUIRE(col[j] ==
            Approx(filter_sensitivity(s, Eigen::VectorXd::Unit(s.n, j))[37]).margin(1e-15));
}

// a random 40 % of a 12 × 9 × 7 lattice of spacing l0 (a perforated, ragged site set)
static Sites ragged_sites(double l0) {
  Sites s;
  s.l0 = l0;
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0, 1);
  for (int a = 0; a < 12; ++a)
    for (int b = 0; b < 9; ++b)
      for (int c = 0; c < 7; ++c)
        if (uni(rng) < 0.4) s.ijk.emplace_back(a - 3, b + 2, c);
  s.n = static_cast<int>(s.ijk.size());
  s.x.resize(3, s.n);
  for (int i = 0; i < s.n; ++i)
    s.x.col(i) = (s.ijk[i].cast<double>() + Eigen::Vector3d::Constant(0.5)) * l0;
  return s;
}

TEST_CASE("the filter's stencil and grid give the neighbourhoods of a search over the centres",
          "[formfinding]") {
  for (double l0 : {0.0625, 0.05})
    for (double reach : {2.5, 3.0}) {
      const double radius = reach * l0;
      Sites grid = ragged_sites(l0), stored = grid;
      build_filter(grid, radius, FilterLayout::grid);
      build_filter(stored, radius, FilterLayout::stored);
      REQUIRE(!grid.filter.cell_site.empty());
      REQUIRE(stored.filter.cell_site.empty());
      std::mt19937 rng(7);
      std::uniform_real_distribution<double> uni(-1, 1);
      Eigen::VectorXd a(grid.n);
      for (int i = 0; i < grid.n; ++i) a[i] = uni(rng);
      const Eigen::VectorXd fg = filter_sensitivity(grid, a), fs = filter_sensitivity(stored, a);
      const Eigen::VectorXd tg = filter_transpose(grid, a), ts = filter_transpose(stored, a);
      for (int i = 0; i < grid.n; ++i) {
        // brute force over all pairs, by the centres
        double num = 0, den = 0;
        std::vector<int> near;
        for (int j = 0; j < grid.n; ++j) {
          const double d = (grid.x.col(j) - grid.x.col(i)).norm();
          if (j != i && !(d * d < radius * radius)) continue;
          near.push_back(j);
          num += (radius - d) * a[j], den += radius - d;
        }
        std::vector<int> seen;
        for_each_filter_neighbour(grid, i, [&](int j, double) { seen.push_back(j); });
        // the boundary of the ball (3 l0 exactly): a centre search at l0 = 0.05 may round
        // either way, with weight ~1e-17; every other neighbour is found, in ascending order
        if (reach != 3.0 || l0 == 0.0625) REQUIRE(seen == near);
        REQUIRE(std::is_sorted(seen.begin(), seen.end()));
        REQUIRE(grid.filter_weight_sum[i] == Approx(den).epsilon(1e-13));
        REQUIRE(fg[i] == Approx(num / den).epsilon(1e-12).margin(1e-14));
        REQUIRE(fg[i] == Approx(fs[i]).epsilon(1e-13).margin(1e-15));
        REQUIRE(tg[i] == Approx(ts[i]).epsilon(1e-13).margin(1e-15));
        // at a binary-fraction spacing the filter and its weight sums agree to the bit (the
        // form finder's histories do not change); the transpose rounds within an ulp
        if (l0 == 0.0625)
          REQUIRE((fg[i] == fs[i] && grid.filter_weight_sum[i] == stored.filter_weight_sum[i]));
      }
    }
}
