// The thesis's figure 5 in `hmps verify`: a fixed–fixed beam under a central 210 kN and a simply
// supported one under 420 kN (0.02 × 0.02 m, spans 0.16 and 0.32 m), loaded in 10 increments by
// Newton's load path; mid-span deflection against linear Timoshenko, the model's own
// small-strain response (the geometric effect alone) and, simply supported, the exact elastica
// of the half span. Writes per beam a CSV, an SVG of the load–deflection curve, a VTU and a PNG of
// the von Mises stress at full load.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "analysis/analysis.hpp"
#include "io/output.hpp"
#include "io/picture.hpp"
#include "solver/kernels.hpp"
#include "solver/newton.hpp"
#include "solver/theory.hpp"
#include "studies/studies.hpp"

namespace hmps::studies {

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

namespace {

double mean_w(const State& st, const std::vector<int>& sel) {
  double w = 0;
  for (int i : sel) w += st.u(2, i);
  return -w / static_cast<double>(sel.size());
}

}  // namespace

bool verify_beams(const VerifyOptions& a, std::string& markdown, nlohmann::json& rows) {
  const double b = 0.02, h = 0.02;
  std::vector<double> spacings = {0.004};
  if (a.full) spacings.push_back(0.002);
  const std::filesystem::path out = std::filesystem::path(a.out_dir) / "beams";
  std::filesystem::create_directories(out);
  std::ostringstream md;
  md << "\nThesis figure 5 (beams 0.02 × 0.02 m, central load over the top particles within l0 of "
        "mid-span, 10 load increments, Newton, model `"
     << (a.fit == "quadratic" ? "quadratic fit" : "stabilised")
     << "`; w = mean mid-span deflection "
        "of the section; Timoshenko: linear, κ = 10(1+ν)/(12+11ν); hmps linear: the same "
        "particles in small strain; elastica: the half span as a clamped cantilever under P/2, "
        "inextensible and shear-rigid; Timoshenko and elastica of the support span: L − l0 between "
        "the pin and roller rows, L between the clamping blocks). Curves in "
     << out.string()
     << "/:\n\n"
        "| beam | L [m] | l0 [m] | span [m] | P [kN] | w Timoshenko [mm] | w hmps linear [mm] | w "
        "hmps [mm] | "
        "w hmps / linear | w elastica [mm] | w/h | max von Mises [GPa] | Newton | wall [s] |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  bool ok = true;
  for (const char* kind : {"fixed_fixed", "simply_supported"})
    for (double L : {0.16, 0.32})
      for (double l0 : spacings) {
        const bool ff = std::string(kind) == "fixed_fixed";
        char name[96];
        std::snprintf(name, sizeof name, "beam_%s_L%g_l0_%g", kind, L, l0);
        if (!a.only.empty() && std::string(name).find(a.only) == std::string::npos &&
            std::string("beam").find(a.only) == std::string::npos)
          continue;
        AnalysisCase spec = load_case(a.cases_dir + "/" + name + ".json");
        if (a.fit == "quadratic")
          spec.fit = solver::Fit::quadratic, spec.stabilisation = solver::kQuadraticStabilisation;
        const PreparedCase pc = prepare_case(spec);
        const Model& m = pc.cm.model;
        const std::vector<int>& mid = pc.cm.probe_particles[0];
        const double P = -m.load.row(2).sum();
        const Material& mat = pc.spec.material;
        const double EI = mat.youngs_modulus * b * h * h * h / 12;
        const double GAk = theory::shear_coefficient_rectangle(mat) * mat.shear_modulus() * b * h;
        // the span of the particle problem: the simply supported beam rests on the particle rows
        // at x = l0/2 and L − l0/2 (pin and roller), so its supports are L − l0 apart; the
        // fixed–fixed beam is clamped by solid blocks beyond x = 0 and x = L, so its span is L
        const double span = ff ? L : L - l0;
        auto timoshenko = [&](double p) {
          return p * span * span * span / ((ff ? 192 : 48) * EI) + p * span / (4 * GAk);
        };
        auto elastica = [&](double p) {  // half span, clamped at mid-span, tip load p/2
          if (ff) return std::nan("");
          const double half = span / 2, k = (p / 2) * half * half / EI;
          return half * theory::elastica_tip(k).first;
        };
        // the model's small-strain response at full load
        State lin = make_state(m);
        NewtonOptions lo;
        lo.linear = true;
        lo.tolerance = 1e-8;
        solve_newton(m, lin, lo);
        const double w_lin = mean_w(lin, mid);
        // the load path in 10 increments
        State st = make_state(m);
        PathOptions po;
        po.newton.tolerance = 1e-8;
        std::ostringstream csv;
        csv << "increment,load_factor,P_N,w_hmps_m,w_hmps_linear_m,w_timoshenko_m,w_elastica_m,"
               "hmps_over_linear\n";
        PlotSeries s_h{"hmps (geometrically nonlinear)", {0}, {0}},
            s_l{"hmps, small strain", {0}, {0}}, s_t{"Timoshenko (linear)", {0}, {0}},
            s_e{"elastica of the half span", {0}, {0}};
        const auto t0 = std::chrono::steady_clock::now();
        NewtonStats ns;
        bool conv = true;
        std::string message;
        double w = NAN;
        for (int k = 1; k <= 10; ++k) {
          const double f0 = (k - 1) / 10.0, f1 = k / 10.0;
          const StaticResult r = solve_newton_path(m, st, f0, f1, po, &ns);
          if (r.stop != Stop::converged) {
            conv = false;
            message = r.message;
            break;
          }
          w = mean_w(st, mid);
          char line[256];
          std::snprintf(line, sizeof line, "%d,%g,%.6g,%.8g,%.8g,%.8g,%.8g,%.6f\n", k, f1, f1 * P,
                        w, f1 * w_lin, timoshenko(f1 * P), elastica(f1 * P), w / (f1 * w_lin));
          csv << line;
          const double wmm = 1e3;
          s_h.x.push_back(w * wmm), s_h.y.push_back(f1 * P / 1e3);
          s_l.x.push_back(f1 * w_lin * wmm), s_l.y.push_back(f1 * P / 1e3);
          s_t.x.push_back(timoshenko(f1 * P) * wmm), s_t.y.push_back(f1 * P / 1e3);
          if (!ff) s_e.x.push_back(elastica(f1 * P) * wmm), s_e.y.push_back(f1 * P / 1e3);
        }
        const double wall =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        ok = ok && conv;
        write_file_atomic(out / (std::string(name) + ".csv"), csv.str());
        std::vector<PlotSeries> series = {s_h, s_l, s_t};
        if (!ff) series.push_back(s_e);
        PlotOptions plot;
        plot.title = std::string(name) + ": central load against mid-span deflection";
        plot.xlabel = "mid-span deflection w [mm]";
        plot.ylabel = "load P [kN]";
        write_file_atomic(out / (std::string(name) + ".svg"), svg_line_plot(series, plot));
        // von Mises at the last converged load, on the deformed particles
        compute_stress(m, st);
        const Eigen::VectorXd vm = von_mises(m, st);
        const Eigen::Matrix3Xd x = m.X + st.u;
        write_vtu_points(out / (std::string(name) + ".vtu"), x,
                         {{"displacement", 3, st.u.data()}, {"von_mises", 1, vm.data()}});
        write_file_atomic(out / (std::string(name) + "_von_mises.png"),
                          encode_png(particle_picture(x, vm, m.l0)));
        char line[400];
        std::snprintf(
            line, sizeof line,
            "| %s | %g | %g | %g | %g | %.4g | %.4g | %.4g | %.4f | %.4g | %.3f | %.3g | %d | "
            "%.2f |\n",
            ff ? "fixed–fixed" : "simply supported", L, l0, span, P / 1e3, timoshenko(P) * 1e3,
            w_lin * 1e3, conv ? w * 1e3 : NAN, conv ? w / w_lin : NAN, elastica(P) * 1e3,
            conv ? w / h : NAN, vm.maxCoeff() / 1e9, ns.newton_iterations, wall);
        md << line;
        if (!conv) md << "\n" << name << ": the path stops: " << message << "\n\n";
        rows.push_back({{"case", std::string("beam_") + kind},
                        {"model", "stabilised"},
                        {"strategy", "newton"},
                        {"quantity", "w_mid"},
                        {"L", L},
                        {"span", span},
                        {"l0", l0},
                        {"load_parameter", P},
                        {"theory", timoshenko(P)},
                        {"theory_elastica", ff ? nlohmann::json() : nlohmann::json(elastica(P))},
                        {"hmps_linear", w_lin},
                        {"hmps", conv ? nlohmann::json(w) : nlohmann::json()},
                        {"steps", ns.cg_iterations},
                        {"wall_s", wall},
                        {"stop", conv ? "converged" : "diverged"}});
      }
  markdown = md.str();
  return ok;
}

}  // namespace hmps::studies
