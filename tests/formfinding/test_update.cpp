// Form finding: the BESO update and the cleanup rules.
#include <catch2/catch.hpp>
#include <random>

#include "fixtures.hpp"
#include "formfinding/update.hpp"

using namespace hmps;
using namespace hmps::formfinding;
using namespace hmps::test;

TEST_CASE("the BESO update meets the target and caps additions", "[formfinding]") {
  // without mirror orbits (the random sensitivities below are not symmetric)
  json dj = cantilever(16, 0.5);
  dj["symmetry"] = json::array();
  const io::Domain d = write_domain(dj, "update");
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

TEST_CASE("cleanup removes sheets, strands and islands but keeps supports analysable",
          "[formfinding]") {
  const io::Domain d = write_domain(cantilever(16, 0.5, {{"freeze_supports", true}}), "cleanup");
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

TEST_CASE("the cleanup of a random form leaves no ill-conditioned moment matrix", "[formfinding]") {
  // random solid sets peel in many sweeps, of which all but the first evaluate only the sites
  // near the last sweep's removals: every remaining site must pass the test evaluated afresh
  json dj = cantilever(16, 0.5);
  dj["symmetry"] = json::array();
  const io::Domain d = write_domain(dj, "cleanup_random");
  const Sites s = sites_of(d);
  for (unsigned seed : {1u, 2u, 3u}) {
    CAPTURE(seed);
    std::mt19937 rng(seed);
    std::bernoulli_distribution keep(0.55);
    std::vector<std::uint8_t> solid(s.n, 0), pinned = s.frozen;
    for (int i = 0; i < s.n; ++i) solid[i] = s.frozen[i] || keep(rng);
    CleanupOptions co;
    const CleanupCounts cc = cleanup(s, co, pinned, solid);
    REQUIRE(cc.singular > 0);
    for (int i = 0; i < s.n; ++i)
      if (solid[i] && !pinned[i]) REQUIRE(moment_ratio(s, solid, i) >= co.min_moment_ratio);
  }
}

TEST_CASE("supports are attachment zones: supported design sites may go, the form stays attached",
          "[formfinding]") {
  const io::Domain d = write_domain(cantilever(16, 0.5), "attach");
  const Sites s = sites_of(d);
  long supported = 0, frozen_supported = 0, loaded_frozen = 0;
  for (int i = 0; i < s.n; ++i) {
    supported += s.fixed[i] != 0;
    frozen_supported += s.fixed[i] != 0 && s.frozen[i];
    loaded_frozen += s.loads[0].col(i).norm() > 0 && s.frozen[i];
  }
  REQUIRE(supported == 8 * 8);
  REQUIRE(frozen_supported == 0);  // attachment zone: none frozen
  REQUIRE(loaded_frozen == 8);     // the loaded edge stays
  // a sensitivity that prefers the lower half of the wall and a 2 × 2 beam below: the update
  // removes supported sites of the upper half, the cleanup keeps what still touches the wall
  Eigen::VectorXd alpha(s.n);
  for (int i = 0; i < s.n; ++i) {
    const Eigen::Vector3i k = s.ijk[i];
    alpha[i] = (k[2] <= 1 && (k[1] <= 1 || k[1] >= 6)) ? 2.0 : (k[0] == 0 && k[2] <= 3 ? 1.0 : 0.0);
  }
  std::vector<std::uint8_t> solid(s.n, 1), pinned = s.frozen;
  UpdateOptions uo;
  uo.target_design = 2 * 2 * 2 * 16 + 2 * 8;
  beso_update(s, alpha, uo, pinned, solid);
  long wall = 0;
  for (int i = 0; i < s.n; ++i) wall += s.fixed[i] != 0 && solid[i];
  REQUIRE(wall > 0);
  REQUIRE(wall < 64);  // part of the support zone went
  CleanupOptions co;
  const CleanupCounts cc = cleanup(s, co, pinned, solid);
  REQUIRE(cc.problem.empty());
  REQUIRE(connected(s, solid));
  for (int i = 0; i < s.n; ++i)
    if (s.frozen[i]) REQUIRE(solid[i]);
  // removing every supported site leaves the loaded edge unattached: the cleanup says so
  std::vector<std::uint8_t> bare = solid;
  for (int i = 0; i < s.n; ++i)
    if (s.fixed[i]) bare[i] = 0;
  std::vector<std::uint8_t> pin = s.frozen;
  REQUIRE_FALSE(cleanup(s, co, pin, bare).problem.empty());
}

TEST_CASE("a cut that leaves a frozen site unattached is undone along the shortest path",
          "[formfinding]") {
  const io::Domain d = write_domain(cantilever(16, 0.5), "reconnect");
  const Sites s = sites_of(d);
  // the wall, two 2 × 2 beams along x (mirror images about y = 0.5) to the loaded edge
  auto beam = [&](int i) {
    const Eigen::Vector3i k = s.ijk[i];
    return (k[1] <= 1 || k[1] >= 6) && k[2] <= 1;
  };
  std::vector<std::uint8_t> previous(s.n, 0);
  for (int i = 0; i < s.n; ++i)
    if (s.frozen[i] || s.ijk[i][0] == 0 || beam(i)) previous[i] = 1;
  std::vector<std::uint8_t> pin0 = s.frozen, whole = previous;
  CleanupOptions co;
  REQUIRE(cleanup(s, co, pin0, whole).problem.empty());
  // an update that takes two slices out of both beams
  std::vector<std::uint8_t> solid = whole;
  for (int i = 0; i < s.n; ++i)
    if (beam(i) && (s.ijk[i][0] == 7 || s.ijk[i][0] == 8)) solid[i] = 0;
  std::vector<std::uint8_t> cut = solid, pin1 = pin0, pin2 = pin0;
  REQUIRE_FALSE(cleanup(s, co, pin1, cut).problem.empty());  // without the analysed form
  const CleanupCounts cc = cleanup(s, co, pin2, solid, &whole);
  REQUIRE(cc.problem.empty());
  REQUIRE(cc.reconnected >= 2 * 2 * 2 * 2);  // both slices of both beams
  REQUIRE(connected(s, solid));
  for (int i = 0; i < s.n; ++i) {
    REQUIRE(solid[i] == solid[s.orbit[i]]);  // symmetric
    if (solid[i]) REQUIRE(whole[i]);         // only sites of the analysed form came back
  }
}

TEST_CASE("a refill tops a cleaned form up with the best sites that the cleanup keeps",
          "[formfinding]") {
  const io::Domain d = write_domain(cantilever(16, 0.5), "refill");
  const Sites s = sites_of(d);  // 16 × 8 × 8, l0 = 0.125 m
  std::vector<std::uint8_t> pinned = s.frozen, solid(s.n, 0), refused(s.n, 0);
  Eigen::VectorXd alpha = Eigen::VectorXd::Zero(s.n);
  long layer = 0;
  for (int i = 0; i < s.n; ++i) {
    const int k = s.ijk[i].z();
    solid[i] = k < 4 || s.frozen[i];    // the lower half, attached to the wall
    if (k == 7) alpha[i] = 10;          // the best: the top layer, detached from the form
    if (k == 4) alpha[i] = 1, ++layer;  // the next best: the layer on the form
  }
  const long before = solid_design(s, solid);
  CleanupOptions co;
  CleanupCounts cc;
  const long offered = refill(s, alpha, before + layer, co, pinned, solid, refused, nullptr, cc);
  // the detached layer was offered, taken by the cleanup and refused; the attached one stays
  REQUIRE(solid_design(s, solid) == before + layer);
  REQUIRE(offered == 2 * layer);
  REQUIRE(cc.islands + cc.singular == layer);
  for (int i = 0; i < s.n; ++i) {
    if (s.ijk[i].z() == 7) REQUIRE((!solid[i] && refused[i]));
    if (s.ijk[i].z() == 4) REQUIRE(solid[i]);
  }
  REQUIRE(connected(s, solid));
  // at the target already: nothing offered
  CleanupCounts none;
  REQUIRE(refill(s, alpha, before + layer, co, pinned, solid, refused, nullptr, none) == 0);
}
