// Form finding: the candidate lattice: loads and frozen sites.
#include <algorithm>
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

TEST_CASE("symmetry planes are detected where particles, supports and loads are symmetric",
          "[formfinding]") {
  // the cantilever: symmetric about y = 0.5 (clamped face, line load along the whole edge); not
  // about x or z (clamp at x = 0, load at z = 0)
  const io::Domain d = write_domain(cantilever(8, 0.5), "detect");
  REQUIRE(d.symmetry_auto);
  const Sites s = sites_of(d);
  REQUIRE(s.planes_detected);
  REQUIRE(s.planes.size() == 1);
  REQUIRE(s.planes[0].axis == 1);
  REQUIRE(s.planes[0].at == Approx(0.5).epsilon(1e-15));
  REQUIRE(s.symmetric_loads);
  int pairs = 0;
  for (int i = 0; i < s.n; ++i)
    for (int j = 0; j < s.n; ++j)
      if (s.ijk[j] == Eigen::Vector3i(s.ijk[i][0], 3 - s.ijk[i][1], s.ijk[i][2]))
        pairs += s.orbit[i] == s.orbit[j];
  REQUIRE(pairs == s.n);
  // mirror_sites: the image across y = 0.5 of each site, an involution; across x = 1 too, but
  // not across x = 0.5, whose images of sites beyond x = 1 lie outside the lattice
  const std::vector<int> image = mirror_sites(s, s.planes[0].axis, s.planes[0].at);
  for (int i = 0; i < s.n; ++i) {
    REQUIRE(image[i] >= 0);
    REQUIRE(s.ijk[image[i]] == Eigen::Vector3i(s.ijk[i][0], 3 - s.ijk[i][1], s.ijk[i][2]));
    REQUIRE(image[image[i]] == i);
  }
  const std::vector<int> across_x = mirror_sites(s, 0, 1.0);
  REQUIRE(std::count(across_x.begin(), across_x.end(), -1) == 0);
  const std::vector<int> off_centre = mirror_sites(s, 0, 0.5);
  REQUIRE(std::count(off_centre.begin(), off_centre.end(), -1) == s.n / 2);
  // the load on one half of the edge breaks it; "symmetry": [] turns detection off
  json half = cantilever(8, 0.5);
  half["load_cases"][0]["loads"][0]["region"]["box"]["max"][1] = 0.5;
  REQUIRE(sites_of(write_domain(half, "detect_half")).planes.empty());
  json off = cantilever(8, 0.5);
  off["symmetry"] = json::array();
  const io::Domain doff = write_domain(off, "detect_off");
  REQUIRE_FALSE(doff.symmetry_auto);
  REQUIRE(sites_of(doff).planes.empty());
  // a domain symmetric about every axis: a bar clamped at both ends under an axial pair of loads
  json bar = cantilever(8, 0.5);
  bar["supports"][0]["region"]["box"] = {{"min", {0, 0, 0}}, {"max", {2, 1, 1}}};
  bar["supports"][0]["fix"] = {"y"};
  bar["load_cases"][0]["loads"] = {
      {{"region", {{"box", {{"min", {0, 0, 0}}, {"max", {0.25, 1, 1}}}}}}, {"force", {-1e3, 0, 0}}},
      {{"region", {{"box", {{"min", {1.75, 0, 0}}, {"max", {2, 1, 1}}}}}}, {"force", {1e3, 0, 0}}}};
  const Sites sb = sites_of(write_domain(bar, "detect_bar"));
  REQUIRE(sb.planes.size() == 3);
}
