// Form finding: the candidate lattice: loads and frozen sites.
#include <catch2/catch.hpp>
#include <random>

#include "fixtures.hpp"

using namespace hmps;
using namespace hmps::formfinding;
using namespace hmps::test;

TEST_CASE("self-weight loads every particle with rho g l0^3 and freezes none of them",
          "[formfinding]") {
  json plain = cantilever(8, 0.5), heavy = cantilever(8, 0.5);
  heavy["load_cases"][0]["self_weight"] = true;
  const io::Domain dp = write_domain(plain, "sw_plain"), dh = write_domain(heavy, "sw_heavy");
  const geometry::ParticleSet pp = geometry::voxelize(dp), ph = geometry::voxelize(dh);
  REQUIRE(pp.size() == ph.size());
  const double per = 7850 * 9.81 * std::pow(dh.l0, 3);
  // the explicit load is unchanged, gravity adds ρ g l0³ in −z on every particle
  const Eigen::Vector3d total_plain = pp.loads[0].rowwise().sum();
  const Eigen::Vector3d total_heavy = ph.loads[0].rowwise().sum();
  REQUIRE(total_plain.z() == Approx(-1e6));
  REQUIRE(total_heavy.z() == Approx(-1e6 - per * ph.size()).epsilon(1e-12));
  REQUIRE(total_heavy.x() == Approx(0).margin(1e-9));
  // frozen sites (supported or explicitly loaded) are the same with and without gravity
  const Sites sp = make_sites(dp, read_settings(dp), pp, 2.1);
  const Sites sh = make_sites(dh, read_settings(dh), ph, 2.1);
  REQUIRE(sp.frozen == sh.frozen);
  REQUIRE(std::count(sh.frozen.begin(), sh.frozen.end(), 1) < sh.n / 4);
}
