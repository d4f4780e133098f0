// `hmps buckle CASE --out DIR`: linearised buckling load factors and modes of an analysis case.
#include <omp.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <sstream>

#include "analysis/analysis.hpp"
#include "app/commands.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "io/picture.hpp"
#include "solver/buckling.hpp"
#include "solver/kernels.hpp"
#include "solver/newton.hpp"
#include "solver/theory.hpp"

namespace hmps::app {

int run_buckle(const BuckleArgs& a) {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  PreparedCase pc;
  try {
    AnalysisCase spec = load_case(a.case_file);
    spec.solver.strategy = Strategy::newton;  // no time step needed
    pc = prepare_case(spec,
                      a.max_particles > 0 ? a.max_particles : solver::default_particle_limit());
  } catch (const InputError& e) {
    std::fprintf(stderr, "hmps buckle: %s: %s\n", a.case_file.c_str(), e.what());
    return 2;
  }
  if (const std::string err = io::prepare_output_dir(a.out_dir); !err.empty()) {
    std::fprintf(stderr, "hmps buckle: %s\n", err.c_str());
    return 2;
  }
  if (a.threads > 0) omp_set_num_threads(a.threads);
  const Model& m = pc.cm.model;
  BucklingOptions bo;
  bo.modes = a.modes;
  const auto t0 = std::chrono::steady_clock::now();
  // a progress line per Lanczos step (each one multigrid-preconditioned CG solve)
  bo.progress = [&](int done, int total, long cg) {
    const double el = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    std::fprintf(stderr,
                 "hmps buckle: Lanczos step %d/%d, %ld CG iterations, %.1f s/step, ETA %.0f s\n",
                 done, total, cg, el / done, el / done * (total - done));
  };
  const BucklingResult br = linear_buckling(m, bo);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  nlohmann::json s;
  s["case"] = pc.spec.name;
  s["particles"] = m.n - pc.cm.clamp_points;
  if (pc.cm.clamp_points > 0) s["clamp_points"] = pc.cm.clamp_points;
  if (pc.cm.weighted_particles > 0) s["weighted_particles"] = pc.cm.weighted_particles;
  s["stabilisation"] = m.stabilisation;
  s["ok"] = br.ok;
  s["message"] = br.message;
  s["reference_load_N"] = m.load.rowwise().sum().norm();
  s["load_factors"] = br.load_factors;
  std::vector<double> crit;
  for (double l : br.load_factors) crit.push_back(l * m.load.rowwise().sum().norm());
  s["critical_loads_N"] = crit;
  s["cg_iterations"] = br.cg_iterations;
  s["wall_s"] = wall;
  namespace fs = std::filesystem;
  for (size_t k = 0; k < br.modes.size(); ++k) {
    const Eigen::Matrix3Xd& phi = br.modes[k];
    std::vector<VtuField> fields{{"mode", 3, phi.data()}};
    Eigen::VectorXd ind = br.indicator;
    if (k == 0) fields.push_back({"buckling_indicator", 1, ind.data()});
    write_vtu_points(fs::path(a.out_dir) / ("mode_" + std::to_string(k + 1) + ".vtu"), m.X, fields);
    if (k == 0) {
      // picture: the particles displaced along mode 1 (largest displacement a tenth of the
      // body's size), coloured by the buckling indicator
      const double size = (m.X.rowwise().maxCoeff() - m.X.rowwise().minCoeff()).maxCoeff();
      const double peak = phi.colwise().norm().maxCoeff();
      const Eigen::Matrix3Xd x = m.X + (peak > 0 ? 0.1 * size / peak : 0.0) * phi;
      // colour range to the 98th percentile: the loaded layer's local stresses stand out
      std::vector<double> sorted(ind.data(), ind.data() + ind.size());
      std::sort(sorted.begin(), sorted.end());
      PictureOptions po;
      po.lo = 0;
      po.hi = sorted.empty() ? NAN : sorted[sorted.size() * 98 / 100];
      write_file_atomic(fs::path(a.out_dir) / "mode_1_buckling_indicator.png",
                        encode_png(particle_picture(x, ind, m.l0, po)));
    }
  }
  // nonlinear check: the structure with an imperfection load along mode 1, followed in load
  if (br.ok && a.path > 0) {
    const double l1 = br.load_factors[0];
    ImperfectPathOptions po;
    po.to = a.path;
    po.imperfection = a.imperfection;
    po.progress = [&](double lf, double amplitude) {
      std::fprintf(stderr, "hmps buckle: path at %.4f x lambda1, mode-1 amplitude %.4g m\n",
                   lf / l1, amplitude);
    };
    ImperfectPath path = imperfect_path(m, br, po);
    const std::vector<double>&lam = path.load_factor, &amp = path.amplitude, &lat = path.lateral;
    const StaticResult& r = path.result;
    State& st = path.state;
    // the last equilibrium of the path, deformed, with its von Mises stress (VTU and PNG)
    compute_stress(m, st);
    const Eigen::VectorXd vm = von_mises(m, st);
    const Eigen::Matrix3Xd xf = m.X + st.u;
    write_vtu_points(fs::path(a.out_dir) / "path_final.vtu", xf,
                     {{"displacement", 3, st.u.data()}, {"von_mises", 1, vm.data()}});
    write_file_atomic(fs::path(a.out_dir) / "path_final_von_mises.png",
                      encode_png(particle_picture(xf, vm, m.l0)));
    std::ostringstream csv;
    csv << "load_factor,load_over_lambda1,mode1_amplitude_m,lateral_m";
    if (a.elastica_length > 0) csv << ",elastica_lateral_m";
    csv << "\n";
    std::vector<double> el;  // the elastica's lateral tip deflection at the same P / λ1 [m]
    for (size_t k = 0; k < lam.size(); ++k) {
      csv << lam[k] << "," << lam[k] / l1 << "," << amp[k] << "," << lat[k];
      if (a.elastica_length > 0) {
        el.push_back(a.elastica_length * theory::column_elastica(lam[k] / l1).first);
        csv << "," << el.back();
      }
      csv << "\n";
    }
    const double southwell = path.southwell, takeoff = path.takeoff;
    write_file_atomic(fs::path(a.out_dir) / "path.csv", csv.str());
    std::vector<double> ratio;
    for (double l : lam) ratio.push_back(l / l1);
    PlotOptions plot;
    plot.title = pc.spec.name + ": imperfect structure, load against mode-1 amplitude";
    plot.xlabel = "lateral deflection where mode 1 peaks [m]";
    plot.ylabel = "load / linearised critical load";
    std::vector<PlotSeries> curves{{"hmps, geometrically nonlinear", lat, ratio}};
    if (!el.empty()) curves.push_back({"inextensible elastica (clamped-free column)", el, ratio});
    write_file_atomic(fs::path(a.out_dir) / "path.svg", svg_line_plot(curves, plot));
    s["path"] = {
        {"imperfection", a.imperfection},
        {"target_load_factor", a.path * l1},
        {"reached_load_factor", lam.back()},
        {"stop", stop_name(r.stop)},
        {"message", r.message},
        {"southwell_load_factor",
         std::isfinite(southwell) ? nlohmann::json(southwell) : nlohmann::json()},
        {"takeoff_load_factor", std::isnan(takeoff) ? nlohmann::json() : nlohmann::json(takeoff)},
        {"final_amplitude_m", amp.back()},
        {"final_lateral_m", lat.back()},
        {"final_elastica_lateral_m", el.empty() ? nlohmann::json() : nlohmann::json(el.back())},
        {"increments", lam.size() - 1},
        {"wall_s", path.seconds}};
    std::printf(
        "%s: imperfect path to %.4g x lambda1: reached %.4g (%s); Southwell %.5g (%.4g x "
        "lambda1); amplification 10 at %.4g x lambda1; final amplitude %.4g m, lateral "
        "deflection %.4g m\n",
        pc.spec.name.c_str(), a.path, lam.back() / l1, stop_name(r.stop), southwell, southwell / l1,
        takeoff / l1, amp.back(), lat.back());
    if (!el.empty()) {
      std::printf("| P / lambda1 | lateral / L hmps | elastica |\n|---|---|---|\n");
      for (size_t k = 0; k < lam.size(); ++k)
        if (lam[k] > l1)
          std::printf("| %.4f | %.4f | %.4f |\n", lam[k] / l1, lat[k] / a.elastica_length,
                      el[k] / a.elastica_length);
    }
  }
  write_file_atomic(fs::path(a.out_dir) / "summary.json", io::json_text(s, 2) + "\n");
  if (!br.ok) {
    std::fprintf(stderr, "hmps buckle: %s\n", br.message.c_str());
    return 1;
  }
  std::printf("%s: %d particles; load factors", pc.spec.name.c_str(), m.n);
  for (size_t k = 0; k < br.load_factors.size(); ++k)
    std::printf(" %.5g (%.5g N)", br.load_factors[k], crit[k]);
  std::printf("; %ld CG iterations, %.2f s\n", br.cg_iterations, wall);
  return 0;
}

}  // namespace hmps::app
