// Form finding: the BESO update and cleanup rules, and coarse runs of the whole loop.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>

#include "formfinding/formfind.hpp"
#include "formfinding/inner.hpp"
#include "formfinding/report.hpp"
#include "formfinding/sites.hpp"
#include "formfinding/update.hpp"
#include "geometry/voxelize.hpp"

using namespace hmps;
using namespace hmps::formfinding;
using nlohmann::json;
namespace fs = std::filesystem;

namespace {

fs::path temp_dir() {
  static const fs::path dir = [] {
    fs::path p = fs::temp_directory_path() / ("hmps-ff-test-" + std::to_string(::getpid()));
    fs::create_directories(p);
    return p;
  }();
  return dir;
}

// the 2 : 1 : 1 cantilever domain with n × n/2 × n/2 sites, clamped at x = 0, a line load
// along the bottom edge of the free end
json cantilever(int n, double vf, json extra = json::object()) {
  const double l0 = 2.0 / n;
  json ff = {{"target_volume_fraction", vf}, {"max_iterations", 120}};
  for (auto& [k, v] : extra.items()) ff[k] = v;
  return {{"name", "cantilever_" + std::to_string(n)},
          {"units", "m"},
          {"l0", l0},
          {"material", {{"E", 210e9}, {"poisson", 0.3}, {"density", 7850}}},
          {"bodies", {{{"name", "domain"}, {"box", {{"min", {0, 0, 0}}, {"max", {2, 1, 1}}}}}}},
          {"supports",
           {{{"name", "wall"},
             {"region", {{"box", {{"min", {0, 0, 0}}, {"max", {l0, 1, 1}}}}}},
             {"fix", {"x", "y", "z"}}}}},
          {"load_cases",
           {{{"name", "edge"},
             {"loads",
              {{{"region", {{"box", {{"min", {2 - l0, 0, 0}}, {"max", {2, 1, l0}}}}}},
                {"force", {0, 0, -1e6}}}}}}}},
          {"form_finding", ff}};
}

geometry::Domain write_domain(const json& d, const std::string& name) {
  const fs::path f = temp_dir() / (name + ".json");
  std::ofstream(f) << d.dump(2);
  return geometry::load_domain(f);
}

// every solid site is face-connected to a supported one
bool connected(const Sites& s, const std::vector<std::uint8_t>& solid) {
  std::vector<std::uint8_t> seen(s.n, 0);
  std::vector<int> q;
  for (int i = 0; i < s.n; ++i)
    if (solid[i] && s.fixed[i]) seen[i] = 1, q.push_back(i);
  for (size_t k = 0; k < q.size(); ++k)
    for (int j : s.face[q[k]])
      if (j >= 0 && solid[j] && !seen[j]) seen[j] = 1, q.push_back(j);
  for (int i = 0; i < s.n; ++i)
    if (solid[i] && !seen[i]) return false;
  return true;
}

Sites sites_of(const geometry::Domain& d) {
  return make_sites(d, geometry::voxelize(d), 2.1, d.form_finding.filter_radius);
}

}  // namespace

TEST_CASE("the BESO update meets the target and caps additions", "[formfinding]") {
  const geometry::Domain d = write_domain(cantilever(16, 0.5), "update");
  const Sites s = sites_of(d);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> uni(0, 1);
  Eigen::VectorXd alpha(s.n);
  for (int i = 0; i < s.n; ++i) alpha[i] = uni(rng);
  std::vector<std::uint8_t> solid(s.n, 1), pinned = s.frozen;
  // removal only (all solid): exactly the target, the lowest-ranked movable sites go
  UpdateOptions uo;
  uo.target_design = 700;
  uo.max_addition_ratio = 0.01;
  UpdateCounts uc = beso_update(s, alpha, uo, pinned, solid);
  REQUIRE(solid_design(s, solid) == 700);
  REQUIRE(uc.added == 0);
  REQUIRE(uc.removed == s.design_sites - 700);
  double worst_kept = 1, best_gone = 0;
  for (int i = 0; i < s.n; ++i) {
    if (pinned[i]) continue;
    if (solid[i])
      worst_kept = std::min(worst_kept, alpha[i]);
    else
      best_gone = std::max(best_gone, alpha[i]);
  }
  REQUIRE(best_gone < worst_kept);
  // new random sensitivities: additions are capped at 1 % of the design sites
  for (int i = 0; i < s.n; ++i) alpha[i] = uni(rng);
  uc = beso_update(s, alpha, uo, pinned, solid);
  REQUIRE(uc.added <= static_cast<long>(0.01 * double(s.design_sites)));
  REQUIRE(uc.added > 0);
  REQUIRE(solid_design(s, solid) == 700);
  for (int i = 0; i < s.n; ++i)
    if (pinned[i]) REQUIRE(solid[i]);
}

TEST_CASE("the filter preserves constants and symmetrize makes mirror images equal",
          "[formfinding]") {
  json dj = cantilever(16, 0.5);
  dj["symmetry"] = {{{"axis", "y"}, {"at", 0.5}}};
  const geometry::Domain d = write_domain(dj, "filter");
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

TEST_CASE("cleanup removes sheets, strands and islands but keeps supports analysable",
          "[formfinding]") {
  const geometry::Domain d = write_domain(cantilever(16, 0.5), "cleanup");
  const Sites s = sites_of(d);
  std::vector<std::uint8_t> solid(s.n, 0), pinned = s.frozen;
  int island = -1;
  for (int i = 0; i < s.n; ++i) {
    const Eigen::Vector3i k = s.ijk[i];
    if (s.frozen[i]) solid[i] = 1;                          // the wall and the loaded edge
    if (k[0] == 1 && k[2] >= 2) solid[i] = 1;               // a one-particle sheet on the wall
    if (k[0] >= 2 && k[1] <= 1 && k[2] <= 1) solid[i] = 1;  // a 2 × 2 beam to the loaded edge
    if ((k.array() >= Eigen::Array3i(8, 5, 5)).all() &&
        (k.array() <= Eigen::Array3i(9, 6, 6)).all())
      solid[i] = 1, island = i;  // a free-floating 2 × 2 × 2 cube
  }
  CleanupOptions co;
  const CleanupCounts cc = cleanup(s, co, pinned, solid);
  REQUIRE(cc.problem.empty());
  REQUIRE(solid[island] == 0);
  REQUIRE(cc.islands >= 1);
  REQUIRE(connected(s, solid));
  // every solid site has a well-conditioned moment matrix; the 2 × 2 beam survives
  for (int i = 0; i < s.n; ++i)
    if (solid[i]) REQUIRE(moment_ratio(s, solid, i) >= co.min_moment_ratio);
  for (int i = 0; i < s.n; ++i) {
    const Eigen::Vector3i k = s.ijk[i];
    if (k[0] >= 2 && k[1] <= 1 && k[2] <= 1) REQUIRE(solid[i]);
  }
}

TEST_CASE("a coarse cantilever meets its volume, stays connected and re-analyses",
          "[formfinding]") {
  const geometry::Domain d = write_domain(cantilever(16, 0.5), "coarse");
  FormFindOptions o;
  o.out_dir = temp_dir() / "coarse";
  const FormFindResult r = form_find(d, o);
  REQUIRE(r.status == Status::converged);
  const Sites& s = *r.sites;
  // the cleanup after the last update may take a few sites more than the target
  REQUIRE(std::abs(r.history.back().volume_fraction - 0.5) <= 0.005);
  REQUIRE(connected(s, r.solid));
  REQUIRE(r.final_objective > r.solid_objective);  // less material is less stiff
  const ReportResult rep = write_report(d, r, o.out_dir);
  INFO(rep.message);
  REQUIRE(rep.ok);
  REQUIRE(rep.summary["mesh"]["closed"].get<bool>());
  REQUIRE(rep.summary["mesh"]["shells"].get<long>() == 1);
  REQUIRE(fs::exists(o.out_dir / "form.stl"));
  // the nonlinear re-analysis of the written analysis JSON agrees with the optimiser's value
  const double rel = rep.summary["reanalysis"][0]["relative_difference"].get<double>();
  INFO("re-analysis / optimiser - 1 = " << rel);
  REQUIRE(std::abs(rel) < 1e-3);
}

TEST_CASE("the form beats uniform thinning of the same mass", "[formfinding]") {
  // 32 × 16 × 16 sites (measured 0.86 with the default stabilisation, 0.89 with the seed model);
  // at 16 × 8 × 8 the members are one or two particles thick and the form is not stiffer than
  // uniform thinning (1.07, seed model 1.24)
  const geometry::Domain d = write_domain(cantilever(32, 0.5), "baseline");
  FormFindOptions o;
  const FormFindResult r = form_find(d, o);
  REQUIRE(r.status == Status::converged);
  INFO("form / full domain " << r.final_objective / r.solid_objective
                             << ", form / uniform thinning "
                             << r.final_objective / r.baseline_objective);
  REQUIRE(r.final_objective < 0.95 * r.baseline_objective);
}

TEST_CASE("symmetry planes give exactly symmetric forms, even under an asymmetric load",
          "[formfinding]") {
  json dj = cantilever(16, 0.5);
  dj["symmetry"] = {{{"axis", "y"}, {"at", 0.5}}};
  // the load on one half of the edge only
  dj["load_cases"][0]["loads"][0]["region"]["box"]["max"][1] = 0.5;
  const geometry::Domain d = write_domain(dj, "symmetric");
  const FormFindResult r = form_find(d, FormFindOptions{});
  REQUIRE(r.status == Status::converged);
  const Sites& s = *r.sites;
  for (int i = 0; i < s.n; ++i) REQUIRE(r.solid[i] == r.solid[s.orbit[i]]);
}

TEST_CASE("a resumed run reaches the same result as an uninterrupted one", "[formfinding]") {
  const geometry::Domain d = write_domain(cantilever(16, 0.5, {{"analysis", "auto"}}), "resume");
  FormFindOptions whole;
  whole.out_dir = temp_dir() / "whole";
  const FormFindResult a = form_find(d, whole);
  FormFindOptions part = whole;
  part.out_dir = temp_dir() / "part";
  part.stop_after = 7;
  const FormFindResult first = form_find(d, part);
  REQUIRE(first.status == Status::interrupted);
  REQUIRE(first.history.size() == 7);
  part.stop_after = 0;
  part.resume = true;
  const FormFindResult b = form_find(d, part);
  REQUIRE(b.status == a.status);
  REQUIRE(b.solid == a.solid);
  REQUIRE(b.history.size() == a.history.size());
  for (size_t k = 0; k < a.history.size(); ++k)
    REQUIRE(b.history[k].objective == a.history[k].objective);
}

TEST_CASE("the buckling pass reports λ1 every interval and steers the form under avoid",
          "[formfinding]") {
  const geometry::Domain rep =
      write_domain(cantilever(16, 0.5, {{"buckling", "report"}, {"buckling_interval", 4}}), "b1");
  const FormFindResult a = form_find(rep, FormFindOptions{});
  REQUIRE(a.status == Status::converged);
  for (const IterationRecord& h : a.history)
    REQUIRE((h.iteration % 4 == 0 ? h.buckling_factor > 0 : h.buckling_factor == -1));
  // less material buckles at a lower load
  REQUIRE(a.final_buckling_factor > 0);
  REQUIRE(a.final_buckling_factor < a.history.front().buckling_factor);
  // report leaves the form as without the pass; avoid changes it
  const FormFindResult plain =
      form_find(write_domain(cantilever(16, 0.5), "b0"), FormFindOptions{});
  REQUIRE(plain.solid == a.solid);
  const FormFindResult b = form_find(
      write_domain(cantilever(16, 0.5, {{"buckling", "avoid"}, {"buckling_interval", 4}}), "b2"),
      FormFindOptions{});
  REQUIRE(b.status == Status::converged);
  REQUIRE(b.solid != a.solid);
}

TEST_CASE("self-weight loads every particle with rho g l0^3 and freezes none of them",
          "[formfinding]") {
  json plain = cantilever(8, 0.5), heavy = cantilever(8, 0.5);
  heavy["load_cases"][0]["self_weight"] = true;
  const geometry::Domain dp = write_domain(plain, "sw_plain"), dh = write_domain(heavy, "sw_heavy");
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
  const Sites sp = make_sites(dp, pp, 2.1, dp.form_finding.filter_radius);
  const Sites sh = make_sites(dh, ph, 2.1, dh.form_finding.filter_radius);
  REQUIRE(sp.frozen == sh.frozen);
  REQUIRE(std::count(sh.frozen.begin(), sh.frozen.end(), 1) < sh.n / 4);
}

TEST_CASE("the stationary stop needs five updates that the cleanup undid on an unchanged form",
          "[formfinding]") {
  // records as the loop writes them: removed, added, cleaned (net), analysed particles
  auto record = [](long removed, long added, long cleaned, long particles) {
    hmps::formfinding::IterationRecord r;
    r.removed = removed, r.added = added, r.cleaned = cleaned, r.particles = particles;
    return r;
  };
  std::vector<hmps::formfinding::IterationRecord> h = {record(40, 3, 0, 1200)};
  for (int k = 0; k < 5; ++k) h.push_back(record(0, 12, 12, 1000));
  REQUIRE(hmps::formfinding::is_stationary(h, 1000));
  REQUIRE_FALSE(hmps::formfinding::is_stationary(h, 1001));  // this form differs
  // any of the last five with a removal, a net change, or another particle count: not stationary
  for (int k = 1; k <= 5; ++k) {
    auto a = h, b = h, c = h;
    a[k].removed = 1;
    b[k].cleaned = 11;
    c[k].particles = 999;
    REQUIRE_FALSE(hmps::formfinding::is_stationary(a, 1000));
    REQUIRE_FALSE(hmps::formfinding::is_stationary(b, 1000));
    REQUIRE_FALSE(hmps::formfinding::is_stationary(c, 1000));
  }
  // fewer than five updates
  REQUIRE_FALSE(hmps::formfinding::is_stationary({h.begin() + 2, h.end()}, 1000));
  // the record before the last five does not matter
  h[0] = record(0, 0, 0, 5);
  REQUIRE(hmps::formfinding::is_stationary(h, 1000));
}

TEST_CASE("the inner analysis of the symmetric part equals the whole form's", "[formfinding]") {
  // planes between site layers (8 sites across) and through one (7 sites across)
  for (const bool odd : {false, true}) {
    CAPTURE(odd);
    json dj = cantilever(16, 0.5);
    if (odd) {
      dj["bodies"][0]["box"]["max"][1] = 0.875;
      dj["supports"][0]["region"]["box"]["max"][1] = 0.875;
      dj["load_cases"][0]["loads"][0]["region"]["box"]["max"][1] = 0.875;
    }
    dj["symmetry"] = {{{"axis", "y"}, {"at", odd ? 0.4375 : 0.5}}};
    const geometry::Domain d = write_domain(dj, odd ? "mirror_odd" : "mirror_even");
    const Sites s = make_sites(d, geometry::voxelize(d), 2.1, 3 * d.l0);
    REQUIRE(s.symmetric_loads);
    // the full domain and a perforated symmetric form (every third x layer thinned)
    std::vector<std::uint8_t> holes(s.n, 1), full(s.n, 1);
    for (int i = 0; i < s.n; ++i) {
      const Eigen::Vector3i k = s.ijk[s.mirror_rep[i]];  // symmetric by construction
      if (k[0] % 3 == 1 && k[0] > 1 && k[2] >= 2 && k[2] <= 5 && k[1] <= 1) holes[i] = 0;
    }
    for (int i = 0; i < s.n; ++i) REQUIRE(holes[i] == holes[s.mirror_rep[i]]);
    for (const auto* solid : {&full, &holes}) {
      for (const bool linear : {true, false}) {
        InnerOptions io;
        io.linear = linear;
        io.tolerance = 1e-10;
        io.stabilisation = 3.5;
        std::vector<Eigen::Matrix3Xd> w1(1, Eigen::Matrix3Xd::Zero(3, s.n)), w2 = w1;
        io.mirror = true;
        const InnerResult part = analyse(s, *solid, d.material, io, w1);
        io.mirror = false;
        const InnerResult whole = analyse(s, *solid, d.material, io, w2);
        REQUIRE(part.ok);
        REQUIRE(whole.ok);
        REQUIRE(part.mirrored);
        REQUIRE_FALSE(whole.mirrored);
        REQUIRE(part.solved < 0.6 * whole.solved);
        REQUIRE(part.particles == whole.particles);
        REQUIRE(part.compliance[0] == Approx(whole.compliance[0]).epsilon(1e-8));
        const double smax = whole.sensitivity.cwiseAbs().maxCoeff();
        REQUIRE((part.sensitivity - whole.sensitivity).cwiseAbs().maxCoeff() < 1e-6 * smax);
        const double umax = whole.displacement.cwiseAbs().maxCoeff();
        REQUIRE((part.displacement - whole.displacement).cwiseAbs().maxCoeff() < 1e-6 * umax);
      }
    }
  }
  // an asymmetric load: the whole form is solved
  json dj = cantilever(16, 0.5);
  dj["symmetry"] = {{{"axis", "y"}, {"at", 0.5}}};
  dj["load_cases"][0]["loads"][0]["region"]["box"]["max"][1] = 0.5;
  const geometry::Domain d = write_domain(dj, "mirror_asym");
  const Sites s = make_sites(d, geometry::voxelize(d), 2.1, 3 * d.l0);
  REQUIRE_FALSE(s.symmetric_loads);
  std::vector<Eigen::Matrix3Xd> w(1, Eigen::Matrix3Xd::Zero(3, s.n));
  const InnerResult r = analyse(s, std::vector<std::uint8_t>(s.n, 1), d.material, {}, w);
  REQUIRE(r.ok);
  REQUIRE_FALSE(r.mirrored);
}

TEST_CASE("the incremental model update gives the same analysis as a fresh build",
          "[formfinding]") {
  for (const bool symmetric : {false, true}) {
    CAPTURE(symmetric);
    json dj = cantilever(16, 0.5);
    if (symmetric) dj["symmetry"] = {{{"axis", "y"}, {"at", 0.5}}};
    const geometry::Domain d = write_domain(dj, symmetric ? "incr_sym" : "incr");
    const Sites s = make_sites(d, geometry::voxelize(d), 2.1, 3 * d.l0);
    InnerOptions io;
    io.stabilisation = 3.5;
    std::vector<Eigen::Matrix3Xd> w(1, Eigen::Matrix3Xd::Zero(3, s.n));
    InnerCache cache;
    std::vector<std::uint8_t> a(s.n, 1);
    REQUIRE(analyse(s, a, d.material, io, w, nullptr, &cache).ok);
    REQUIRE(cache.valid);
    // a second form: a symmetric pocket removed from the top surface
    std::vector<std::uint8_t> b = a;
    for (int i = 0; i < s.n; ++i) {
      const Eigen::Vector3i k = s.ijk[s.mirror_rep[i]];
      if (k[0] >= 6 && k[0] <= 8 && k[2] >= 6 && k[1] <= 2) b[i] = 0;
    }
    std::vector<Eigen::Matrix3Xd> w1 = w, w2 = w;
    const InnerResult inc = analyse(s, b, d.material, io, w1, nullptr, &cache);
    const InnerResult fresh = analyse(s, b, d.material, io, w2, nullptr, nullptr);
    REQUIRE(inc.ok);
    REQUIRE(fresh.ok);
    REQUIRE(inc.mirrored == symmetric);
    // most rows are kept, those near the pocket are rebuilt, and the analyses are identical
    INFO("reused " << inc.reused_rows << " of " << inc.solved);
    REQUIRE(inc.reused_rows > inc.solved / 2);
    REQUIRE(inc.reused_rows < inc.solved);
    REQUIRE(fresh.reused_rows == 0);
    REQUIRE(inc.compliance[0] == fresh.compliance[0]);
    REQUIRE(inc.cg == fresh.cg);
    REQUIRE(inc.sensitivity == fresh.sensitivity);
    REQUIRE(inc.displacement == fresh.displacement);
    // the same form again: every row is kept
    std::vector<Eigen::Matrix3Xd> w3 = w;
    const InnerResult again = analyse(s, b, d.material, io, w3, nullptr, &cache);
    REQUIRE(again.reused_rows == again.solved);
  }
}
