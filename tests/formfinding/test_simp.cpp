// Form finding: the SIMP reference optimiser — its sensitivity by finite differences, the volume
// constraint, a symmetric thresholded form, and a falling objective.
#include <catch2/catch.hpp>
#include <cmath>

#include "fixtures.hpp"
#include "formfinding/inner.hpp"
#include "formfinding/simp.hpp"
#include "formfinding/update.hpp"

using namespace hmps;
using namespace hmps::formfinding;
using namespace hmps::test;

TEST_CASE("the compliance's derivative by a site's stiffness factor is −2 V ψ⁰", "[formfinding]") {
  // the seed model (c = 0), where the strain energy is the whole energy: C(s) = fᵀK(s)⁻¹f,
  // ∂C/∂s_k = −uᵀ(∂K/∂s_k)u = −2 V ψ⁰_k; a load small enough that ψ⁰ (St. Venant–Kirchhoff, with
  // the Green strain's quadratic term) equals the small-strain energy to 1e-6
  json dj = cantilever(8, 0.5);
  dj["load_cases"][0]["loads"][0]["force"] = {0, 0, -1e3};
  const io::Domain d = write_domain(dj, "simp_fd");
  const Sites s = make_sites(d, read_settings(d), geometry::voxelize(d), 2.1);
  const std::vector<std::uint8_t> all(s.n, 1);
  InnerOptions io;
  io.linear = true;
  io.tolerance = 1e-11;
  io.stabilisation = 0;
  io.removal_energy = false;
  io.site_scale.resize(s.n);
  for (int i = 0; i < s.n; ++i) io.site_scale[i] = 0.3 + 0.6 * std::abs(std::sin(1.7 * i));
  auto objective = [&](const InnerOptions& o, InnerResult* out = nullptr) {
    std::vector<Eigen::Matrix3Xd> warm(1, Eigen::Matrix3Xd::Zero(3, s.n));
    InnerResult r = analyse(s, all, d.material, o, warm);
    REQUIRE(r.ok);
    if (out) *out = r;
    return r.objective;
  };
  InnerResult base;
  objective(io, &base);
  for (int k : {5, s.n / 2, s.n - 3}) {
    CAPTURE(k);
    const double h = 1e-4 * io.site_scale[k];
    InnerOptions up = io, down = io;
    up.site_scale[k] += h;
    down.site_scale[k] -= h;
    const double fd = (objective(up) - objective(down)) / (2 * h);
    REQUIRE(fd == Approx(-2 * base.sensitivity[k]).epsilon(1e-4));
  }
}

TEST_CASE("the SIMP reference meets its volume, thresholds symmetrically and lowers the objective",
          "[formfinding]") {
  const io::Domain d = write_domain(cantilever(16, 0.3), "simp_run");
  const Settings st = read_settings(d);
  const Sites s = make_sites(d, st, geometry::voxelize(d), 2.1);
  REQUIRE(s.planes.size() == 1);
  SimpOptions o;
  o.max_iterations = 25;
  const SimpResult r = simp_reference(s, st, d.material, o);
  INFO(r.message);
  REQUIRE(r.ok);
  REQUIRE(r.iterations >= 2);
  REQUIRE(r.history.back() < 0.7 * r.history.front());
  // the filtered design meets the volume fraction of the design sites
  double v = 0;
  for (int i = 0; i < s.n; ++i) v += s.role[i] == 0 ? r.density[i] : 0.0;
  REQUIRE(v / s.design_sites == Approx(0.3).epsilon(1e-3));
  for (int i = 0; i < s.n; ++i) {
    REQUIRE(r.density[i] >= 0);
    REQUIRE(r.density[i] <= 1 + 1e-12);
  }
  // the thresholded form: the target's count to within an orbit (two sites), symmetric to the
  // site
  const long design = solid_design(s, r.solid);
  REQUIRE(std::abs(design - std::lround(0.3 * s.design_sites)) <= 2);
  for (int i = 0; i < s.n; ++i) REQUIRE(r.solid[i] == r.solid[s.mirror_rep[i]]);
  REQUIRE(std::isfinite(r.thresholded_objective));
  REQUIRE(r.thresholded_objective > 0);
}
