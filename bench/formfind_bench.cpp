// `hmps bench formfind`: the bundled design domains run to their final forms, with the case
// table of the form-finding issue (volume, compliance against the full domain and against
// uniform thinning, iterations, wall time and its split) and pictures of the forms.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/bench.hpp"
#include "formfinding/formfind.hpp"
#include "formfinding/report.hpp"
#include "formfinding/settings.hpp"
#include "io/domain_format.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "io/picture.hpp"
#include "studies/fe_reference.hpp"

namespace hmps::bench {

namespace {

namespace fs = std::filesystem;
using namespace hmps::formfinding;

// the final form's particles seen along `axis`, coloured by the depth along it [m]
void write_form_picture(const FormFindResult& r, double l0, int axis, const fs::path& file) {
  const Eigen::Matrix3Xd& p = r.particles;
  Eigen::VectorXd depth = p.row(axis).transpose();
  io::PictureOptions po;
  po.view_axis = axis;
  po.width = 900;
  io::write_file_atomic(file, io::encode_png(io::particle_picture(p, depth, l0, po)));
}

}  // namespace

int run_formfind(const BenchOptions& a) {
  // (domain file, spacing override [m] (0: the file's), whole form solved?): the demo domain
  // again at half the spacing (64 particles along x; the same filter radius, support slab and
  // load strip in metres, which hold whole layers at both spacings), for mesh independence;
  // the canopy (two symmetry planes, symmetric loads) again with the whole form solved, for the
  // saving of solving only its symmetric part (the bridge has a pin and a roller and a
  // one-sided load case: its form is kept symmetric, but the whole is solved)
  struct Entry {
    std::string stem;
    double spacing = 0;
    bool whole = false;
  };
  std::vector<Entry> runs = {{"cantilever_2x1x1_demo", 0},
                             {"cantilever_2x1x1_demo", 2.0 / 64},
                             {"bridge", 0},
                             {"canopy", 0},
                             {"canopy", 0, true},
                             {"arch_stl", 0}};
  if (a.full) runs.push_back({"cantilever_2x1x1", 0});
  const fs::path out = a.out_dir.empty() ? "results/bench/formfind" : a.out_dir;
  fs::create_directories(out);
  const int threads = omp_get_max_threads();
  const bool fe = studies::fe_available();
  if (!fe)
    std::fprintf(stderr,
                 "bench formfind: CalculiX (ccx) not found: the column hmps C / FE C is "
                 "skipped (apt-get install calculix-ccx)\n");
  std::ostringstream md;
  md << "Form finding of the bundled domains (`cases/domains/`), " << threads
     << " threads. C: the weighted end compliance; solid: the full design domain; thinning: the "
        "design domain with E scaled by the final volume fraction (same mass); re-analysis: the "
        "written form_<case>.json through `hmps analyze`'s solver. Wall time split into inner "
        "solves, model builds (neighbour lists, multigrid), BESO updates and output. Solved: the "
        "particles of the last inner model (the symmetric part, with mirror images, where the "
        "domain and its loads are symmetric; _whole: the whole form, for comparison). hmps C / FE "
        "C: "
        "against continuum FE of the form's own voxels with hmps's placement of supports and "
        "loads (CalculiX C3D8I, the model error; `hmps bench quality` has the stated problem).\n\n"
        "| domain | particles (full) | solved | iterations | status | volume fraction (target) "
        "| C / C solid | C / C thinning | re-analysis \\|ΔC\\| / C | hmps C / FE C | CG iterations "
        "| "
        "wall [s] | "
        "solves / builds / updates / output [s] | STL |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  nlohmann::json rows = nlohmann::json::array();
  int failures = 0;
  for (const Entry& run : runs) {
    const std::string& stem = run.stem;
    const double spacing = run.spacing;
    const fs::path file = fs::path(HMPS_CASES_DIR) / "domains" / (stem + ".json");
    char tag[64] = "";
    if (spacing > 0) std::snprintf(tag, sizeof tag, "_l0_%.4g", spacing);
    const std::string name = stem + tag + (run.whole ? "_whole" : "");
    std::fprintf(stderr, "bench formfind: %s\n", name.c_str());
    io::Domain d;
    FormFindResult r;
    ReportResult rep;
    FormFindOptions o;
    o.out_dir = out / name;
    o.mirror = !run.whole;
    try {
      d = io::load_domain(file);
      if (spacing > 0) {
        d.l0 = spacing;
        d.name = name;
      }
      if (fs::exists(o.out_dir)) fs::remove_all(o.out_dir);
      r = form_find(d, read_settings(d), o);
      rep = write_report(d, r, o.out_dir);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "bench formfind: %s: %s\n", name.c_str(), e.what());
      ++failures;
      continue;
    }
    const RunTotals t = run_totals(r.history);
    const IterationRecord& last = r.history.back();
    // the largest |re-analysed / optimiser's compliance − 1| over the load cases
    double reanalysis = NAN;
    if (rep.summary.contains("reanalysis"))
      for (const auto& row : rep.summary["reanalysis"])
        if (row.contains("relative_difference")) {
          const double dlt = std::abs(row["relative_difference"].get<double>());
          reanalysis = std::isnan(reanalysis) ? dlt : std::max(reanalysis, dlt);
        }
    double model_error = NAN;  // hmps C / FE C of the same voxels, hmps's placement
    if (fe && r.status != Status::failed) {
      studies::FeOptions fo;
      fo.threads = threads;
      const studies::FeResult fr = studies::form_fe_objective(d, *r.sites, r.solid, fo);
      if (fr.ok)
        model_error = r.final_objective / fr.compliance;
      else
        std::fprintf(stderr, "bench formfind: %s: FE: %s\n", name.c_str(), fr.message.c_str());
    }
    char line[512];
    std::snprintf(line, sizeof line,
                  "| %s | %ld | %ld | %zu | %s | %.4f (%.2f) | %.4f | %.4f | %.1e | %.4f | %ld | "
                  "%.1f | "
                  "%.1f / %.1f / %.1f / %.1f | %s |\n",
                  name.c_str(), r.history.front().particles, r.solved_particles,
                  r.history.size() - 1, status_name(r.status), last.volume_fraction,
                  r.settings.target_volume_fraction, r.final_objective / r.solid_objective,
                  r.final_objective / r.baseline_objective, reanalysis, model_error, t.cg, r.wall_s,
                  t.solve_s, t.build_s, t.update_s, t.io_s,
                  rep.ok ? "closed, checked" : rep.message.c_str());
    md << line;
    rows.push_back({{"domain", name},
                    {"particles_full", r.history.front().particles},
                    {"particles_solved", r.solved_particles},
                    {"symmetric_part_only", r.mirrored},
                    {"iterations", r.history.size() - 1},
                    {"status", status_name(r.status)},
                    {"volume_fraction", last.volume_fraction},
                    {"target_volume_fraction", r.settings.target_volume_fraction},
                    {"compliance_over_solid", r.final_objective / r.solid_objective},
                    {"compliance_over_thinning", r.final_objective / r.baseline_objective},
                    {"reanalysis_relative_difference", reanalysis},
                    {"hmps_over_fe", std::isfinite(model_error) ? nlohmann::json(model_error)
                                                                : nlohmann::json(nullptr)},
                    {"cg_iterations", t.cg},
                    {"wall_s", r.wall_s},
                    {"solve_s", t.solve_s},
                    {"build_s", t.build_s},
                    {"update_s", t.update_s},
                    {"io_s", t.io_s},
                    {"stl_ok", rep.ok}});
    if (!rep.ok || r.status == Status::failed) ++failures;
    // pictures: side (along y) and plan (along z) views of the final form
    for (int axis : {1, 2})
      write_form_picture(r, d.l0, axis, out / (name + (axis == 1 ? "_side.png" : "_plan.png")));
  }
  std::printf("%s", md.str().c_str());
  io::write_file_atomic(out / "formfind.md", md.str());
  write_rows(a.json_file, rows);
  return failures == 0 ? 0 : 1;
}

}  // namespace hmps::bench
