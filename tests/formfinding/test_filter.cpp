// Form finding: the sensitivity filter and the symmetrisation.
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
