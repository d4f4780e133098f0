// Form finding: whole runs of the loop on coarse cantilevers.
#include <catch2/catch.hpp>
#include <fstream>

#include "fixtures.hpp"
#include "formfinding/formfind.hpp"
#include "formfinding/report.hpp"

using namespace hmps;
using namespace hmps::formfinding;
using namespace hmps::test;

TEST_CASE("a coarse cantilever meets its volume, stays connected and re-analyses",
          "[formfinding]") {
  // the linear inner model, the quadratic fit (whose re-analysis must use it too), and a filter
  // radius below 2 l0 (the analysis refined twice: the re-analysis must be refined too)
  const int mode = GENERATE(0, 1, 2);
  const bool quadratic = mode == 1, refined = mode == 2;
  CAPTURE(mode);
  auto j = cantilever(16, 0.5);
  if (quadratic) j["form_finding"]["fit"] = "quadratic";
  if (refined) j["form_finding"]["filter_radius"] = 0.1875;  // 1.5 l0
  const std::string name[] = {"coarse", "coarse_quadratic", "coarse_refined"};
  const io::Domain d = write_domain(j, name[mode]);
  FormFindOptions o;
  o.out_dir = temp_dir() / name[mode];
  const FormFindResult r = form_find(d, read_settings(d), o);
  REQUIRE(r.status == Status::converged);
  const Sites& s = *r.sites;
  REQUIRE(s.refinement == (refined ? 2 : 1));
  REQUIRE(bool(s.fine) == refined);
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
  // the form file keeps the design's voxels and states the refinement; the exports are per
  // form particle
  const json form = json::parse(std::ifstream(o.out_dir / "form_edge.json"));
  REQUIRE(form["lattice"]["l0"].get<double>() == Approx(s.l0));
  REQUIRE(form["lattice"]["refinement"].get<int>() == s.refinement);
  REQUIRE(rep.summary["inner_model"]["refinement"].get<int>() == s.refinement);
  std::ifstream csv(o.out_dir / "particles.csv");
  std::string line;
  long rows = -1;  // the header
  while (std::getline(csv, line)) ++rows;
  REQUIRE(rows == r.particles.cols());
}

TEST_CASE("the form beats uniform thinning of the same mass", "[formfinding][slow]") {
  // 32 × 16 × 16 sites (measured 0.86 with the default stabilisation, 0.89 with the seed model);
  // at 16 × 8 × 8 the members are one or two particles thick and the form is not stiffer than
  // uniform thinning (1.07, seed model 1.24)
  const io::Domain d = write_domain(cantilever(32, 0.5), "baseline");
  FormFindOptions o;
  const FormFindResult r = form_find(d, read_settings(d), o);
  REQUIRE(r.status == Status::converged);
  INFO("form / full domain " << r.final_objective / r.solid_objective
                             << ", form / uniform thinning "
                             << r.final_objective / r.baseline_objective);
  REQUIRE(r.final_objective < 0.95 * r.baseline_objective);
}

TEST_CASE("symmetry planes give exactly symmetric forms, even under an asymmetric load",
          "[formfinding][slow]") {
  json dj = cantilever(16, 0.5);
  dj["symmetry"] = {{{"axis", "y"}, {"at", 0.5}}};
  // the load on one half of the edge only
  dj["load_cases"][0]["loads"][0]["region"]["box"]["max"][1] = 0.5;
  const io::Domain d = write_domain(dj, "symmetric");
  const FormFindResult r = form_find(d, read_settings(d), FormFindOptions{});
  REQUIRE(r.status == Status::converged);
  const Sites& s = *r.sites;
  for (int i = 0; i < s.n; ++i) REQUIRE(r.solid[i] == r.solid[s.orbit[i]]);
}

TEST_CASE("a resumed run reaches the same result as an uninterrupted one", "[formfinding]") {
  const io::Domain d = write_domain(cantilever(16, 0.5, {{"analysis", "auto"}}), "resume");
  FormFindOptions whole;
  whole.out_dir = temp_dir() / "whole";
  const FormFindResult a = form_find(d, read_settings(d), whole);
  FormFindOptions part = whole;
  part.out_dir = temp_dir() / "part";
  part.stop_after = 7;
  const FormFindResult first = form_find(d, read_settings(d), part);
  REQUIRE(first.status == Status::interrupted);
  REQUIRE(first.history.size() == 7);
  part.stop_after = 0;
  part.resume = true;
  const FormFindResult b = form_find(d, read_settings(d), part);
  REQUIRE(b.status == a.status);
  REQUIRE(b.solid == a.solid);
  REQUIRE(b.history.size() == a.history.size());
  for (size_t k = 0; k < a.history.size(); ++k)
    REQUIRE(b.history[k].objective == a.history[k].objective);
}

TEST_CASE("with the update check, the form does not depend on the inner solve's tolerance",
          "[formfinding]") {
  auto run = [](double tolerance, double check) {
    const io::Domain d = write_domain(
        cantilever(16, 0.5, {{"inner_tolerance", tolerance}, {"decision_tolerance", check}}),
        "check");
    return form_find(d, read_settings(d), FormFindOptions{});
  };
  // the premise: unchecked, solutions to 1e-3 and to 1e-4 lead to different forms (BESO's
  // discrete updates amplify the solve error; if a solver change ever makes them agree, this
  // test needs a domain where they do not)
  REQUIRE(run(1e-3, 0).solid != run(1e-4, 0).solid);
  const FormFindResult a = run(1e-3, 1e-8), b = run(1e-4, 1e-8);
  REQUIRE(a.status == Status::converged);
  REQUIRE(a.solid == b.solid);
  REQUIRE(a.history.size() == b.history.size());
  long rechecks = 0;
  for (size_t k = 0; k < a.history.size(); ++k) {
    CAPTURE(k);
    REQUIRE(a.history[k].removed == b.history[k].removed);
    REQUIRE(a.history[k].added == b.history[k].added);
    // the objectives of solutions to 1e-3 or tighter (the compliance's error is first order in
    // the solution's)
    REQUIRE(a.history[k].objective == Approx(b.history[k].objective).epsilon(1e-3));
    // every update was checked at least once (the last iteration makes none)
    if (k + 1 < a.history.size()) REQUIRE(a.history[k].rechecks >= 1);
    rechecks += a.history[k].rechecks;
  }
  // from 1e-3 the check needed more than one decade somewhere
  REQUIRE(rechecks > static_cast<long>(a.history.size()) - 1);
}

TEST_CASE("the buckling pass reports λ1 every interval and steers the form under avoid",
          "[formfinding][slow]") {
  const io::Domain rep =
      write_domain(cantilever(16, 0.5, {{"buckling", "report"}, {"buckling_interval", 4}}), "b1");
  const FormFindResult a = form_find(rep, read_settings(rep), FormFindOptions{});
  REQUIRE(a.status == Status::converged);
  for (const IterationRecord& h : a.history)
    REQUIRE((h.iteration % 4 == 0 ? h.buckling_factor > 0 : h.buckling_factor == -1));
  // less material buckles at a lower load
  REQUIRE(a.final_buckling_factor > 0);
  REQUIRE(a.final_buckling_factor < a.history.front().buckling_factor);
  // report leaves the form as without the pass; avoid changes it
  const io::Domain plain_domain = write_domain(cantilever(16, 0.5), "b0");
  const FormFindResult plain =
      form_find(plain_domain, read_settings(plain_domain), FormFindOptions{});
  REQUIRE(plain.solid == a.solid);
  const io::Domain avoid =
      write_domain(cantilever(16, 0.5, {{"buckling", "avoid"}, {"buckling_interval", 4}}), "b2");
  const FormFindResult b = form_find(avoid, read_settings(avoid), FormFindOptions{});
  REQUIRE(b.status == Status::converged);
  REQUIRE(b.solid != a.solid);
}

TEST_CASE("uniform thinning keeps the non-design parts and thins the design material only",
          "[formfinding]") {
  // a top slab of non-design material: every site's stiffness lies between r and 1 times its
  // own (r the design volume fraction), so C_full < C_thin < C_full / r under a point load in
  // linear analysis; thinning everything by the particle-count ratio would make the slab
  // softer and lighter than in the form
  json dj = cantilever(16, 0.5, {{"analysis", "linear"}, {"max_iterations", 6}});
  const double l0 = dj["l0"];
  dj["bodies"].push_back({{"name", "slab"},
                          {"role", "non-design"},
                          {"box", {{"min", {0, 0, 1 - 2 * l0}}, {"max", {2, 1, 1}}}}});
  const io::Domain d = write_domain(dj, "thin_slab");
  const FormFindResult r = form_find(d, read_settings(d), FormFindOptions{});
  const double vf = r.history.back().volume_fraction;
  INFO("design volume fraction " << vf << ", thinning / full "
                                 << r.baseline_objective / r.solid_objective);
  REQUIRE(vf < 0.95);
  REQUIRE(r.baseline_objective > 1.001 * r.solid_objective);
  REQUIRE(r.baseline_objective < 0.999 * r.solid_objective / vf);
}

TEST_CASE("uniform thinning spreads the same mass: E and the self-weight scale together",
          "[formfinding]") {
  // linear analysis: a load P gives C_thin = C_full / r, a self-weight W (∝ r) gives
  // C_thin = r C_full, for the mass ratio r = particles / sites
  for (const bool self_weight : {false, true}) {
    json dj = cantilever(16, 0.5, {{"analysis", "linear"}, {"max_iterations", 6}});
    if (self_weight)
      dj["load_cases"] = {
          {{"name", "own_weight"}, {"self_weight", true}, {"loads", json::array()}}};
    const io::Domain d = write_domain(dj, self_weight ? "thin_weight" : "thin_point");
    const FormFindResult r = form_find(d, read_settings(d), FormFindOptions{});
    const double ratio = double(r.particles.cols()) / double(r.sites->n);
    INFO((self_weight ? "self-weight" : "point load")
         << ": mass ratio " << ratio << ", thinning / full "
         << r.baseline_objective / r.solid_objective);
    REQUIRE(ratio < 0.95);
    const double expected = self_weight ? ratio : 1 / ratio;
    REQUIRE(r.baseline_objective / r.solid_objective == Approx(expected).epsilon(1e-3));
  }
}

TEST_CASE("the MBB beam's forms keep a multigrid hierarchy that converges", "[formfinding]") {
  // 60 × 10 × 10 sites, mirrored about y = 0.25 m: the coarse levels have sites on the plane
  // and are semi-coarsened; before the coarse bonds there followed their mirror's rule, the
  // cycle was not symmetric and iteration 16's solve ran into the CG cap and failed
  const double l0 = 0.05;
  auto box = [](std::vector<double> lo, std::vector<double> hi) {
    return json{{"box", {{"min", lo}, {"max", hi}}}};
  };
  const json dj = {
      {"name", "mbb_coarse"},
      {"units", "m"},
      {"l0", l0},
      {"material", {{"E", 210e9}, {"poisson", 0.3}, {"density", 7850}}},
      {"bodies", {{{"name", "beam"}, {"box", {{"min", {0, 0, 0}}, {"max", {3, 0.5, 0.5}}}}}}},
      {"supports",
       {{{"name", "pin"}, {"region", box({0, 0, 0}, {l0, 0.5, l0})}, {"fix", {"x", "y", "z"}}},
        {{"name", "roller"}, {"region", box({3 - l0, 0, 0}, {3, 0.5, l0})}, {"fix", {"z"}}}}},
      {"load_cases",
       {{{"name", "midspan"},
         {"loads",
          {{{"region", box({1.5 - l0, 0, 0.5 - l0}, {1.5 + l0, 0.5, 0.5})},
            {"force", {0, 0, -1e6}}}}}}}},
      {"form_finding", {{"target_volume_fraction", 0.12}, {"filter_radius", 3 * l0}}}};
  const io::Domain d = write_domain(dj, "mbb_coarse");
  FormFindOptions o;
  o.stop_after = 30;
  const FormFindResult r = form_find(d, read_settings(d), o);
  INFO(r.message);
  REQUIRE(r.status == Status::interrupted);
  REQUIRE(r.history.size() == 30);
  REQUIRE(r.history.back().volume_fraction < 0.6);
  for (const IterationRecord& h : r.history) {
    CAPTURE(h.iteration);
    REQUIRE(h.cg <= 40 * h.newton);  // multigrid: 10–30 per solve here, block Jacobi ~400
  }
}
