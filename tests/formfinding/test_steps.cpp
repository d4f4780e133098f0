// Form finding: the rules of the loop steps: stop decision, volume schedule.
#include <catch2/catch.hpp>
#include <cmath>

#include "fixtures.hpp"
#include "formfinding/steps.hpp"

using namespace hmps;
using namespace hmps::formfinding;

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

namespace {

IterationRecord analysed(int k, double objective, long particles = 1000) {
  IterationRecord r;
  r.iteration = k, r.objective = objective, r.particles = particles;
  r.removed = 30, r.added = 2;  // still moving: not stationary
  return r;
}

}  // namespace

TEST_CASE("the objective change compares the last five objectives with the five before",
          "[formfinding][quick]") {
  std::vector<IterationRecord> h;
  for (int k = 0; k < 8; ++k) h.push_back(analysed(k, 1.0));
  REQUIRE(std::isinf(objective_change(h, 1.0)));  // nine in all
  h.push_back(analysed(8, 1.0));
  REQUIRE(objective_change(h, 1.0) == 0);
  // the last five sum to 5 + 0.5, the five before to 5
  REQUIRE(objective_change(h, 1.5) == Approx(0.5 / 5.5).epsilon(1e-15));
  h[3].objective = 2;  // the earlier five include it
  REQUIRE(objective_change(h, 1.0) == Approx(1.0 / 5.0).epsilon(1e-15));
}

TEST_CASE("the stop decision: converged at the volume, stationary short of it, the limit last",
          "[formfinding][quick]") {
  StopRule rule;
  rule.target_final = 500, rule.volume_slack = 5, rule.tolerance = 1e-3, rule.max_iterations = 40;
  std::vector<IterationRecord> steady;
  for (int k = 0; k < 12; ++k) steady.push_back(analysed(k, 2.0));
  // steady objective at the volume (within the slack on either side): converged
  for (long design : {495L, 500L, 505L}) {
    const StopDecision d = decide_stop(rule, steady, analysed(12, 2.0), design);
    REQUIRE(d.stop);
    REQUIRE(d.status == Status::converged);
    REQUIRE(d.change == 0);
  }
  // outside the slack, or the objective still moving, or too few iterations: go on
  REQUIRE_FALSE(decide_stop(rule, steady, analysed(12, 2.0), 506).stop);
  REQUIRE_FALSE(decide_stop(rule, steady, analysed(12, 2.1), 500).stop);
  REQUIRE_FALSE(
      decide_stop(rule, {steady.begin(), steady.begin() + 5}, analysed(5, 2.0), 500).stop);
  // stationary: five updates undone by the cleanup on an unchanged form, short of the volume
  std::vector<IterationRecord> stuck = steady;
  for (size_t k = stuck.size() - 5; k < stuck.size(); ++k)
    stuck[k].removed = 0, stuck[k].added = 7, stuck[k].cleaned = 7;
  const StopDecision st = decide_stop(rule, stuck, analysed(12, 2.0), 800);
  REQUIRE(st.stop);
  REQUIRE(st.status == Status::stationary);
  // ... but not while its objective still changes
  REQUIRE_FALSE(decide_stop(rule, stuck, analysed(12, 2.5), 800).stop);
  // the iteration limit, whatever the objective does; convergence takes precedence
  const StopDecision limit = decide_stop(rule, steady, analysed(40, 2.5), 800);
  REQUIRE(limit.stop);
  REQUIRE(limit.status == Status::max_iterations);
  REQUIRE(decide_stop(rule, steady, analysed(40, 2.0), 500).status == Status::converged);
  REQUIRE_FALSE(decide_stop(rule, steady, analysed(39, 2.5), 800).stop);
}

TEST_CASE("the volume schedule shrinks by the evolution rate down to the target, and grows to it",
          "[formfinding][quick]") {
  // above the target: V (1 - ER), rounded, never below the target
  REQUIRE(next_volume_target(1000, 500, 0.02) == 980);
  REQUIRE(next_volume_target(510, 500, 0.02) == 500);
  REQUIRE(next_volume_target(500, 500, 0.02) == 500);
  // below it (the cleanup took more): V (1 + ER), never above the target
  REQUIRE(next_volume_target(400, 500, 0.02) == 408);
  REQUIRE(next_volume_target(495, 500, 0.02) == 500);
  // the sequence from the full design reaches the target in ceil(log(V*/V0) / log(1 - ER)) steps
  long v = 10000;
  int steps = 0;
  while (v != 3000) v = next_volume_target(v, 3000, 0.05), ++steps;
  REQUIRE(steps == static_cast<int>(std::ceil(std::log(0.3) / std::log(0.95))));
}

TEST_CASE("supports_hold: the supported particles left must hold every rigid-body motion",
          "[formfinding]") {
  const io::Domain d = test::write_domain(test::cantilever(16, 0.5), "hold");
  const Sites s = test::sites_of(d);
  std::vector<std::uint8_t> solid(s.n, 1);
  REQUIRE(supports_hold(s, solid));
  // of the clamped wall only one line of particles along y: the rotation about it is free
  for (int i = 0; i < s.n; ++i)
    if (s.fixed[i] && s.ijk[i][2] != 3) solid[i] = 0;
  REQUIRE_FALSE(supports_hold(s, solid));
  // two lines (z = 3 and z = 4) hold it again
  for (int i = 0; i < s.n; ++i)
    if (s.fixed[i] && s.ijk[i][2] == 4) solid[i] = 1;
  REQUIRE(supports_hold(s, solid));
}
