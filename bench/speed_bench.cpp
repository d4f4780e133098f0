// `hmps bench speed`: the speed goal of the form-finding issue. The 2 × 1 × 1 cantilever domain
// (cases/domains/cantilever_2x1x1.json) run to convergence at 32 × 16 × 16, 64 × 32 × 32 and,
// with --full, 128 × 64 × 64 particles, the wall time split into inner solves, model builds
// (neighbour lists and moment matrices), BESO updates and output; and the 64 × 32 × 32 run again
// with nonlinear inner analyses throughout.
#include <omp.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>

#include "bench/bench.hpp"
#include "bench/child.hpp"
#include "formfinding/formfind.hpp"
#include "formfinding/settings.hpp"
#include "io/domain_format.hpp"
#include "io/json.hpp"
#include "io/output.hpp"

namespace hmps::bench {

namespace {

namespace fs = std::filesystem;
using namespace hmps::formfinding;
using Clock = std::chrono::steady_clock;

struct Run {
  int nx = 64;             // particles along x (the domain is 2 m long)
  bool nonlinear = false;  // analysis "nonlinear" instead of "auto"
  bool symmetric = false;  // a symmetry plane y = 0.5 m: only the symmetric half is solved
  bool unchecked = false;  // decision_tolerance 0: each update from the inner_tolerance solution
};

// the domain JSON at nx particles along x: l0 = 2 / nx, the support slab, the load strip and
// the filter radius (3 l0) scaled with the spacing, so that every grid has the same set-up
nlohmann::json domain_at(const nlohmann::json& base, const Run& r) {
  nlohmann::json d = base;
  const double l0 = 2.0 / r.nx;
  d["l0"] = l0;
  d["name"] = "cantilever_" + std::to_string(r.nx) + (r.nonlinear ? "_nonlinear" : "") +
              (r.symmetric ? "_symmetric" : "") + (r.unchecked ? "_unchecked" : "");
  if (r.symmetric) d["symmetry"] = {{{"axis", "y"}, {"at", 0.5}}};
  d["supports"][0]["region"]["box"]["max"][0] = l0;
  auto& load = d["load_cases"][0]["loads"][0]["region"]["box"];
  load["min"][0] = 2.0 - l0;
  load["max"][2] = l0;
  d["form_finding"]["filter_radius"] = 3 * l0;
  if (r.nonlinear) d["form_finding"]["analysis"] = "nonlinear";
  if (r.unchecked) d["form_finding"]["decision_tolerance"] = 0;
  return d;
}

}  // namespace

int run_speed(const BenchOptions& a) {
  std::vector<Run> runs = {
      {32, false}, {64, false}, {64, false, true}, {64, true}, {64, false, false, true}};
  if (a.full) runs.push_back({128, false}), runs.push_back({128, false, true});
  const fs::path out = a.out_dir.empty() ? "results/bench/speed" : a.out_dir;
  fs::create_directories(out);
  nlohmann::json base;
  {
    std::ifstream in(fs::path(HMPS_CASES_DIR) / "domains" / "cantilever_2x1x1.json");
    in >> base;
  }
  const int threads = omp_get_max_threads();
  std::ostringstream md;
  md << "Form finding of the 2 × 1 × 1 cantilever domain (cases/domains/cantilever_2x1x1.json: "
        "clamped at x = 0, line load along the bottom edge of the free end, target volume "
        "fraction 0.12, filter radius 3 l0) to convergence, "
     << threads
     << " threads. Wall: the whole form_find call (voxelisation, every iteration, the "
        "uniform-thinning baseline); split: inner solves (multigrid set-up included) / model "
        "builds (neighbour lists, moment matrices) / BESO updates (filter, cleanup) / output "
        "(frames, history, checkpoint); the updates' re-solves (the update check, "
        "form_finding.decision_tolerance) count as solves, and the unchecked row runs without "
        "them. Solved: the particles of the last inner model (with the "
        "symmetry plane y = 0.5 m: the symmetric half, with mirror images). Peak RSS: the run's "
        "own (each in a child process), outputs included; bytes / site: over the full lattice's "
        "sites.\n\n"
        "| grid | particles (full) | solved | inner analysis | iterations | status | wall [s] | s "
        "/ iteration | solves / builds / updates / output [s] | CG iterations (per solve) | peak "
        "RSS [MB] | bytes / site | C / C solid | C / C thinning |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  nlohmann::json rows = nlohmann::json::array();
  int failures = 0;
  for (const Run& run : runs) {
    const nlohmann::json dj = domain_at(base, run);
    const std::string name = dj["name"];
    const fs::path file = out / (name + ".json");
    io::write_file_atomic(file, io::json_text(dj, 1) + "\n");
    std::fprintf(stderr, "bench speed: %s\n", name.c_str());
    // each run in a child process of its own, so that its peak RSS is its own
    const ChildRun c = run_in_child([&] {
      FormFindOptions o;
      o.out_dir = out / name;
      o.progress = true;
      const io::Domain d = io::load_domain(file);
      if (fs::exists(o.out_dir)) fs::remove_all(o.out_dir);
      const FormFindResult r = form_find(d, read_settings(d), o);
      if (r.status == Status::failed || r.history.empty()) throw std::runtime_error(r.message);
      const RunTotals t = run_totals(r.history);
      const long iterations = static_cast<long>(r.history.size());
      return nlohmann::json{{"grid", run.nx},
                            {"nonlinear", run.nonlinear},
                            {"symmetric", run.symmetric},
                            {"unchecked", run.unchecked},
                            {"particles_solved", r.solved_particles},
                            {"particles_full", r.history.front().particles},
                            {"iterations", iterations},
                            {"status", status_name(r.status)},
                            {"wall_s", r.wall_s},
                            {"solve_s", t.solve_s},
                            {"build_s", t.build_s},
                            {"update_s", t.update_s},
                            {"io_s", t.io_s},
                            {"cg_iterations", t.cg},
                            {"solves", t.solves},
                            {"compliance_over_solid", r.final_objective / r.solid_objective},
                            {"compliance_over_thinning", r.final_objective / r.baseline_objective}};
    });
    if (!c.error.empty()) {
      std::fprintf(stderr, "bench speed: %s: %s\n", name.c_str(), c.error.c_str());
      ++failures;
      continue;
    }
    nlohmann::json row = c.out;
    const long sites = row["particles_full"], iterations = row["iterations"];
    const double bytes = 1024.0 * double(c.peak_rss_kb), wall = row["wall_s"];
    row["peak_rss_kb"] = c.peak_rss_kb;
    row["bytes_per_site"] = bytes / double(sites);
    const std::string status = row["status"];
    const long cg = row["cg_iterations"], solves = row["solves"];
    char line[512];
    std::snprintf(
        line, sizeof line,
        "| %d × %d × %d | %ld | %ld | %s | %ld | %s | %.1f | %.2f | %.1f / %.1f / %.1f "
        "/ %.1f | %ld (%.0f) | %.0f | %.0f | %.4f | %.4f |\n",
        run.nx, run.nx / 2, run.nx / 2, sites, row["particles_solved"].get<long>(),
        run.nonlinear   ? "nonlinear"
        : run.symmetric ? "auto, symmetric half"
        : run.unchecked ? "auto, updates unchecked"
                        : "auto (linear, checked)",
        iterations, status.c_str(), wall, wall / double(iterations), row["solve_s"].get<double>(),
        row["build_s"].get<double>(), row["update_s"].get<double>(), row["io_s"].get<double>(), cg,
        double(cg) / double(solves), bytes / 1e6, bytes / double(sites),
        row["compliance_over_solid"].get<double>(), row["compliance_over_thinning"].get<double>());
    md << line;
    rows.push_back(row);
  }
  std::printf("%s", md.str().c_str());
  io::write_file_atomic(out / "speed.md", md.str());
  write_rows(a.json_file, rows);
  return failures == 0 ? 0 : 1;
}

}  // namespace hmps::bench
