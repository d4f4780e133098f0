// `hmps verify --thin-members`: the effective stiffness of members t = 2 … 6 particles thick
// (square t × t sections, length 10 t) in tension and in bending, hmps against continuum FE of
// the same voxels with the same placement (CalculiX C3D8I and C3D20R, studies/fe_reference):
// the table from which the form finder's minimum member size follows.
#include <cmath>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/json.hpp"
#include "io/output.hpp"
#include "solver/model.hpp"
#include "solver/newton.hpp"
#include "solver/quadratic.hpp"
#include "studies/fe_reference.hpp"
#include "studies/studies.hpp"

namespace hmps::studies {

namespace {

// one member: t × t particles across, 10 t along x, the first layer clamped, a total force on the
// last layer (+x tension, −z bending)
struct Member {
  Eigen::Matrix3Xd X;
  std::vector<Eigen::Vector3i> ijk;
  std::vector<std::uint8_t> fixed;
  Eigen::Matrix3Xd load;
};

Member member(int t, double l0, bool bending, double force) {
  Member m;
  const int nx = 10 * t, n = nx * t * t;
  m.X.resize(3, n);
  m.load = Eigen::Matrix3Xd::Zero(3, n);
  m.fixed.assign(n, 0);
  int p = 0;
  for (int i = 0; i < nx; ++i)
    for (int j = 0; j < t; ++j)
      for (int k = 0; k < t; ++k, ++p) {
        m.ijk.emplace_back(i, j, k);
        m.X.col(p) = (Eigen::Vector3d(i, j, k).array() + 0.5).matrix() * l0;
        if (i == 0) m.fixed[p] = 7;
        if (i == nx - 1) m.load(bending ? 2 : 0, p) = (bending ? -force : force) / double(t * t);
      }
  return m;
}

// a variant of the inner model: the penalty's coefficient and residual, the gradient fit
struct Variant {
  const char* label;
  double c;
  solver::Penalty penalty;
  solver::Fit fit = solver::Fit::linear;
};

// hmps's compliance f · u of the member (linear, Newton–CG to 1e-10); NaN when the solve fails
double hmps_compliance(const Member& mb, double l0, const solver::Material& mat, const Variant& v) {
  solver::Model model =
      solver::build_model(mb.X, l0, 2.1, mat, mb.fixed, mb.load, solver::BuildOptions{});
  model.stabilisation = v.c;
  model.penalty = v.penalty;
  if (v.fit == solver::Fit::quadratic) solver::make_quadratic(model);
  solver::State st = solver::make_state(model);
  solver::NewtonOptions no;
  no.linear = true;
  no.tolerance = 1e-10;
  const solver::StaticResult r = solver::solve_newton(model, st, no);
  if (r.stop != solver::Stop::converged) return NAN;
  return (model.load.array() * st.u.array()).sum();
}

}  // namespace

int run_thin_member_study(const VerifyOptions& a) {
  const double l0 = 0.01, force = 1000;
  solver::Material mat;  // steel: E 210 GPa, ν 0.3
  const std::vector<int> thickness = {2, 3, 4, 5, 6};
  const std::vector<Variant> variants = {
      {"c = 3.5 (default)", solver::kDefaultStabilisation, solver::Penalty::local},
      {"c = 2", 2.0, solver::Penalty::local},
      {"c = 0 (seed)", 0.0, solver::Penalty::local},
      {"bond-averaged, c = 10", 10.0, solver::Penalty::bond},
      {"bond-averaged, c = 30", 30.0, solver::Penalty::bond},
      {"quadratic fit, c = 20", solver::kQuadraticStabilisation, solver::Penalty::bond,
       solver::Fit::quadratic}};
  if (!fe_available()) {
    std::fprintf(
        stderr, "verify --thin-members: CalculiX (ccx) not found (apt-get install calculix-ccx)\n");
    return 1;
  }
  std::ostringstream md;
  md << "Members t particles thick (t × t sections, length 10 t, l0 = " << l0
     << " m), clamped on the first particle layer, a total force on the last (tension: +x, "
        "bending: −z); compliance f · u of hmps (linear) over continuum FE of the same voxels "
        "with the same placement (CalculiX; every node of the clamped voxels fixed, each loaded "
        "particle's force on its voxel's nodes).\n\n"
        "Columns after the first FE one: hmps / C3D20R per model variant (the penalty's "
        "coefficient c and residual, solver::Penalty).\n\n"
        "| load | t | particles | FE C3D20R / C3D8I |";
  for (const Variant& v : variants) md << " " << v.label << " |";
  md << "\n|---|---|---|---|";
  for (size_t k = 0; k < variants.size(); ++k) md << "---|";
  md << "\n";
  nlohmann::json rows = nlohmann::json::array();
  int failures = 0;
  for (const bool bending : {false, true})
    for (int t : thickness) {
      const Member mb = member(t, l0, bending, force);
      FeProblem p;
      p.l0 = l0;
      p.voxel = mb.ijk;
      p.material = mat;
      p.fixed = mb.fixed;
      p.force = mb.load;
      FeOptions o;
      o.threads = a.threads > 0 ? a.threads : 2;
      const FeResult fe8 = fe_compliance(p, o);
      o.element = FeElement::c3d20r;
      const FeResult fe20 = fe_compliance(p, o);
      if (!fe8.ok || !fe20.ok) {
        std::fprintf(stderr, "verify --thin-members: FE: %s\n",
                     (fe8.ok ? fe20 : fe8).message.c_str());
        ++failures;
        continue;
      }
      char line[128];
      std::snprintf(line, sizeof line, "| %s | %d | %ld | %.4f |", bending ? "bending" : "tension",
                    t, long(mb.X.cols()), fe20.compliance / fe8.compliance);
      md << line;
      nlohmann::json hm = nlohmann::json::object();
      for (const Variant& v : variants) {
        const double h = hmps_compliance(mb, l0, mat, v);
        if (!std::isfinite(h) && &v == &variants[0]) ++failures;  // the default must solve
        if (std::isfinite(h))
          std::snprintf(line, sizeof line, " %.4f |", h / fe20.compliance);
        else
          std::snprintf(line, sizeof line, " no equilibrium |");
        md << line;
        hm[v.label] = std::isfinite(h) ? nlohmann::json(h) : nlohmann::json(nullptr);
      }
      md << "\n";
      std::fprintf(stderr, "verify --thin-members: %s t = %d done\n",
                   bending ? "bending" : "tension", t);
      rows.push_back({{"load", bending ? "bending" : "tension"},
                      {"thickness", t},
                      {"particles", mb.X.cols()},
                      {"fe_c3d8i", fe8.compliance},
                      {"fe_c3d20r", fe20.compliance},
                      {"hmps", hm}});
    }
  std::printf("%s", md.str().c_str());
  if (!a.json_file.empty()) io::write_file_atomic(a.json_file, io::json_text(rows, 2) + "\n");
  return failures == 0 ? 0 : 1;
}

}  // namespace hmps::studies
