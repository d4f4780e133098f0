#include "analysis.hpp"

#include <omp.h>
#include <unistd.h>

#include <Eigen/Dense>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>

#include "io/json.hpp"
#include "io/output.hpp"
#include "solver/kernels.hpp"
#include "solver/newton.hpp"

namespace hmps::analysis {

using namespace hmps::io;
using namespace hmps::solver;
using namespace hmps::io;

const char* strategy_name(Strategy s) {
  switch (s) {
    case Strategy::relaxation:
      return "relaxation";
    case Strategy::load_increment:
      return "load_increment";
    case Strategy::newton:
      return "newton";
    case Strategy::fire:
      return "fire";
    case Strategy::adr:
      return "adr";
  }
  return "?";
}

const char* stop_name(Stop s) {
  switch (s) {
    case Stop::converged:
      return "converged";
    case Stop::step_limit:
      return "step_limit";
    case Stop::diverged:
      return "diverged";
  }
  return "?";
}

PreparedCase prepare_case(const AnalysisCase& spec, double max_particles) {
  PreparedCase pc;
  pc.spec = spec;
  pc.cm = build_case_model(spec, max_particles);
  const Model& m = pc.cm.model;
  if (spec.solver.strategy == Strategy::newton) return pc;  // no time step needed
  pc.spectrum = estimate_spectrum(m);
  const double c = p_wave_speed(m.material);
  if (spec.solver.nu) {
    pc.nu = *spec.solver.nu;
  } else {
    // β = ν dt / l0² fixed: iterate α ↔ ν to the joint fixed point
    double alpha = kDefaultAlphaFraction * alpha_limit(m, pc.spectrum, 0.0);
    if (spec.solver.alpha) alpha = *spec.solver.alpha;
    for (int it = 0; it < 50; ++it) {
      pc.nu = kDefaultBeta * m.l0 * m.l0 / (alpha * m.l0 / c);
      if (spec.solver.alpha) break;
      alpha = kDefaultAlphaFraction * alpha_limit(m, pc.spectrum, pc.nu);
    }
  }
  pc.alpha_max = alpha_limit(m, pc.spectrum, pc.nu);
  pc.alpha = spec.solver.alpha ? *spec.solver.alpha : kDefaultAlphaFraction * pc.alpha_max;
  if (pc.alpha > pc.alpha_max) {
    std::ostringstream os;
    os << "alpha = " << pc.alpha << " exceeds the stability limit " << pc.alpha_max
       << " of symplectic Euler for this model (re/l0 = " << spec.re_factor << ", viscosity "
       << pc.nu << " m^2/s); use alpha <= " << pc.alpha_max;
    throw InputError("/solver/alpha", os.str());
  }
  pc.dt = pc.alpha * m.l0 / c;
  // default ramp: 10 transits of the slowest (shear) wave over the body's largest extent
  pc.ramp_time = spec.solver.ramp_time;
  if (spec.solver.strategy == Strategy::load_increment && pc.ramp_time <= 0) {
    const double extent = (m.X.rowwise().maxCoeff() - m.X.rowwise().minCoeff()).maxCoeff() + m.l0;
    const double cs = std::sqrt(m.mu / m.material.density);
    pc.ramp_time = 10 * extent / cs;
  }
  return pc;
}

std::vector<double> evaluate_probes(const PreparedCase& pc, const State& st) {
  std::vector<double> out;
  for (size_t k = 0; k < pc.spec.output.probes.size(); ++k) {
    const ProbeSpec& p = pc.spec.output.probes[k];
    double sum = 0;
    const auto& sel = pc.cm.probe_particles[k];
    for (int i : sel) {
      if (p.quantity == ProbeSpec::Quantity::displacement) {
        sum += st.u(p.row, i);
      } else {
        sum += cauchy_at(pc.cm.model, st, i)(p.row, p.col);
      }
    }
    out.push_back(sum / static_cast<double>(sel.size()));
  }
  return out;
}

namespace {

void write_frame_vtu(const std::filesystem::path& file, const Model& m, State& st) {
  compute_stress(m, st);  // stresses consistent with the current displacement
  const Eigen::VectorXd vm = von_mises(m, st);
  const TensorField sig = cauchy_stress(m, st);
  const Eigen::VectorXd hg = hourglass_indicator(m, st);
  const Eigen::VectorXd det = deformation_determinant(m, st);
  Eigen::VectorXd fixed(m.n);
  for (int i = 0; i < m.n; ++i) fixed[i] = m.fixed[i];
  const Eigen::Matrix3Xd x = m.X + st.u;
  // a static state has no velocities: at rest
  const bool moving = st.v.cols() == m.n;
  const Eigen::Matrix3Xd rest = moving ? Eigen::Matrix3Xd() : Eigen::Matrix3Xd::Zero(3, m.n);
  std::vector<VtuField> fields = {
      {"displacement", 3, st.u.data()}, {"velocity", 3, moving ? st.v.data() : rest.data()},
      {"von_mises", 1, vm.data()},      {"stress", 9, sig.data()},
      {"det_F", 1, det.data()},         {"hourglass", 1, hg.data()},
      {"fixed", 1, fixed.data()},       {"load", 3, m.load.data()}};
  // the stiffness factors where some differ from 1: volume weights at unaligned faces, 0 at
  // a face clamp's points
  if (!m.scale.empty()) fields.push_back({"weight", 1, m.scale.data()});
  write_vtu_points(file, x, fields);
}

}  // namespace

AnalysisResult run_analysis(const PreparedCase& pc, const RunOptions& ro) {
  const Model& m = pc.cm.model;
  AnalysisResult res;
  res.threads = ro.threads > 0               ? ro.threads
                : pc.spec.solver.threads > 0 ? pc.spec.solver.threads
                                             : omp_get_num_procs();
  omp_set_num_threads(res.threads);
  for (const auto& p : pc.spec.output.probes) res.probe_names.push_back(p.name);

  DynamicOptions so;
  so.strategy = pc.spec.solver.strategy;
  so.dt = pc.dt;
  so.nu = pc.nu;
  so.tolerance = pc.spec.solver.tolerance;
  so.max_steps = pc.spec.solver.max_steps;
  so.ramp_time = pc.ramp_time;

  const bool files = !ro.out_dir.empty();
  std::ostringstream csv;
  csv << std::setprecision(10)
      << "step,time,load_scale,kinetic,elastic,external_work,residual,kinetic_ratio,min_det";
  for (const auto& n : res.probe_names) csv << "," << n;
  csv << "\n";
  std::vector<std::pair<double, std::string>> frames;
  auto write_frame = [&](State& st) {
    const std::string name = "frame_" + std::to_string(st.step) + ".vtu";
    write_frame_vtu(ro.out_dir / name, m, st);
    frames.emplace_back(st.time, name);
  };

  State st = make_state(m, so.strategy == Strategy::newton ? Motion::statics : Motion::dynamic);
  const auto t0 = std::chrono::steady_clock::now();
  auto last_print = t0;
  double last_measure = 1, last_measure_step = 0, rate = 0;
  const bool tty = ro.progress && isatty(2);
  const long hist = pc.spec.output.history_interval;
  const long vtu = pc.spec.output.vtu_interval;
  auto observer = [&](const StepInfo& info, const State& s) {
    if (info.step % hist == 0 || info.step == 1) {
      const std::vector<double> pv = evaluate_probes(pc, s);
      csv << info.step << "," << info.time << "," << info.load_scale << "," << info.kinetic << ","
          << info.elastic << "," << info.external_work << "," << info.residual << ","
          << info.kinetic_ratio << "," << info.min_det;
      for (double v : pv) csv << "," << v;
      csv << "\n";
      if (ro.keep_history) res.history.push_back({info, pv});
      if (ro.on_step && so.strategy != Strategy::newton && !ro.on_step(info)) return false;
    }
    if (files && vtu > 0 && info.step % vtu == 0) write_frame(const_cast<State&>(s));
    if (tty && info.step % 64 == 0) {
      const auto now = std::chrono::steady_clock::now();
      if (std::chrono::duration<double>(now - last_print).count() > 0.5) {
        const double el = std::chrono::duration<double>(now - t0).count();
        const double measure = std::max(info.residual, info.kinetic_ratio);
        // convergence rate from the decay of the measure since the last line
        if (measure > 0 && last_measure > 0 && info.step > last_measure_step)
          rate = 0.7 * rate + 0.3 * std::max(0.0, std::log(last_measure / measure) /
                                                      (info.step - last_measure_step));
        last_measure = measure, last_measure_step = info.step;
        const double sps = info.step / el;
        double eta = (so.max_steps - info.step) / sps;
        if (rate > 0 && info.load_scale >= 1)
          eta = std::min(eta, std::log(measure / so.tolerance) / rate / sps);
        std::fprintf(stderr,
                     "\r%s: step %ld  %.0f steps/s  residual %.2e  kinetic %.2e  ETA %.0f s   ",
                     pc.spec.name.c_str(), info.step, sps, info.residual, info.kinetic_ratio,
                     std::max(0.0, eta));
        last_print = now;
      }
    }
    return true;
  };
  if (so.strategy == Strategy::newton) {
    NewtonOptions no;
    no.tolerance = so.tolerance;
    no.preconditioner = pc.spec.solver.preconditioner;
    no.multigrid.cycle = pc.spec.solver.multigrid_cycle;
    NewtonStats stats;
    res.solve =
        ro.static_solve ? ro.static_solve(m, st, no, &stats) : solve_newton(m, st, no, &stats);
    res.cg_iterations = stats.cg_iterations;
    observer(res.solve.last, st);
    if (ro.on_step) ro.on_step(res.solve.last);
  } else {
    res.solve = solve_dynamic(m, st, so, observer);
  }
  res.wall_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (tty) std::fprintf(stderr, "\n");

  compute_stress(m, st);
  res.probes = evaluate_probes(pc, st);
  res.compliance = (m.load.array() * st.u.array()).sum();
  if (ro.keep_fields) {
    res.positions = m.X;
    res.displacement = st.u;
    res.von_mises = von_mises(m, st);
    res.stress = cauchy_stress(m, st);
    res.det_F = deformation_determinant(m, st);
  }
  if (ro.keep_history && (res.history.empty() || res.history.back().info.step != st.step))
    res.history.push_back({res.solve.last, res.probes});
  if (!files) return res;

  write_frame(st);
  write_file_atomic(ro.out_dir / "particles.pvd", pvd_collection(frames));
  write_file_atomic(ro.out_dir / "history.csv", csv.str());
  nlohmann::json s;
  s["case"] = pc.spec.name;
  s["file"] = pc.spec.file.string();
  s["particles"] = m.n - pc.cm.clamp_points;
  if (pc.cm.clamp_points > 0) s["clamp_points"] = pc.cm.clamp_points;
  if (pc.cm.weighted_particles > 0) s["weighted_particles"] = pc.cm.weighted_particles;
  s["neighbor_entries"] = m.entries();
  s["l0"] = m.l0;
  s["re"] = m.re;
  s["strategy"] = strategy_name(pc.spec.solver.strategy);
  s["cg_iterations"] = res.cg_iterations;
  s["alpha"] = pc.alpha;
  s["alpha_limit"] = pc.alpha_max;
  s["dt"] = pc.dt;
  s["viscosity"] = pc.nu;
  s["ramp_time"] = pc.ramp_time;
  s["tolerance"] = so.tolerance;
  s["stop"] = stop_name(res.solve.stop);
  s["message"] = res.solve.message;
  s["steps"] = st.step;
  s["simulated_time"] = st.time;
  s["wall_s"] = res.wall_s;
  s["threads"] = res.threads;
  if (ro.ranks > 1) s["ranks"] = ro.ranks;
  s["residual"] = res.solve.last.residual;
  s["kinetic_ratio"] = res.solve.last.kinetic_ratio;
  s["min_det_F"] = res.solve.last.min_det;
  s["compliance_J"] = res.compliance;  // f_ext · u, the loads' work at full load
  for (size_t k = 0; k < res.probes.size(); ++k) s["probes"][res.probe_names[k]] = res.probes[k];
  write_file_atomic(ro.out_dir / "summary.json", io::json_text(s, 2) + "\n");
  return res;
}

}  // namespace hmps::analysis
