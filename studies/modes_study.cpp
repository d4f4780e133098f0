// `hmps verify --modes`: the lowest natural frequencies of a coarse cantilever with the plain
// (seed) and the stabilised model, against beam theory, with each mode's non-affine share: do the
// zero-energy patterns of the least-squares F appear below the first bending mode?
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <sstream>

#include "analysis/analysis.hpp"
#include "io/output.hpp"
#include "solver/modes.hpp"
#include "studies/studies.hpp"

namespace hmps::studies {

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;

int run_modes_study(const VerifyOptions& a) {
  const double L = 0.08, b = 0.02;
  std::ostringstream md;
  AnalysisCase spec = load_case(a.cases_dir + "/cantilever_L0.08_l0_0.004.json");
  const Material& mat = spec.material;
  const double A = b * b, I = b * b * b * b / 12, rho = mat.density;
  const double beam = std::sqrt(mat.youngs_modulus * I / (rho * A)) / (L * L) / (2 * M_PI);
  const double f_b1 = 1.8751 * 1.8751 * beam, f_b2 = 4.6941 * 4.6941 * beam;
  const double Jt = 0.1406 * b * b * b * b, Ip = 2 * I;  // square: St. Venant torsion constant
  const double f_t1 = std::sqrt(mat.shear_modulus() * Jt / (rho * Ip)) / (4 * L);
  const double f_a1 = std::sqrt(mat.youngs_modulus / rho) / (4 * L);
  md << "Lowest natural frequencies [Hz] of the cantilever L = " << L
     << " m, 0.02 × 0.02 m, l0 = " << spec.l0
     << " m (lumped mass, small strain; Lanczos on M φ = μ K0 φ). Beam theory "
        "(Euler–Bernoulli, clamped–free): bending 1 = "
     << f_b1 << " (×2 directions), bending 2 = " << f_b2 << " (×2), torsion 1 = " << f_t1
     << ", axial 1 = " << f_a1
     << ". Non-affine share: Σ w |φ_j − φ_i − H_i r0|² / Σ w |φ_j − φ_i|² of the mode (≈ 0 smooth, "
        "→ 1 a zero-energy pattern).\n\n| mode | c = 0 (seed) [Hz] | non-affine | c = "
     << kDefaultStabilisation << " [Hz] | non-affine |\n|---|---|---|---|---|\n";
  ModesResult r[2];
  for (int k = 0; k < 2; ++k) {
    spec.stabilisation = k == 0 ? 0.0 : kDefaultStabilisation;
    const PreparedCase pc = prepare_case(spec);
    ModesOptions mo;
    mo.modes = 10;
    r[k] = lowest_frequencies(pc.cm.model, mo);
  }
  for (size_t i = 0; i < 10; ++i) {
    char line[200];
    auto f = [&](int k, bool share) {
      if (i >= r[k].frequencies.size()) return std::string("–");
      char c[32];
      std::snprintf(c, sizeof c, share ? "%.3f" : "%.5g",
                    share ? r[k].non_affine[i] : r[k].frequencies[i]);
      return std::string(c);
    };
    std::snprintf(line, sizeof line, "| %zu | %s | %s | %s | %s |\n", i + 1, f(0, false).c_str(),
                  f(0, true).c_str(), f(1, false).c_str(), f(1, true).c_str());
    md << line;
  }
  std::printf("%s", md.str().c_str());
  std::filesystem::create_directories(a.out_dir);
  write_file_atomic(std::filesystem::path(a.out_dir) / "modes.md", md.str());
  return 0;
}

}  // namespace hmps::studies
