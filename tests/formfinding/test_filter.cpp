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
