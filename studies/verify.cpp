// `hmps verify`: the thesis's verification cases side by side with theory and the thesis.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

#include "analysis/analysis.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "solver/theory.hpp"
#include "studies/studies.hpp"

namespace hmps::studies {

namespace {

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

// one row of the table
struct Row {
  std::string case_name, model, strategy, quantity;
  double L = 0, l0 = 0, theory = 0, theory_timoshenko = NAN, thesis = NAN, hmps = NAN;
  long steps = 0;
  double wall_s = 0;
  std::string stop;
};

Row make_row(const std::string& case_name, const std::string& quantity) {
  Row r;
  r.case_name = case_name;
  r.quantity = quantity;
  return r;
}

// one verification run: a case file and the rows it produces
struct Entry {
  std::string file;
  bool quick;
  std::string case_name;
  double L;
  // (quantity, probe index, sign, theory, timoshenko, thesis)
  std::function<std::vector<Row>(const Material&, const std::vector<double>&)> rows;
};

std::string num(double v) {
  if (std::isnan(v)) return "–";
  char b[32];
  std::snprintf(b, sizeof b, "%.4g", v);
  return b;
}

std::vector<Entry> entries() {
  std::vector<Entry> out;
  for (std::string st : {"relaxation", "load_increment"})
    for (double l0 : {0.002, 0.001}) {
      const bool relax = st == "relaxation", thesis_l0 = l0 == 0.001;
      char suffix[32];
      std::snprintf(suffix, sizeof suffix, "_l0_%g.json", l0);
      // the bar runs 0.04 m with its first (x-fixed) and last (loaded) layer l0 apart
      const double La = 0.04 - l0;
      out.push_back({"axial_" + st + suffix, l0 > 0.0015, "axial", La,
                     [=](const Material& m, const std::vector<double>& p) {
                       Row v = make_row("axial", "V"), s = make_row("axial", "sigma_x");
                       v.theory = theory::axial_elongation(m, 5000, La, 1e-4);
                       v.thesis = !thesis_l0 ? NAN : relax ? 9.135e-6 : 9.133e-6;
                       v.hmps = p[0];
                       s.theory = 5000 / 1e-4;
                       s.thesis = !thesis_l0 ? NAN : relax ? 5.085e7 : 4.983e7;
                       s.hmps = p[1];
                       return std::vector<Row>{v, s};
                     }});
      out.push_back({"shear_" + st + suffix, l0 > 0.0015, "shear", 0.02,
                     [=](const Material& m, const std::vector<double>& p) {
                       Row v = make_row("shear", "V"), s = make_row("shear", "tau");
                       v.theory = theory::shear_displacement(m, 5e6, 0.02);
                       v.thesis = !thesis_l0 ? NAN : relax ? 1.250e-6 : 1.249e-6;
                       v.hmps = p[0];
                       s.theory = 5e6;
                       s.thesis = !thesis_l0 ? NAN : relax ? 4.997e6 : 4.995e6;
                       s.hmps = p[1];
                       return std::vector<Row>{v, s};
                     }});
    }
  const double Ls[3] = {0.04, 0.08, 0.16};
  const double l0s[3] = {0.004, 0.002, 0.001};
  const double thesis[3][3] = {
      {1.53e-10, 5.06e-11, 4.67e-11}, {5.23e-10, 3.52e-10, 3.27e-10}, {3.46e-9, 2.70e-9, 2.52e-9}};
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      char file[64];
      std::snprintf(file, sizeof file, "cantilever_L%g_l0_%g.json", Ls[a], l0s[b]);
      const double L = Ls[a], th = thesis[a][b];
      const bool quick = b == 0 || (b == 1 && a == 0);
      out.push_back(
          {file, quick, "cantilever", L, [L, th](const Material& m, const std::vector<double>& p) {
             Row w = make_row("cantilever", "w_tip");
             w.theory = theory::cantilever_euler_bernoulli(m, 0.005, L, 0.02, 0.02);
             w.theory_timoshenko = theory::cantilever_timoshenko(m, 0.005, L, 0.02, 0.02);
             w.thesis = th;
             w.hmps = -p[0];
             return std::vector<Row>{w};
           }});
    }
  return out;
}

void viscosity_sweep(const VerifyOptions& a, bool full, std::vector<std::string>& notes) {
  const std::string file =
      a.cases_dir + (full ? "/cantilever_L0.16_l0_0.002.json" : "/cantilever_L0.16_l0_0.004.json");
  AnalysisCase base = load_case(file);
  const PreparedCase ref = prepare_case(base);
  // viscosities as multiples of the default (β = 0.3)
  const double factors[] = {0.25, 0.5, 1.0, 1.5};
  std::vector<PlotSeries> series;
  std::ostringstream csv;
  csv << "nu,step,time,tip_w\n";
  for (double f : factors) {
    AnalysisCase c = base;
    c.solver.nu = f * ref.nu;
    c.solver.max_steps = 400000;
    c.output.history_interval = 50;
    const PreparedCase pc = prepare_case(c);
    RunOptions ro;
    ro.threads = a.threads;
    ro.keep_history = true;
    const AnalysisResult r = run_analysis(pc, ro);
    PlotSeries s;
    char label[64];
    std::snprintf(label, sizeof label, "nu = %.3g m2/s", pc.nu);
    s.label = label;
    for (const auto& h : r.history) {
      s.x.push_back(h.info.time * 1e3);
      s.y.push_back(-h.probes[0]);
      csv << pc.nu << "," << h.info.step << "," << h.info.time << "," << h.probes[0] << "\n";
    }
    series.push_back(s);
    char note[200];
    std::snprintf(note, sizeof note, "nu = %.3g m^2/s: %s after %ld steps, tip w = %.4e m", pc.nu,
                  stop_name(r.solve.stop), r.solve.last.step, -r.probes[0]);
    notes.push_back(note);
  }
  PlotOptions po;
  po.title = "Viscosity sweep: tip deflection of the L = 0.16 m cantilever (" +
             std::filesystem::path(file).stem().string() + ")";
  po.xlabel = "time [ms]";
  po.ylabel = "tip deflection [m]";
  write_file_atomic(std::filesystem::path(a.out_dir) / "viscosity_sweep.csv", csv.str());
  write_file_atomic(std::filesystem::path(a.out_dir) / "viscosity_sweep.svg",
                    svg_line_plot(series, po));
}

}  // namespace

int run_verify(const VerifyOptions& a) {
  if (const std::string err = io::prepare_output_dir(a.out_dir); !err.empty()) {
    std::fprintf(stderr, "hmps verify: %s\n", err.c_str());
    return 2;
  }
  if (a.stabilisation_study) return run_stabilisation_study(a);
  if (a.thin_members) return run_thin_member_study(a);
  if (a.suite) return run_stated_suite(a);
  if (a.sensitivity_study) return run_sensitivity_study(a);
  if (a.modes) return run_modes_study(a);
  std::vector<Row> rows;
  bool all_converged = true;
  for (const Entry& e : entries()) {
    if (!a.full && !e.quick) continue;
    if (!a.only.empty() && e.file.find(a.only) == std::string::npos) continue;
    // with a strategy override the load-increment files would repeat the relaxation rows
    if (!a.strategy.empty() && e.file.find("load_increment") != std::string::npos) continue;
    const std::string file = a.cases_dir + "/" + e.file;
    // the thesis's plain model (as in the case files) and the default stabilised model
    for (const char* model : {"seed", "stabilised"}) {
      if (a.model != "both" && a.model != model) continue;
      PreparedCase pc;
      try {
        AnalysisCase spec = load_case(file);
        if (a.strategy == "newton") spec.solver.strategy = Strategy::newton;
        if (a.strategy == "relaxation") spec.solver.strategy = Strategy::relaxation;
        spec.stabilisation = std::string(model) == "seed" ? 0.0 : kDefaultStabilisation;
        if (std::string(model) != "seed" && a.fit == "quadratic")
          spec.fit = solver::Fit::quadratic, spec.stabilisation = solver::kQuadraticStabilisation;
        pc = prepare_case(spec);
      } catch (const InputError& err) {
        std::fprintf(stderr, "hmps verify: %s: %s\n", file.c_str(), err.what());
        return 2;
      }
      RunOptions ro;
      ro.threads = a.threads;
      ro.progress = true;
      const AnalysisResult r = run_analysis(pc, ro);
      all_converged = all_converged && r.solve.stop == Stop::converged;
      for (Row row : e.rows(pc.spec.material, r.probes)) {
        row.model = model;
        row.strategy = strategy_name(pc.spec.solver.strategy);
        row.L = e.L;
        row.l0 = pc.cm.model.l0;
        row.steps =
            pc.spec.solver.strategy == Strategy::newton ? r.cg_iterations : r.solve.last.step;
        row.wall_s = r.wall_s;
        row.stop = stop_name(r.solve.stop);
        rows.push_back(row);
      }
    }
  }
  std::printf(
      "| case | model | strategy | L [m] | l0 [m] | quantity | theory (EB) | Timoshenko | "
      "thesis | hmps | hmps/theory | hmps/Timoshenko | hmps/thesis | steps (CG its) | "
      "wall [s] | stop |\n");
  std::printf("|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n");
  nlohmann::json arr = nlohmann::json::array();
  for (const Row& r : rows) {
    std::printf(
        "| %s | %s | %s | %g | %g | %s | %s | %s | %s | %s | %s | %s | %s | %ld | %.2f | %s |\n",
        r.case_name.c_str(), r.model.c_str(), r.strategy.c_str(), r.L, r.l0, r.quantity.c_str(),
        num(r.theory).c_str(), num(r.theory_timoshenko).c_str(), num(r.thesis).c_str(),
        num(r.hmps).c_str(), num(r.hmps / r.theory).c_str(),
        num(r.hmps / r.theory_timoshenko).c_str(), num(r.hmps / r.thesis).c_str(), r.steps,
        r.wall_s, r.stop.c_str());
    nlohmann::json j;
    j["case"] = r.case_name;
    j["model"] = r.model;
    j["strategy"] = r.strategy;
    j["quantity"] = r.quantity;
    j["L"] = r.L;
    j["l0"] = r.l0;
    j["theory"] = r.theory;
    j["theory_timoshenko"] =
        std::isnan(r.theory_timoshenko) ? nlohmann::json() : nlohmann::json(r.theory_timoshenko);
    j["thesis"] = r.thesis;
    j["hmps"] = r.hmps;
    j["steps"] = r.steps;
    j["wall_s"] = r.wall_s;
    j["stop"] = r.stop;
    arr.push_back(j);
  }
  // a section of rows (elastica, beams, buckling): its markdown on stdout; false on bad input
  auto section = [&](const char* name,
                     bool (*rows)(const VerifyOptions&, std::string&, nlohmann::json&)) {
    std::string md;
    try {
      all_converged = rows(a, md, arr) && all_converged;
    } catch (const InputError& err) {
      std::fprintf(stderr, "hmps verify: %s: %s\n", name, err.what());
      return false;
    }
    std::printf("%s", md.c_str());
    return true;
  };
  const bool elastica = !a.no_elastica && (a.only.empty() || std::string("elastica").find(a.only) !=
                                                                 std::string::npos);
  if (elastica && !section("elastica", verify_elastica)) return 2;
  if (!a.no_beams && !section("beams", verify_beams)) return 2;
  if (!a.no_buckling && !section("buckling", verify_buckling)) return 2;
  if (!a.no_sweep) {
    std::vector<std::string> notes;
    viscosity_sweep(a, a.full, notes);
    std::printf("\nViscosity sweep (figure 3), %s/viscosity_sweep.{csv,svg}:\n", a.out_dir.c_str());
    for (const auto& n : notes) std::printf("- %s\n", n.c_str());
  }
  if (!a.json_file.empty()) {
    std::filesystem::path p(a.json_file);
    if (p.has_parent_path()) std::filesystem::create_directories(p.parent_path());
    write_file_atomic(p, io::json_text(arr, 2) + "\n");
  }
  return all_converged ? 0 : 1;
}

}  // namespace hmps::studies
