// The large-deflection rows of `hmps verify`: the cantilever of table 3 (L = 0.16 m, 0.02 × 0.02
// m) under a dead tip load P L² / EI = 0.5 … 10, against the exact elastica.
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

bool verify_elastica(const VerifyOptions& a, std::string& markdown, nlohmann::json& rows) {
  const double L = 0.16, b = 0.02, h = 0.02;
  const std::vector<double> ks = {0.5, 1, 2, 3, 5, 7, 10};
  std::vector<double> spacings = {0.004};
  if (a.full) spacings.push_back(0.002);
  std::ostringstream md;
  md << "\nElastica (cantilever L = 0.16 m, 0.02 × 0.02 m, dead tip load over the last particle "
        "layer, Newton with load stepping, model `stabilised` c = "
     << kDefaultStabilisation
     << "; theory: inextensible shear-rigid elastica; tip = mean of the last layer; max strain "
        "≈ k h / (2L)):\n\n| l0 [m] | PL²/EI | w/L theory | w/L hmps | ratio | u/L theory | u/L "
        "hmps | ratio | min det F | Newton | CG | wall [s] | stop |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
  bool ok = true;
  const std::filesystem::path out = std::filesystem::path(a.out_dir) / "elastica";
  std::filesystem::create_directories(out);
  for (double l0 : spacings) {
    char file[96];
    std::snprintf(file, sizeof file, "%s/cantilever_L0.16_l0_%g.json", a.cases_dir.c_str(), l0);
    AnalysisCase spec = load_case(file);
    spec.stabilisation = kDefaultStabilisation;
    spec.solver.strategy = Strategy::newton;
    const PreparedCase pc = prepare_case(spec);
    Model m = pc.cm.model;
    const double EI = spec.material.youngs_modulus * b * h * h * h / 12;
    // the case's 0.005 N scaled to P = EI / L² (load factor 1 ↔ k = 1)
    m.load *= (EI / (L * L)) / m.load.rowwise().sum().norm();
    const std::vector<int>& tip = pc.cm.probe_particles[0];
    State st = make_state(m);
    PathOptions po;
    po.newton.tolerance = 1e-8;
    po.initial_step = 0.5;
    double lambda = 0;
    for (double k : ks) {
      NewtonStats ns;
      const auto t0 = std::chrono::steady_clock::now();
      const StaticResult r = solve_newton_path(m, st, lambda, k, po, &ns);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const bool conv = r.stop == Stop::converged;
      ok = ok && conv;
      double w = 0, u = 0;
      for (int i : tip) w += st.u(2, i), u += st.u(0, i);
      w = -w / (double(tip.size()) * L);
      u = u / (double(tip.size()) * L);
      const auto [wt, ut] = theory::elastica_tip(k);
      const double min_det = compute_stress(m, st).min_det;
      if (conv) {
        // the deformed cantilever coloured by von Mises stress, VTU and PNG, per load level
        const Eigen::VectorXd vm = von_mises(m, st);
        const Eigen::Matrix3Xd x = m.X + st.u;
        char stem[64];
        std::snprintf(stem, sizeof stem, "elastica_l0_%g_k%g", l0, k);
        write_vtu_points(out / (std::string(stem) + ".vtu"), x,
                         {{"displacement", 3, st.u.data()}, {"von_mises", 1, vm.data()}});
        write_file_atomic(out / (std::string(stem) + "_von_mises.png"),
                          encode_png(particle_picture(x, vm, m.l0)));
      }
      char line[320];
      std::snprintf(
          line, sizeof line,
          "| %g | %g | %.4f | %.4f | %.4f | %.4f | %.4f | %.4f | %.3f | %d | %ld | %.2f | %s |\n",
          l0, k, wt, conv ? w : NAN, conv ? w / wt : NAN, ut, conv ? u : NAN, conv ? u / ut : NAN,
          min_det, ns.newton_iterations, ns.cg_iterations, wall, stop_name(r.stop));
      md << line;
      for (int q = 0; q < 2; ++q)
        rows.push_back({{"case", "elastica"},
                        {"model", "stabilised"},
                        {"strategy", "newton"},
                        {"quantity", q == 0 ? "w/L" : "u/L"},
                        {"L", L},
                        {"l0", l0},
                        {"load_parameter", k},
                        {"theory", q == 0 ? wt : ut},
                        {"hmps", conv ? nlohmann::json(q == 0 ? w : u) : nlohmann::json()},
                        {"steps", ns.cg_iterations},
                        {"wall_s", wall},
                        {"stop", stop_name(r.stop)}});
      if (!conv) {
        md << "\nThe path stops: " << r.message << "\n";
        break;
      }
      lambda = k;
    }
  }
  markdown = md.str();
  return ok;
}

}  // namespace hmps::studies
