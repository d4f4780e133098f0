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

TEST_CASE("refined particles fill each voxel and share its support and load", "[formfinding]") {
  json dj = cantilever(8, 0.5);
  dj["load_cases"][0]["self_weight"] = true;
  const io::Domain d = write_domain(dj, "refine_particles");
  const geometry::ParticleSet ps = geometry::voxelize(d);
  for (const int r : {2, 3}) {
    CAPTURE(r);
    const geometry::ParticleSet f = refine_particles(ps, r);
    const int r3 = r * r * r;
    REQUIRE(f.size() == r3 * ps.size());
    REQUIRE(f.l0 == Approx(ps.l0 / r));
    for (int k = 0; k < f.size(); ++k) {
      const int i = k / r3;
      // inside its particle's voxel, at the centre of its own sub-voxel
      REQUIRE((f.x.col(k) - ps.x.col(i)).cwiseAbs().maxCoeff() <=
              0.5 * ps.l0 * (1 - 1.0 / r) + 1e-12);
      REQUIRE((f.x.col(k).array() / f.l0 - 0.5 - f.ijk[k].cast<double>().array()).abs().maxCoeff() <
              1e-9);
      REQUIRE(f.ijk[k].cwiseQuotient(Eigen::Vector3i::Constant(r)) == ps.ijk[i]);
      REQUIRE(f.role[k] == ps.role[i]);
      REQUIRE(f.fixed[k] == ps.fixed[i]);
    }
    // children are distinct, and each load case's total is kept
    std::vector<Eigen::Vector3i> keys = f.ijk;
    std::sort(keys.begin(), keys.end(), [](const auto& a, const auto& b) {
      return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
    });
    REQUIRE(std::adjacent_find(keys.begin(), keys.end()) == keys.end());
    REQUIRE((f.loads[0].rowwise().sum() - ps.loads[0].rowwise().sum()).norm() <
            1e-9 * ps.loads[0].rowwise().sum().norm());
    // the refined sites: the self-weight per (smaller) particle, the same frozen pattern
    const Sites s = make_refined_sites(d, read_settings(d), ps, 2.1, r);
    REQUIRE(s.fine);
    REQUIRE(s.refinement == r);
    REQUIRE(s.fine->n == f.size());
    REQUIRE(s.fine->self_weight[0] == Approx(s.self_weight[0] / r3).epsilon(1e-12));
    for (int k = 0; k < s.fine->n; ++k) REQUIRE(s.fine->frozen[k] == s.frozen[k / r3]);
    REQUIRE(s.fine->symmetric_loads == s.symmetric_loads);
  }
}

TEST_CASE("the analysis refinement follows the filter radius unless the domain sets it",
          "[formfinding]") {
  REQUIRE(auto_refinement(0.1, 0.1) == 2);
  REQUIRE(auto_refinement(0.1, 0.15) == 2);
  REQUIRE(auto_refinement(0.1, 0.2) == 1);
  REQUIRE(auto_refinement(0.1, 0.3) == 1);
  json dj = cantilever(8, 0.5, {{"filter_radius", 0.375}});  // l0 = 0.25: 1.5 l0
  Settings st = read_settings(write_domain(dj, "refine_auto"));
  REQUIRE(st.analysis_refinement == 2);
  REQUIRE(st.analysis_refinement_auto);
  dj["form_finding"]["analysis_refinement"] = 1;
  st = read_settings(write_domain(dj, "refine_one"));
  REQUIRE(st.analysis_refinement == 1);
  REQUIRE_FALSE(st.analysis_refinement_auto);
  for (const int bad : {-1, 5}) {
    dj["form_finding"]["analysis_refinement"] = bad;
    const io::Domain d = write_domain(dj, "refine_bad");
    REQUIRE_THROWS_WITH(read_settings(d), Catch::Contains("/form_finding/analysis_refinement"));
  }
}

TEST_CASE("the overlap of two forms at two spacings counts the volume they share",
          "[formfinding]") {
  // the same domain voxelised at two spacings (l0 and l0 / 2)
  const Sites c = sites_of(write_domain(cantilever(8, 0.5), "overlap_coarse"));
  const Sites f = sites_of(write_domain(cantilever(16, 0.5), "overlap_fine"));
  REQUIRE(f.n == 8 * c.n);
  std::vector<std::uint8_t> cs(c.n, 1), fs(f.n, 1);
  REQUIRE(form_overlap(c, cs, f, fs) == Approx(1).epsilon(1e-12));
  // the coarse form: the half x < 1 m; the fine form: the same half, by position
  for (int i = 0; i < c.n; ++i) cs[i] = c.x(0, i) < 1;
  for (int i = 0; i < f.n; ++i) fs[i] = f.x(0, i) < 1;
  REQUIRE(form_overlap(c, cs, f, fs) == Approx(1).epsilon(1e-12));
  // one fine voxel less: intersection and union lose nothing but that voxel
  const long half = f.n / 2;
  int first = 0;
  while (!fs[first]) ++first;
  fs[first] = 0;
  REQUIRE(form_overlap(c, cs, f, fs) == Approx(double(half - 1) / double(half)).epsilon(1e-12));
  // the fine form shifted by one coarse layer (x < 1.25 m): a quarter of the union not shared
  for (int i = 0; i < f.n; ++i) fs[i] = f.x(0, i) < 1.25;
  REQUIRE(form_overlap(c, cs, f, fs) == Approx(0.8).epsilon(1e-12));
  // disjoint forms
  for (int i = 0; i < f.n; ++i) fs[i] = f.x(0, i) > 1;
  REQUIRE(form_overlap(c, cs, f, fs) == 0);
}
