// The buckling rows of `hmps verify`: linearised buckling loads of the Euler columns and the
// portal frame (cases/column_*.json, cases/portal_frame_*.json) against beam theory.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "analysis/analysis.hpp"
#include "solver/buckling.hpp"
#include "solver/theory.hpp"
#include "studies/studies.hpp"

namespace hmps::studies {

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

namespace {

struct Reference {
  double euler = 0;      // centre-line beam theory, shear-rigid [N]
  double corrected = 0;  // with the shear correction Pe / (1 + Pe / κGA) (columns) [N]
};

// beam theory for the bundled cases (sections and lengths as scripts/make_cases.py writes them)
Reference reference(const std::string& kind, const Material& mat) {
  const double b = 0.02, EI = mat.youngs_modulus * b * b * b * b / 12;
  const double kGA = theory::shear_coefficient_rectangle(mat) * mat.shear_modulus() * b * b;
  Reference r;
  if (kind == "portal_frame") {
    // in-plane members 0.02 m (bending) × 0.06 m deep, H = 0.402, B = 0.4 (centre lines)
    const double EIp = mat.youngs_modulus * 0.06 * b * b * b / 12, H = 0.402;
    const double kh = theory::portal_sway_kh(H, 0.4);
    r.euler = kh * kh * EIp / (H * H);
    r.corrected = NAN;
    return r;
  }
  const double L = 0.4, Le = kind == "column_clamped_free" ? 2 * L : L;
  r.euler = M_PI * M_PI * EI / (Le * Le);
  r.corrected = r.euler / (1 + r.euler / kGA);
  return r;
}

}  // namespace

bool verify_buckling(const VerifyOptions& a, std::string& markdown, nlohmann::json& rows) {
  std::vector<double> spacings = {0.004};
  if (a.full) spacings.push_back(0.002);
  std::ostringstream md;
  md << "\nLinearised buckling (`hmps buckle`; model `stabilised` c = " << kDefaultStabilisation
     << "; columns 0.02 × 0.02 × 0.4 m, the portal frame of cases/portal_frame_*.json; theory: "
        "Euler on the centre line, with Pe / (1 + Pe/κGA) for shear; per-column load for the "
        "portal, its sway theory tan kH = −kH B / 6H):\n\n| case | l0 [m] | particles | Pcr hmps "
        "[kN] | theory [kN] | hmps / theory | shear-corrected [kN] | hmps / corrected | CG | wall "
        "[s] |\n|---|---|---|---|---|---|---|---|---|---|\n";
  bool ok = true;
  for (const std::string kind : {"column_clamped_free", "column_pinned_pinned", "portal_frame"})
    for (double l0 : spacings) {
      char file[128];
      std::snprintf(file, sizeof file, "%s/%s_l0_%g.json", a.cases_dir.c_str(), kind.c_str(), l0);
      if (!std::filesystem::exists(file)) continue;
      AnalysisCase spec = load_case(file);
      spec.solver.strategy = Strategy::newton;
      const PreparedCase pc = prepare_case(spec);
      const Model& m = pc.cm.model;
      // the portal's load is one per column: compare the load on one column
      const double per = m.load.rowwise().sum().norm() / (kind == "portal_frame" ? 2.0 : 1.0);
      const auto t0 = std::chrono::steady_clock::now();
      BucklingOptions bo;
      bo.modes = 1;
      const BucklingResult br = linear_buckling(m, bo);
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      ok = ok && br.ok;
      const double pcr = br.ok ? br.load_factors[0] * per : NAN;
      const Reference ref = reference(kind, spec.material);
      char line[320];
      std::snprintf(line, sizeof line,
                    "| %s | %g | %d | %.2f | %.2f | %.4f | %.2f | %.4f | %ld | %.1f |\n",
                    kind.c_str(), l0, m.n, pcr / 1e3, ref.euler / 1e3, pcr / ref.euler,
                    ref.corrected / 1e3, pcr / ref.corrected, br.cg_iterations, wall);
      md << line;
      rows.push_back(
          {{"case", kind},
           {"model", "stabilised"},
           {"quantity", "Pcr"},
           {"l0", l0},
           {"theory", ref.euler},
           {"theory_shear_corrected",
            std::isnan(ref.corrected) ? nlohmann::json() : nlohmann::json(ref.corrected)},
           {"hmps", br.ok ? nlohmann::json(pcr) : nlohmann::json()},
           {"steps", br.cg_iterations},
           {"wall_s", wall},
           {"stop", br.ok ? "converged" : br.message}});
    }
  markdown = md.str();
  return ok;
}

}  // namespace hmps::studies
