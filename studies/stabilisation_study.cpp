// `hmps verify --stabilisation-study`: the cantilevers of table 3 against the coefficient c of
// the non-affine penalty, against a continuum reference extrapolated from the seed model.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analysis/analysis.hpp"
#include "io/output.hpp"
#include "studies/studies.hpp"

namespace hmps::studies {

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

namespace {

struct Run {
  double w = NAN;         // |tip deflection| [m]
  long cg = 0;            // CG iterations
  double wall_s = 0;      // [s]
  double alpha_max = 0;   // undamped stability limit of α
  long relax_steps = -1;  // dynamic relaxation steps (only where measured)
};

Run run_case(const std::string& file, double c, bool relaxation, int threads,
             solver::Fit fit = solver::Fit::linear) {
  // the case with the model under study (every run of it)
  auto load = [&] {
    AnalysisCase a = load_case(file);
    a.stabilisation = c;
    a.fit = fit;
    return a;
  };
  AnalysisCase spec = load();
  spec.solver.strategy = Strategy::newton;
  spec.solver.tolerance = 1e-8;
  RunOptions ro;
  ro.threads = threads;
  const PreparedCase pc = prepare_case(spec);
  const AnalysisResult r = run_analysis(pc, ro);
  Run out;
  if (r.solve.stop == Stop::converged) out.w = std::abs(r.probes[0]);
  out.cg = r.cg_iterations;
  out.wall_s = r.wall_s;
  // the stable time step of the same model without viscosity
  AnalysisCase dyn = load();
  dyn.solver.nu = 0.0;
  out.alpha_max = prepare_case(dyn).alpha_max;
  if (relaxation) {
    const AnalysisResult rr = run_analysis(prepare_case(load()), ro);
    if (rr.solve.stop == Stop::converged) out.relax_steps = rr.solve.last.step;
  }
  return out;
}

}  // namespace

int run_stabilisation_study(const VerifyOptions& a) {
  const std::vector<double> cs = {0, 1, 2, 2.5, 3, 3.5, 4, 5};
  const std::vector<double> Ls = {0.04, 0.08, 0.16};
  const std::vector<double> spacings = {0.004, 0.002, 0.001};
  std::ostringstream md, csv;
  csv << "L,l0,c,tip_w,reference,ratio,cg_iterations,wall_s,alpha_max,relaxation_steps\n";
  md << "Tip deflection / continuum reference (Richardson extrapolation of the seed model, c = 0,"
        " from l0 = 0.004, 0.002, 0.001; order p observed). Newton to 1e-8.\n\n";
  md << "| L [m] | l0 [m] | reference [m] | p |";
  for (double c : cs) md << " c = " << c << " |";
  md << "\n|---|---|---|---|";
  for (size_t k = 0; k < cs.size(); ++k) md << "---|";
  md << "\n";
  std::vector<PlotSeries> series;
  std::ostringstream extra, fe_md;
  // continuum FE of the same case definitions (scripts/fe_reference.py, CalculiX), if present
  std::map<std::string, double> fe;
  {
    std::ifstream f(a.cases_dir + "/reference/cantilever_fe.json");
    const nlohmann::json j = nlohmann::json::parse(f, nullptr, false);
    if (j.is_object() && j.contains("tip_w"))
      for (auto& [k, v] : j["tip_w"].items()) fe[k] = v.get<double>();
  }
  fe_md << "\nTip deflection / continuum FE of the same case (clamped face x = 0, the load as a "
           "body force over the case's load slab, deflection averaged over it; CalculiX C3D20R, "
           "cases/reference/cantilever_fe.json by scripts/fe_reference.py):\n\n| L [m] | l0 [m] "
           "| FE [m] |";
  for (double c : cs) fe_md << " c = " << c << " |";
  fe_md << "\n|---|---|---|";
  for (size_t k = 0; k < cs.size(); ++k) fe_md << "---|";
  fe_md << "\n";
  std::vector<double> worst_fe(cs.size(), 0.0);
  // the quadratic-fit model at its default c, against the same FE, at every spacing
  std::ostringstream quad_md;
  quad_md << "\nThe quadratic-fit model (`\"fit\": \"quadratic\"`, bond-averaged penalty c = "
          << solver::kQuadraticStabilisation
          << ") against the same FE, beside the default linear model:\n\n| L [m] | l0 [m] | "
             "quadratic fit | CG iterations | α_max | linear, c = 3.5 | CG iterations |\n"
             "|---|---|---|---|---|---|---|\n";
  double worst_quad = 0;
  for (double L : Ls) {
    std::map<std::pair<double, double>, Run> runs;  // (l0, c)
    auto file = [&](double l0) {
      char b[96];
      std::snprintf(b, sizeof b, "%s/cantilever_L%g_l0_%g.json", a.cases_dir.c_str(), L, l0);
      return std::string(b);
    };
    for (double l0 : spacings)
      for (double c : cs) {
        // at the finest spacing only the seed model (for the reference) and the default
        if (l0 == 0.001 && c != 0 && c != kDefaultStabilisation) continue;
        const bool relax = L == 0.08 && l0 == 0.004;
        std::fprintf(stderr, "stabilisation study: L = %g, l0 = %g, c = %g\n", L, l0, c);
        try {
          runs[{l0, c}] = run_case(file(l0), c, relax, a.threads);
        } catch (const InputError& e) {
          std::fprintf(stderr, "hmps verify: %s: %s\n", file(l0).c_str(), e.what());
          return 2;
        }
      }
    const double w4 = runs[{0.004, 0.0}].w, w2 = runs[{0.002, 0.0}].w, w1 = runs[{0.001, 0.0}].w;
    const double p = std::log2((w4 - w2) / (w2 - w1));
    const double ref = w1 - (w2 - w1) / (std::pow(2.0, p) - 1);
    for (double l0 : spacings) {
      char head[96];
      std::snprintf(head, sizeof head, "| %g | %g | %.4e | %.2f |", L, l0, ref, p);
      md << head;
      PlotSeries ps;
      char label[64];
      std::snprintf(label, sizeof label, "L = %g, l0 = %g", L, l0);
      ps.label = label;
      for (double c : cs) {
        const auto it = runs.find({l0, c});
        if (it == runs.end()) {
          md << " – |";
          continue;
        }
        const Run& r = it->second;
        char cell[32];
        std::snprintf(cell, sizeof cell, " %.4f |", r.w / ref);
        md << cell;
        csv << L << "," << l0 << "," << c << "," << r.w << "," << ref << "," << r.w / ref << ","
            << r.cg << "," << r.wall_s << "," << r.alpha_max << "," << r.relax_steps << "\n";
        if (l0 != 0.001) ps.x.push_back(c), ps.y.push_back(std::abs(r.w / ref - 1));
      }
      md << "\n";
      if (l0 != 0.001) series.push_back(ps);
      char key[64];
      std::snprintf(key, sizeof key, "cantilever_L%g_l0_%g", L, l0);
      if (fe.count(key)) {
        char h2[96];
        std::snprintf(h2, sizeof h2, "| %g | %g | %.4e |", L, l0, fe[key]);
        fe_md << h2;
        for (size_t k = 0; k < cs.size(); ++k) {
          const auto it = runs.find({l0, cs[k]});
          if (it == runs.end()) {
            fe_md << " – |";
            continue;
          }
          const double ratio = it->second.w / fe[key];
          if (l0 != 0.001) worst_fe[k] = std::max(worst_fe[k], std::abs(ratio - 1));
          char c2[32];
          std::snprintf(c2, sizeof c2, " %.4f |", ratio);
          fe_md << c2;
        }
        fe_md << "\n";
      }
    }
    for (double l0 : spacings) {
      char key[64];
      std::snprintf(key, sizeof key, "cantilever_L%g_l0_%g", L, l0);
      if (!fe.count(key)) continue;
      std::fprintf(stderr, "stabilisation study: L = %g, l0 = %g, quadratic fit\n", L, l0);
      const Run q = run_case(file(l0), solver::kQuadraticStabilisation, false, a.threads,
                             solver::Fit::quadratic);
      const Run& d = runs[{l0, kDefaultStabilisation}];
      char line[192];
      std::snprintf(line, sizeof line, "| %g | %g | %.4f | %ld | %.4f | %.4f | %ld |\n", L, l0,
                    q.w / fe[key], q.cg, q.alpha_max, d.w / fe[key], d.cg);
      quad_md << line;
      if (l0 != 0.001) worst_quad = std::max(worst_quad, std::abs(q.w / fe[key] - 1));
    }
    if (L == 0.08) {
      extra << "\nL = 0.08, l0 = 0.004: undamped stability limit α_max, Newton CG iterations and "
               "dynamic relaxation steps (default viscosity) against c:\n\n| c | α_max | CG "
               "iterations | relaxation steps |\n|---|---|---|---|\n";
      for (double c : cs) {
        const Run& r = runs[{0.004, c}];
        char line[128];
        std::snprintf(line, sizeof line, "| %g | %.4f | %ld | %ld |\n", c, r.alpha_max, r.cg,
                      r.relax_steps);
        extra << line;
      }
    }
  }
  if (!fe.empty()) {
    fe_md << "| max \\|error\\| (l0 = 0.004, 0.002) | | |";
    for (double w : worst_fe) {
      char c2[32];
      std::snprintf(c2, sizeof c2, " %.4f |", w);
      fe_md << c2;
    }
    fe_md << "\n";
    md << fe_md.str();
    char w[96];
    std::snprintf(w, sizeof w, "| max \\|error\\| (l0 = 0.004, 0.002) | | %.4f | | | | |\n",
                  worst_quad);
    md << quad_md.str() << w;
  }
  md << extra.str();
  std::printf("%s", md.str().c_str());
  PlotOptions po;
  po.title = "cantilever tip deflection: |hmps / continuum - 1| against c";
  po.xlabel = "penalty coefficient c";
  po.ylabel = "relative error";
  po.log_y = true;
  const std::filesystem::path out(a.out_dir);
  write_file_atomic(out / "stabilisation_study.md", md.str());
  write_file_atomic(out / "stabilisation_study.csv", csv.str());
  write_file_atomic(out / "stabilisation_study.svg", svg_line_plot(series, po));
  std::fprintf(stderr, "stabilisation study: %s/stabilisation_study.{md,csv,svg}\n",
               a.out_dir.c_str());
  return 0;
}

}  // namespace hmps::studies
