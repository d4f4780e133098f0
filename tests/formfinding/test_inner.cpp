// Form finding: the inner analysis: symmetric part and incremental model.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>

#include "fixtures.hpp"
#include "formfinding/inner.hpp"

using namespace hmps;
using namespace hmps::formfinding;
using namespace hmps::test;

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
    const io::Domain d = write_domain(dj, odd ? "mirror_odd" : "mirror_even");
    const Sites s = make_sites(d, read_settings(d), geometry::voxelize(d), 2.1);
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
  const io::Domain d = write_domain(dj, "mirror_asym");
  const Sites s = make_sites(d, read_settings(d), geometry::voxelize(d), 2.1);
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
    dj["symmetry"] = symmetric ? json{{{"axis", "y"}, {"at", 0.5}}} : json::array();
    const io::Domain d = write_domain(dj, symmetric ? "incr_sym" : "incr");
    const Sites s = make_sites(d, read_settings(d), geometry::voxelize(d), 2.1);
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
    // the same form again (the nonlinearity check after a linear analysis): the model and its
    // solver are the cache's, and the analysis is a fresh one's
    for (const bool linear : {true, false}) {
      CAPTURE(linear);
      InnerOptions o2 = io;
      o2.linear = linear;
      std::vector<Eigen::Matrix3Xd> w3 = w1, w4 = w1;
      const int before = cache.reused_models;
      const InnerResult again = analyse(s, b, d.material, o2, w3, nullptr, &cache);
      const InnerResult new_model = analyse(s, b, d.material, o2, w4, nullptr, nullptr);
      REQUIRE(again.ok);
      REQUIRE(cache.reused_models == before + 1);
      REQUIRE(again.reused_rows == again.solved);
      REQUIRE(again.compliance[0] == new_model.compliance[0]);
      REQUIRE(again.cg == new_model.cg);
      REQUIRE(again.sensitivity == new_model.sensitivity);
      REQUIRE(again.displacement == new_model.displacement);
    }
  }
}

TEST_CASE("the removal energy bounds the re-solved compliance increase of removing a particle",
          "[formfinding]") {
  // by the minimum of the potential energy, taking particle i out raises the compliance by at
  // least twice the energy R_i it removes at fixed displacements (a small hmps verify
  // --sensitivity-study: the full coarse cantilever domain, linear, re-solved without each of a
  // few random movable particles). Under self-weight the particle's weight w_i leaves with it:
  // C' ≥ 2 f'·u − uᵀK'u = C + 2 R_i − 2 w_i·u_i, the sensitivity R_i − w_i·u_i (a steel
  // cantilever 100 times denser, so that its self-weight matters beside the end load)
  const bool self_weight = GENERATE(false, true);
  json dj = cantilever(12, 0.5);
  if (self_weight) {
    dj["load_cases"][0]["self_weight"] = true;
    dj["material"]["density"] = 7850.0 * 100;
  }
  const io::Domain d = write_domain(dj, self_weight ? "removal_weight" : "removal");
  const Sites s = sites_of(d);
  const std::vector<std::uint8_t> solid(s.n, 1);
  InnerOptions io;
  io.linear = true;
  io.tolerance = 1e-10;
  io.stabilisation = read_settings(d).stabilisation;
  std::vector<Eigen::Matrix3Xd> w0(s.loads.size(), Eigen::Matrix3Xd::Zero(3, s.n));
  const InnerResult base = analyse(s, solid, d.material, io, w0);
  REQUIRE(base.ok);
  std::vector<int> cand;
  for (int i = 0; i < s.n; ++i)
    if (!s.frozen[i]) cand.push_back(i);
  std::mt19937 rng(3);
  std::shuffle(cand.begin(), cand.end(), rng);
  int samples = 0;
  double worst = INFINITY, best = 0;
  for (int i : cand) {
    if (samples == 12) break;
    const double R2 = 2 * base.sensitivity[i];
    if (std::abs(R2) < 1e-6 * base.objective) continue;  // nearly unloaded: ratios of round-off
    std::vector<std::uint8_t> t = solid;
    t[i] = 0;
    std::vector<Eigen::Matrix3Xd> wt = w0;
    const InnerResult r = analyse(s, t, d.material, io, wt);
    REQUIRE(r.ok);
    const double delta = r.objective - base.objective;
    CAPTURE(i, delta, R2);
    REQUIRE(delta >= R2 - 1e-9 * base.objective);
    worst = std::min(worst, delta / R2), best = std::max(best, delta / R2);
    ++samples;
  }
  INFO((self_weight ? "self-weight: " : "") << "delta C / 2R in [" << worst << ", " << best << "]");
  REQUIRE(samples == 12);
  // and it is close: in the full domain a removal costs less than twice its removal energy
  // (hmps verify --sensitivity-study: 1.12 to 1.57 on the 32 x 16 x 16 demo domain)
  if (!self_weight) REQUIRE(best < 2);
}

TEST_CASE("the support-release term: the energy a released support gives up, a lower bound",
          "[formfinding]") {
  const io::Domain d = write_domain(cantilever(16, 0.5), "release");
  const Sites s = sites_of(d);
  const std::vector<std::uint8_t> full(s.n, 1);
  InnerOptions io;
  io.linear = true;
  io.tolerance = 1e-10;
  io.stabilisation = 3.5;
  auto run = [&](const Sites& sites, bool release, bool mirror) {
    InnerOptions o = io;
    o.support_release = release;
    o.mirror = mirror;
    std::vector<Eigen::Matrix3Xd> w(1, Eigen::Matrix3Xd::Zero(3, sites.n));
    InnerResult r = analyse(sites, full, d.material, o, w);
    REQUIRE(r.ok);
    return r;
  };
  const InnerResult off = run(s, false, false), on = run(s, true, false);
  const InnerResult on_part = run(s, true, true);
  REQUIRE(on_part.mirrored);
  const Eigen::VectorXd term = on.sensitivity - off.sensitivity;
  const double smax = on.sensitivity.cwiseAbs().maxCoeff();
  int best = -1;
  for (int i = 0; i < s.n; ++i) {
    if (!s.fixed[i]) REQUIRE(std::abs(term[i]) < 1e-12 * smax);
    if (s.fixed[i]) REQUIRE(term[i] >= 0);
    if (s.fixed[i] && (best < 0 || term[i] > term[best])) best = i;
  }
  REQUIRE(term[best] > 1e-3 * smax);
  // the symmetric part's (ω-weighted rows) equals the whole form's off the plane y = 0.5; within
  // re of it the part's diagonal block misses the ghosts' rows (its K_ii is smaller there)
  for (int i = 0; i < s.n; ++i) {
    const double diff = std::abs(on_part.sensitivity[i] - on.sensitivity[i]);
    if (std::abs(s.x(1, i) - 0.5) > s.re)
      REQUIRE(diff < 1e-6 * smax);
    else
      REQUIRE(diff < 0.02 * smax);
  }
  // releasing that support raises the compliance by R (K⁻¹)_ii R ≥ R K_ii⁻¹ R = 2 × the term
  Sites released = s;
  released.fixed[best] = 0;
  const double dc = run(released, false, false).compliance[0] - off.compliance[0];
  INFO("release of the strongest support: ΔC = " << dc << ", 2 × term = " << 2 * term[best]);
  REQUIRE(dc >= 2 * term[best] * (1 - 1e-6));
  REQUIRE(dc < 50 * 2 * term[best]);
}

TEST_CASE("the analysis on a refined lattice is that of the refined particles, gathered",
          "[formfinding]") {
  const io::Domain d = write_domain(cantilever(8, 0.5), "refined_analysis");
  const geometry::ParticleSet ps = geometry::voxelize(d);
  const Sites s = make_refined_sites(d, read_settings(d), ps, 2.1, 2);
  const Sites f = make_sites(d, read_settings(d), refine_particles(ps, 2), 2.1);
  REQUIRE(s.symmetric_loads);
  // a perforated symmetric form
  std::vector<std::uint8_t> solid(s.n, 1);
  for (int i = 0; i < s.n; ++i) {
    const Eigen::Vector3i k = s.ijk[s.mirror_rep[i]];
    if (k[0] % 3 == 1 && k[0] > 1 && k[2] >= 1 && k[2] <= 2 && k[1] <= 1) solid[i] = 0;
  }
  std::vector<std::uint8_t> fsolid(f.n);
  for (int k = 0; k < f.n; ++k) fsolid[k] = solid[k / 8];
  for (const bool mirror : {true, false}) {
    CAPTURE(mirror);
    InnerOptions io;
    io.tolerance = 1e-10;
    io.stabilisation = 3.5;
    io.mirror = mirror;
    std::vector<Eigen::Matrix3Xd> ws(1, Eigen::Matrix3Xd::Zero(3, s.n));
    std::vector<Eigen::Matrix3Xd> wf(1, Eigen::Matrix3Xd::Zero(3, f.n));
    const InnerResult rs = analyse(s, solid, d.material, io, ws);
    const InnerResult rf = analyse(f, fsolid, d.material, io, wf);
    REQUIRE(rs.ok);
    REQUIRE(rf.ok);
    REQUIRE(rs.mirrored == mirror);
    REQUIRE(rs.particles == std::count(solid.begin(), solid.end(), 1));
    REQUIRE(rs.solved == rf.solved);
    REQUIRE(rs.compliance[0] == Approx(rf.compliance[0]).epsilon(1e-8));
    const double smax = rf.sensitivity.cwiseAbs().maxCoeff();
    for (int i = 0; i < s.n; ++i) {
      const double sum = rf.sensitivity.segment(8 * i, 8).sum();
      REQUIRE(std::abs(rs.sensitivity[i] - sum) < 1e-6 * smax);
      if (!solid[i]) continue;
      REQUIRE(rs.von_mises[i] == Approx(rf.von_mises.segment(8 * i, 8).maxCoeff()).epsilon(1e-6));
      const Eigen::Vector3d mean = rf.displacement.middleCols(8 * i, 8).rowwise().mean();
      REQUIRE((rs.displacement.col(i) - mean).norm() < 1e-6 * rf.displacement.norm() / 10);
      REQUIRE((ws[0].col(i) - mean).norm() < 1e-6 * rf.displacement.norm() / 10);
    }
  }
}

TEST_CASE("the refined lattice's warm start reproduces a linear displacement field",
          "[formfinding]") {
  const io::Domain d = write_domain(cantilever(8, 0.5), "refined_warm");
  const Sites s = make_refined_sites(d, read_settings(d), geometry::voxelize(d), 2.1, 2);
  std::vector<std::uint8_t> solid(s.n, 1), valid(s.n, 1);
  for (int i = 0; i < s.n; ++i) {
    if (s.ijk[i][0] == 3 && s.ijk[i][2] == 2) solid[i] = 0;  // a slot
    if (s.ijk[i][0] == 5 && s.ijk[i][1] == 1) valid[i] = 0;  // sites new to the form
  }
  Eigen::Matrix3d G;
  G << 1, 2, -1, 0.5, -3, 2, 4, 1, 0.25;
  const Eigen::Vector3d b(0.1, -0.2, 0.3);
  Eigen::Matrix3Xd u(3, s.n);
  for (int i = 0; i < s.n; ++i) u.col(i) = G * s.x.col(i) + b;
  Eigen::Matrix3Xd stale = u;
  for (int i = 0; i < s.n; ++i)
    if (!valid[i] || !solid[i]) stale.col(i).setConstant(1e3);  // values that must not be read
  const Eigen::Matrix3Xd fu = refine_displacement(s, solid, stale, &valid);
  long exact = 0, checked = 0;
  for (int k = 0; k < s.fine->n; ++k) {
    const int i = k / 8;
    if (!solid[i]) {
      REQUIRE(fu.col(k).isZero());
      continue;
    }
    if (!valid[i]) continue;  // a mean of neighbours: exact only for symmetric neighbourhoods
    ++checked;
    const Eigen::Vector3d want = G * s.fine->x.col(k) + b;
    // every valid site with a valid solid face neighbour along each axis gets the exact value
    bool all_axes = true;
    for (int a = 0; a < 3; ++a) {
      const int lo = s.face[i][2 * a], hi = s.face[i][2 * a + 1];
      all_axes =
          all_axes && ((lo >= 0 && solid[lo] && valid[lo]) || (hi >= 0 && solid[hi] && valid[hi]));
    }
    if (all_axes) {
      REQUIRE((fu.col(k) - want).norm() < 1e-12 * want.norm() + 1e-12);
      ++exact;
    }
  }
  REQUIRE(exact > checked * 9 / 10);
}

TEST_CASE("refining the analysis of a two-particle member converges its bending compliance",
          "[formfinding]") {
  // a cantilever 16 x 2 x 2 design particles (0.8 x 0.1 x 0.1 m) clamped on its first layer,
  // an end load on its last: analysed at 2, 4 and 8 particles across
  const double l0 = 0.05;
  json dj = {
      {"name", "thin_member"},
      {"units", "m"},
      {"l0", l0},
      {"material", {{"E", 210e9}, {"poisson", 0.3}, {"density", 7850}}},
      {"bodies", {{{"name", "beam"}, {"box", {{"min", {0, 0, 0}}, {"max", {0.8, 0.1, 0.1}}}}}}},
      {"supports",
       {{{"region", {{"box", {{"min", {0, 0, 0}}, {"max", {l0, 0.1, 0.1}}}}}},
         {"fix", {"x", "y", "z"}}}}},
      {"load_cases",
       {{{"name", "end"},
         {"loads",
          {{{"region", {{"box", {{"min", {0.8 - l0, 0, 0}}, {"max", {0.8, 0.1, 0.1}}}}}},
            {"force", {0, 0, -1e3}}}}}}}},
      {"form_finding", json::object()}};
  const io::Domain d = write_domain(dj, "thin_member");
  const geometry::ParticleSet ps = geometry::voxelize(d);
  std::vector<double> c;
  for (const int r : {1, 2, 4}) {
    const Sites s = make_refined_sites(d, read_settings(d), ps, 2.1, r);
    InnerOptions io;
    io.linear = true;
    io.tolerance = 1e-9;
    io.stabilisation = 3.5;
    std::vector<Eigen::Matrix3Xd> w(1, Eigen::Matrix3Xd::Zero(3, s.n));
    const InnerResult res = analyse(s, std::vector<std::uint8_t>(s.n, 1), d.material, io, w);
    REQUIRE(res.ok);
    c.push_back(res.compliance[0]);
  }
  // Timoshenko of the free span (0.75 m from the clamped layer, the load over the last layer)
  const double E = 210e9, G = E / 2.6, A = 0.01, I = 0.1 * std::pow(0.1, 3) / 12, P = 1e3;
  const double L = 0.725;  // from the clamped layer's face to the load's centre
  const double timoshenko = P * P * (L * L * L / (3 * E * I) + L / (5.0 / 6 * G * A));
  // measured: −16.4 / −7.1 / −2.5 % (the design lattice alone is the member's error)
  INFO("C at 2 / 4 / 8 across: " << c[0] << " " << c[1] << " " << c[2] << " J; Timoshenko "
                                 << timoshenko);
  for (int k = 1; k < 3; ++k)
    REQUIRE(std::abs(c[k] / timoshenko - 1) < 0.5 * std::abs(c[k - 1] / timoshenko - 1));
  REQUIRE(std::abs(c[2] / timoshenko - 1) < 0.035);
}
