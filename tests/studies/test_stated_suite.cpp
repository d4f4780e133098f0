// `hmps verify --suite` (studies/stated_suite.cpp): its cases are scripts/stated_suite.py's, and
// its stored FE reference (cases/reference/stated_suite_fe.json) agrees with hmps as measured.
#include <catch2/catch.hpp>
#include <cmath>

#include "analysis/analysis.hpp"
#include "io/json.hpp"
#include "studies/studies.hpp"

using namespace hmps;

namespace {

double suite_compliance(const char* name, int across, bool quadratic, long* particles = nullptr) {
  const analysis::PreparedCase pc = analysis::prepare_case(
      io::parse_case(studies::stated_suite_case(name, across, quadratic), "suite"));
  const analysis::AnalysisResult r = analysis::run_analysis(pc, analysis::RunOptions{});
  REQUIRE(r.solve.stop == solver::Stop::converged);
  if (particles) *particles = pc.cm.model.n - pc.cm.clamp_points;
  return r.compliance;
}

}  // namespace

TEST_CASE("the suite's cases are the stated-suite script's", "[input]") {
  // `hmps analyze` on scripts/stated_suite.py's deep beam at 5 across (quadratic fit, face
  // clamp), 2026-12-16: 1,000 particles, C = 0.001787502512522339 J
  long n = 0;
  const double c = suite_compliance("deep_beam", 5, true, &n);
  REQUIRE(n == 1000);
  REQUIRE(c == Approx(0.001787502512522339).epsilon(1e-9));
  REQUIRE_THROWS(studies::stated_suite_case("no_such_case", 5, false));
}

TEST_CASE("the stored FE of the stated suite: the deep and slender beams at 5 across",
          "[physics]") {
  const nlohmann::json ref =
      io::read_json_file(HMPS_CASES_DIR "/reference/stated_suite_fe.json").at("compliance_J");
  // measured against the same FE (docs/results.md "The suite as stated"): deep beam +0.16 %
  // (quadratic) and -0.80 % (linear), slender beam -0.22 % and -6.85 %
  const double deep = ref.at("deep_beam").at("20").get<double>();
  const double slender = ref.at("slender_beam").at("20").get<double>();
  CHECK(std::abs(suite_compliance("deep_beam", 5, true) / deep - 1) < 0.005);
  CHECK(std::abs(suite_compliance("deep_beam", 5, false) / deep - 1) < 0.012);
  CHECK(std::abs(suite_compliance("slender_beam", 5, true) / slender - 1) < 0.005);
  const double e = suite_compliance("slender_beam", 5, false) / slender - 1;
  CHECK((e < -0.06 && e > -0.08));  // the default model's known over-stiffness in bending
}
