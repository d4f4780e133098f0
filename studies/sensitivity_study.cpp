// `hmps verify --sensitivity-study`: the form finder's sensitivities against the true compliance
// increase of removing one particle (a re-solve without it), on the full demo domain and on a
// perforated form of it. By the minimum of the potential energy, removing particle i raises the
// compliance by at least twice the energy it takes out at fixed displacements, which is the
// removal energy R_i; the particle's own strain energy V ψ_i misses its neighbours' share.
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <numeric>
#include <random>
#include <sstream>

#include "formfinding/formfind.hpp"
#include "formfinding/inner.hpp"
#include "formfinding/settings.hpp"
#include "geometry/voxelize.hpp"
#include "io/domain_format.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "studies/studies.hpp"

namespace hmps::studies {

namespace {

using namespace hmps::formfinding;

// Spearman rank correlation of two samples
double spearman(const std::vector<double>& a, const std::vector<double>& b) {
  auto ranks = [](const std::vector<double>& v) {
    std::vector<int> idx(v.size());
    std::iota(idx.begin(), idx.end(), 0);
    std::sort(idx.begin(), idx.end(), [&](int p, int q) { return v[p] < v[q]; });
    std::vector<double> r(v.size());
    for (size_t k = 0; k < idx.size(); ++k) r[idx[k]] = double(k);
    return r;
  };
  const std::vector<double> ra = ranks(a), rb = ranks(b);
  const double n = double(a.size()), mean = (n - 1) / 2;
  double sab = 0, saa = 0, sbb = 0;
  for (size_t k = 0; k < a.size(); ++k) {
    sab += (ra[k] - mean) * (rb[k] - mean);
    saa += (ra[k] - mean) * (ra[k] - mean);
    sbb += (rb[k] - mean) * (rb[k] - mean);
  }
  return sab / std::sqrt(saa * sbb);
}

double quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<size_t>(std::lround(q * double(v.size() - 1)))];
}

}  // namespace

int run_sensitivity_study(const VerifyOptions& a) {
  namespace fs = std::filesystem;
  if (a.threads > 0) omp_set_num_threads(a.threads);
  const io::Domain d =
      io::load_domain(fs::path(a.cases_dir) / "domains" / "cantilever_2x1x1_demo.json");
  const Settings settings = read_settings(d);
  std::ostringstream md;
  md << "Sensitivity against the compliance increase ΔC of removing one particle (re-solved, "
        "linear, tolerance 1e-10), demo cantilever domain (32 × 16 × 16), 40 random movable "
        "particles per form (2R above 1e-6 C); R = removal energy (the default sensitivity), Vψ = "
        "own strain "
        "energy. Theory: ΔC ≥ 2R.\n\n"
        "| form | particles | ΔC / 2R: min, median, max | ΔC / 2Vψ: min, median, max | rank "
        "correlation with ΔC: R, Vψ | ΔC ≥ 2R (1e-9) |\n|---|---|---|---|---|---|\n";
  nlohmann::json rows = nlohmann::json::array();
  for (const double vf : {1.0, 0.3}) {
    // the form: the full domain, or a form-finding run's at volume fraction vf
    std::vector<std::uint8_t> solid;
    std::shared_ptr<const Sites> sp;
    if (vf < 1) {
      Settings sv = settings;
      sv.target_volume_fraction = vf;
      const FormFindResult r = form_find(d, sv, FormFindOptions{});
      solid = r.solid;
      sp = r.sites;
    } else {
      sp = std::make_shared<const Sites>(make_sites(d, settings, geometry::voxelize(d), 2.1));
      solid.assign(sp->n, 1);
    }
    const Sites& s = *sp;
    InnerOptions io;
    io.linear = true;
    io.tolerance = 1e-10;
    io.stabilisation = settings.stabilisation;
    std::vector<Eigen::Matrix3Xd> w(s.loads.size(), Eigen::Matrix3Xd::Zero(3, s.n));
    std::vector<Eigen::Matrix3Xd> w0 = w;
    const InnerResult base = analyse(s, solid, d.material, io, w0);
    io.removal_energy = false;
    std::vector<Eigen::Matrix3Xd> w1 = w;
    const InnerResult own = analyse(s, solid, d.material, io, w1);
    io.removal_energy = true;
    if (!base.ok || !own.ok) {
      std::fprintf(stderr, "hmps verify: sensitivity study: %s\n", base.message.c_str());
      return 1;
    }
    std::vector<int> cand;
    for (int i = 0; i < s.n; ++i)
      if (solid[i] && !s.frozen[i]) cand.push_back(i);
    std::mt19937 rng(3);
    std::shuffle(cand.begin(), cand.end(), rng);
    std::vector<double> dc, r2, v2, qr, qv;
    int bound = 0;
    for (int i : cand) {
      if (dc.size() >= 40) break;
      std::vector<std::uint8_t> t = solid;
      t[i] = 0;
      std::vector<Eigen::Matrix3Xd> wt = w0;
      const InnerResult r = analyse(s, t, d.material, io, wt);
      if (!r.ok) continue;  // a neighbour left with a singular moment matrix
      const double delta = r.objective - base.objective;
      const double R = 2 * base.sensitivity[i], V = 2 * own.sensitivity[i];
      // nearly unloaded particles (2R below 1e-6 C) have ratios of round-off
      if (std::abs(R) < 1e-6 * base.objective) continue;
      dc.push_back(delta), r2.push_back(R), v2.push_back(V);
      qr.push_back(delta / R), qv.push_back(delta / V);
      bound += delta >= R - 1e-9 * base.objective;
    }
    char line[512];
    std::snprintf(line, sizeof line,
                  "| %s | %d | %.2f, %.2f, %.2f | %.2f, %.2f, %.2f | %.3f, %.3f | %d of %zu |\n",
                  vf < 1 ? "form at vf 0.3" : "full domain", base.particles, quantile(qr, 0),
                  quantile(qr, 0.5), quantile(qr, 1), quantile(qv, 0), quantile(qv, 0.5),
                  quantile(qv, 1), spearman(dc, r2), spearman(dc, v2), bound, dc.size());
    md << line;
    rows.push_back({{"form", vf < 1 ? "vf 0.3" : "full"},
                    {"particles", base.particles},
                    {"samples", dc.size()},
                    {"delta_c_over_2r", qr},
                    {"delta_c_over_2vpsi", qv},
                    {"rank_correlation_r", spearman(dc, r2)},
                    {"rank_correlation_vpsi", spearman(dc, v2)},
                    {"bound_holds", bound}});
  }
  std::printf("%s", md.str().c_str());
  fs::create_directories(a.out_dir);
  io::write_file_atomic(fs::path(a.out_dir) / "sensitivity.md", md.str());
  if (!a.json_file.empty()) io::write_file_atomic(a.json_file, io::json_text(rows, 2) + "\n");
  return 0;
}

}  // namespace hmps::studies
