#include "steps.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <sstream>

#include "checkpoint.hpp"
#include "filter.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "update.hpp"

namespace hmps::formfinding {

namespace fs = std::filesystem;

namespace {

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

InnerOptions inner_options(const Run& run, bool linear) {
  InnerOptions io;
  io.linear = linear;
  io.tolerance = run.settings.inner_tolerance;
  io.stabilisation = run.settings.stabilisation;
  io.fit = run.settings.fit;
  io.mirror = run.options.mirror;
  io.removal_energy = run.settings.removal_energy;
  io.support_release = !run.settings.freeze_supports;
  io.static_solve = run.options.static_solve;
  return io;
}

// the threshold step's settings for the state's target
UpdateOptions update_options(const Run& run, const LoopState& state) {
  UpdateOptions uo;
  uo.target_design = state.target;
  uo.max_addition_ratio = run.settings.max_addition_ratio;
  return uo;
}

std::string history_csv(const std::vector<IterationRecord>& h, const io::Domain& d) {
  std::ostringstream os;
  os.precision(10);
  // units in the column names: J (the loads' work), s; the rest are counts and ratios
  os << "iteration,objective_J";
  for (const auto& lc : d.load_cases) os << ",compliance_" << lc.name << "_J";
  os << ",volume_fraction,particles,removed,added,cleaned,newton,cg,linear,nonlinearity,"
        "build_s,solve_s,update_s,io_s,buckling_factor,buckling_s,rechecks\n";
  for (const IterationRecord& r : h) {
    os << r.iteration << "," << r.objective;
    for (double c : r.compliance) os << "," << c;
    os << "," << r.volume_fraction << "," << r.particles << "," << r.removed << "," << r.added
       << "," << r.cleaned << "," << r.newton << "," << r.cg << "," << (r.linear ? 1 : 0) << ","
       << r.nonlinearity << "," << r.build_s << "," << r.solve_s << "," << r.update_s << ","
       << r.io_s << "," << r.buckling_factor << "," << r.buckling_s << "," << r.rechecks << "\n";
  }
  return os.str();
}

std::string history_svg(const std::vector<IterationRecord>& h) {
  io::PlotSeries obj{"objective / full domain's", {}, {}}, vol{"volume fraction", {}, {}};
  const double c0 = h.empty() ? 1 : h.front().objective;
  for (const IterationRecord& r : h) {
    obj.x.push_back(r.iteration), obj.y.push_back(r.objective / c0);
    vol.x.push_back(r.iteration), vol.y.push_back(r.volume_fraction);
  }
  io::PlotOptions po;
  po.title = "form finding";
  po.xlabel = "iteration";
  po.ylabel = "ratio [-]";
  return io::svg_line_plot({obj, vol}, po);
}

}  // namespace

Run make_run(const io::Domain& domain, const Settings& settings, const Sites& sites,
             const FormFindOptions& options, std::chrono::steady_clock::time_point start) {
  Run run{domain, settings, sites, options, 0, 0, start};
  run.target_final =
      std::max(1L, std::lround(run.settings.target_volume_fraction * double(sites.design_sites)));
  int orbit_max = 1;
  std::vector<int> size(sites.n, 0);
  for (int i = 0; i < sites.n; ++i) orbit_max = std::max(orbit_max, ++size[sites.orbit[i]]);
  run.volume_slack = std::max<long>(orbit_max, std::lround(0.005 * double(sites.design_sites)));
  return run;
}

std::string domain_digest(const io::Domain& d) {
  // FNV-1a (64 bit) of the canonical JSON (keys sorted, no white space): an edit that changes a
  // value changes it, re-indenting or reordering keys does not; an STL body's file counts too
  std::string text = d.document.dump();
  for (const io::Body& b : d.bodies)
    if (b.shape == io::Shape::stl) {
      std::ifstream in(b.stl, std::ios::binary);
      text.append(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    }
  std::uint64_t h = 1469598103934665603ull;
  for (unsigned char ch : text) h = (h ^ ch) * 1099511628211ull;
  char hex[17];
  std::snprintf(hex, sizeof hex, "%016llx", static_cast<unsigned long long>(h));
  return hex;
}

LoopState initial_state(const Run& run) {
  const Sites& s = run.sites;
  LoopState c;
  c.domain_file = fs::absolute(run.domain.file).lexically_normal().string();
  c.domain_digest = domain_digest(run.domain);
  c.sites = s.n;
  c.l0 = s.l0;
  c.linear = run.settings.analysis != InnerAnalysis::nonlinear;
  c.target = solid_design(s, std::vector<std::uint8_t>(s.n, 1));
  c.solid.assign(s.n, 1);
  c.warm_valid.assign(s.n, 1);
  c.pinned = s.frozen;
  c.warm.assign(run.domain.load_cases.size(), Eigen::Matrix3Xd::Zero(3, s.n));
  return c;
}

LoopState resumed_state(const Run& run) {
  LoopState r = load_checkpoint(run.options.out_dir / "checkpoint.bin");
  if (r.sites != run.sites.n || r.l0 != run.sites.l0 ||
      r.warm.size() != run.domain.load_cases.size())
    throw io::InputError("checkpoint", "the checkpoint in " + run.options.out_dir.string() +
                                           " belongs to another domain or spacing");
  if (r.domain_digest != domain_digest(run.domain))
    throw io::InputError("checkpoint", run.domain.file.string() + " was changed since the run in " +
                                           run.options.out_dir.string() +
                                           " started: start a new run (a resumed run must "
                                           "continue the same problem)");
  return r;
}

InnerResult analyse_form(const Run& run, LoopState& state, IterationRecord& rec,
                         InnerCache* cache) {
  InnerResult ir = analyse(run.sites, state.solid, run.domain.material,
                           inner_options(run, state.linear), state.warm, &state.warm_valid, cache);
  rec.newton = ir.newton;
  rec.cg = ir.cg;
  rec.build_s = ir.build_s;
  rec.solve_s = ir.solve_s;
  return ir;
}

bool nonlinearity_check_due(const Settings& settings, const LoopState& state, int k) {
  return settings.analysis == InnerAnalysis::automatic && state.linear &&
         k % settings.nonlinearity_interval == 0;
}

void check_nonlinearity(const Run& run, LoopState& state, IterationRecord& rec, InnerResult& ir,
                        InnerCache* cache) {
  // the nonlinear equilibrium from the linear solution; the check's work counts in this iteration
  std::vector<Eigen::Matrix3Xd> wn = state.warm;
  InnerResult irn = analyse(run.sites, state.solid, run.domain.material, inner_options(run, false),
                            wn, nullptr, cache);
  rec.newton += irn.newton;
  rec.cg += irn.cg;
  rec.build_s += irn.build_s;
  rec.solve_s += irn.solve_s;
  if (!irn.ok) {
    // no nonlinear equilibrium (a limit point below the full load, or Newton stalled): the
    // linear analysis goes on, the record says so (history: inf; summary: the message)
    rec.nonlinearity = INFINITY;
    rec.nonlinear_message = irn.message;
    if (run.options.progress)
      std::fprintf(stderr,
                   "formfind: it %3d  nonlinear check found no equilibrium (%s); the inner "
                   "analysis stays linear\n",
                   rec.iteration, irn.message.c_str());
    return;
  }
  rec.nonlinearity = std::abs(irn.objective - ir.objective) / std::abs(irn.objective);
  if (rec.nonlinearity > run.settings.nonlinearity_tolerance) {
    state.linear = false;
    state.warm = std::move(wn);
    ir = std::move(irn);
  }
}

void buckling_step(const Run& run, LoopState& state, IterationRecord& rec, InnerResult& ir) {
  const Settings& ff = run.settings;
  const Sites& s = run.sites;
  // λ1 and the indicator of the current form (load case 0)
  if (ff.buckling > 0 && rec.iteration % ff.buckling_interval == 0) {
    const BucklingPass bp =
        buckling_pass(s, state.solid, run.domain.material, ff.stabilisation, ff.fit);
    rec.buckling_factor = bp.ok ? bp.load_factor : (bp.compressed ? 0.0 : -1.0);
    rec.buckling_s = bp.seconds;
    if (bp.ok) state.buckling_indicator = bp.indicator;
  }
  add_buckling_sensitivity(run, state, ir);
}

void add_buckling_sensitivity(const Run& run, const LoopState& state, InnerResult& ir) {
  const Settings& ff = run.settings;
  const Sites& s = run.sites;
  // avoid: buckling-prone particles count as if they stored more energy
  if (ff.buckling == 2 && state.buckling_indicator.size() == s.n)
    for (int i = 0; i < s.n; ++i)
      if (state.solid[i])
        ir.sensitivity[i] += ff.buckling_weight * 0.5 * ir.objective * state.buckling_indicator[i];
}

Eigen::VectorXd process_sensitivities(const Run& run, const LoopState& state,
                                      const Eigen::VectorXd& sensitivity) {
  Eigen::VectorXd alpha = filter_sensitivity(run.sites, sensitivity);
  if (run.settings.history_average && state.alpha_prev.size() == run.sites.n)
    alpha = 0.5 * (alpha + state.alpha_prev);
  symmetrize(run.sites, alpha);
  return alpha;
}

double objective_change(const std::vector<IterationRecord>& h, double current) {
  const size_t n = h.size() + 1;
  if (n < 10) return INFINITY;
  auto at = [&](size_t i) { return i + 1 == n ? current : h[i].objective; };
  double a = 0, b = 0;
  for (size_t i = 0; i < 5; ++i) a += at(n - 1 - i), b += at(n - 6 - i);
  return std::abs(a - b) / a;
}

bool is_stationary(const std::vector<IterationRecord>& history, long particles) {
  if (history.size() < 5) return false;
  for (size_t h = history.size() - 5; h < history.size(); ++h)
    if (history[h].removed != 0 || history[h].added != history[h].cleaned ||
        history[h].particles != particles)
      return false;
  return true;
}

StopDecision decide_stop(const StopRule& rule, const std::vector<IterationRecord>& history,
                         const IterationRecord& current, long design) {
  StopDecision d;
  d.change = objective_change(history, current.objective);
  const bool steady = d.change < rule.tolerance;
  if (std::abs(design - rule.target_final) <= rule.volume_slack && steady)
    d.stop = true, d.status = Status::converged;
  else if (is_stationary(history, current.particles) && steady)
    d.stop = true, d.status = Status::stationary;
  else if (current.iteration >= rule.max_iterations)
    d.stop = true, d.status = Status::max_iterations;
  return d;
}

long next_volume_target(long current, long target_final, double evolution_rate) {
  const double vk = double(current);
  return current > target_final ? std::max(target_final, std::lround(vk * (1 - evolution_rate)))
                                : std::min(target_final, std::lround(vk * (1 + evolution_rate)));
}

bool supports_hold(const Sites& s, const std::vector<std::uint8_t>& solid) {
  long n = 0;
  for (int i = 0; i < s.n; ++i) n += solid[i] != 0;
  Eigen::Matrix3Xd x(3, n);
  std::vector<std::uint8_t> fixed(n);
  for (int i = 0, p = 0; i < s.n; ++i)
    if (solid[i]) x.col(p) = s.x.col(i), fixed[p++] = s.fixed[i];
  return solver::free_rigid_motion(x, fixed).empty();
}

std::string update_design(const Run& run, LoopState& state, const Eigen::VectorXd& alpha,
                          IterationRecord& rec, const ThresholdStep* step) {
  state.warm_valid = state.solid;
  UpdateCounts uc;
  if (step)
    state.solid = step->solid, uc = step->counts;
  else
    uc = beso_update(run.sites, alpha, update_options(run, state), state.pinned, state.solid);
  CleanupOptions co;
  co.min_moment_ratio = run.settings.min_moment_ratio;
  co.min_member_size = run.settings.min_member_size;
  const std::vector<std::uint8_t>& before = state.warm_valid;  // the analysed form
  const bool refills = co.min_member_size > 0;
  const std::vector<std::uint8_t> updated = refills ? state.solid : std::vector<std::uint8_t>{};
  CleanupCounts cc = cleanup(run.sites, co, state.pinned, state.solid, &before);
  long refilled = 0;
  if (refills && cc.problem.empty()) {
    // the opening takes what it finds too thin, the update's additions among it: the volume it
    // leaves below the target goes to the best sites that the cleanup keeps
    std::vector<std::uint8_t> refused(run.sites.n, 0);
    for (int i = 0; i < run.sites.n; ++i)
      if (updated[i] && !state.solid[i]) refused[run.sites.orbit[i]] = 1, refused[i] = 1;
    refilled =
        refill(run.sites, alpha, state.target, co, state.pinned, state.solid, refused, &before, cc);
  }
  if (cc.problem.empty() && !supports_hold(run.sites, state.solid)) {
    // the supported particles left no longer hold every rigid-body motion (attachment zones):
    // the supported sites this update removed come back for the rest of the run
    const Sites& s = run.sites;
    std::vector<std::uint8_t> back(s.n, 0);
    for (int i = 0; i < s.n; ++i)
      if (s.fixed[i] && before[i] && !state.solid[i]) back[s.orbit[i]] = 1;
    for (int i = 0; i < s.n; ++i)
      if (back[s.orbit[i]] && before[i]) state.solid[i] = 1, state.pinned[i] = 1;
    add_counts(cc, cleanup(run.sites, co, state.pinned, state.solid, &before));
    if (cc.problem.empty() && !supports_hold(run.sites, state.solid))
      cc.problem =
          "the supported particles of the form no longer hold it (a rigid-body motion "
          "is free); freeze the supports (form_finding.freeze_supports) or add supports";
  }
  rec.removed = uc.removed;
  rec.added = uc.added + refilled;
  rec.cleaned = cc.thin + cc.singular + cc.islands - cc.restored - cc.reconnected;  // net
  return cc.problem;
}

std::string certified_update(const Run& run, LoopState& state, InnerResult& ir,
                             Eigen::VectorXd& alpha, IterationRecord& rec, InnerCache* cache) {
  const double floor = run.settings.decision_tolerance;
  double tol = run.settings.inner_tolerance;
  if (!(floor > 0 && tol > floor * (1 + 1e-9))) return update_design(run, state, alpha, rec);
  // the analysed form and what the update may not touch, from which every trial starts
  const std::vector<std::uint8_t> solid0 = state.solid, pinned0 = state.pinned;
  // what an update decides: the threshold step's picks (the cleanup rules are a function of
  // them), or with a refill, which ranks again after the cleanup, the whole update (the state
  // then holds the last one)
  const bool refills = run.settings.min_member_size > 0;
  struct Decision {
    ThresholdStep step;  // with a refill: the whole update's solid set (counts unused)
    std::vector<std::uint8_t> pinned;
    std::string problem;
    bool operator==(const Decision& o) const {
      return step.solid == o.step.solid && pinned == o.pinned && problem == o.problem;
    }
  };
  auto decide = [&](const Eigen::VectorXd& a) {
    Decision dc{{solid0, {}}, pinned0, ""};
    if (refills) {
      state.solid = solid0, state.pinned = pinned0;
      dc.problem = update_design(run, state, a, rec);
      dc.step.solid = state.solid, dc.pinned = state.pinned;
    } else {
      dc.step.counts =
          beso_update(run.sites, a, update_options(run, state), pinned0, dc.step.solid);
    }
    return dc;
  };
  Decision last = decide(alpha);
  while (tol > floor * (1 + 1e-9)) {
    tol = std::max(floor, tol / 10);
    // the same form a decade tighter, from its solution (every solid site's is valid)
    std::vector<Eigen::Matrix3Xd> warm = state.warm;
    InnerOptions io = inner_options(run, state.linear);
    io.tolerance = tol;
    InnerResult tight = analyse(run.sites, solid0, run.domain.material, io, warm, &solid0, cache);
    rec.newton += tight.newton, rec.cg += tight.cg, ++rec.rechecks;
    rec.build_s += tight.build_s, rec.solve_s += tight.solve_s;
    if (!tight.ok) break;  // no tighter solution (the CG limit): the last decision stands
    state.warm = std::move(warm);
    add_buckling_sensitivity(run, state, tight);
    alpha = process_sensitivities(run, state, tight.sensitivity);
    // the tighter solution is kept: the history (this iteration's stop decision took the first
    // one's objective), the frame, the warm start and the history average use it
    rec.compliance = tight.compliance, rec.objective = tight.objective;
    ir = std::move(tight);
    Decision now = decide(alpha);
    const bool same = now == last;
    last = std::move(now);
    if (same) break;
  }
  if (refills) {
    // the state holds the last decision's update, unless a failed re-solve came after it
    state.solid = last.step.solid, state.pinned = last.pinned;
    return last.problem;
  }
  // the last decision's threshold step, taken with this alpha on the analysed form: the
  // cleanup follows it without a second ranking
  state.solid = solid0, state.pinned = pinned0;
  return update_design(run, state, alpha, rec, &last.step);
}

bool frame_due(const Run& run, int k, bool final) {
  const int every = run.settings.frame_interval;
  return run.write() && ((every > 0 && k % every == 0) || final);
}

void write_frame(const Run& run, LoopState& state, int k, const InnerResult& ir,
                 const Eigen::VectorXd& alpha, bool final) {
  const Sites& s = run.sites;
  // the analysed form: before this iteration's update, or the final one
  const std::vector<std::uint8_t>& shown = final ? state.solid : state.warm_valid;
  std::vector<int> site;
  for (int i = 0; i < s.n; ++i)
    if (shown[i]) site.push_back(i);
  const int n = static_cast<int>(site.size());
  Eigen::Matrix3Xd x(3, n), u(3, n);
  Eigen::VectorXd sens(n), psi(n), vm(n), role(n), buck(n);
  for (int p = 0; p < n; ++p) {
    const int i = site[p];
    x.col(p) = s.x.col(i) + ir.displacement.col(i);  // deformed, as analysis frames
    u.col(p) = ir.displacement.col(i);
    sens[p] = alpha[i];
    psi[p] = ir.sensitivity[i] / std::pow(s.l0, 3);
    vm[p] = ir.von_mises[i];
    role[p] = s.frozen[i] ? (s.role[i] ? 2 : 1) : 0;
    buck[p] = state.buckling_indicator.size() == s.n ? state.buckling_indicator[i] : 0.0;
  }
  // in the domain's length unit (stresses and energy densities in Pa)
  char name[32];
  std::snprintf(name, sizeof(name), "frame_%04d.vtu", k);
  io::write_vtu_points(run.options.out_dir / name, x,
                       {{"displacement", 3, u.data(), true},
                        {"sensitivity", 1, sens.data()},
                        {"energy_density", 1, psi.data()},
                        {"von_mises", 1, vm.data()},
                        {"frozen", 1, role.data()},
                        {"buckling_indicator", 1, buck.data()}},
                       io::length_unit(run.domain.units));
  state.frames.push_back(k);
  std::vector<std::pair<double, std::string>> list;
  for (int f : state.frames) {
    std::snprintf(name, sizeof(name), "frame_%04d.vtu", f);
    list.emplace_back(double(f), name);
  }
  io::write_file_atomic(run.options.out_dir / "form.pvd", io::pvd_collection(list));
}

void write_history(const Run& run, const LoopState& state) {
  io::write_file_atomic(run.options.out_dir / "history.csv",
                        history_csv(state.history, run.domain));
  io::write_file_atomic(run.options.out_dir / "history.svg", history_svg(state.history));
}

void report_progress(const Run& run, const LoopState& state, const IterationRecord& rec,
                     int iterations) {
  const Settings& ff = run.settings;
  const double per = since(run.start) / iterations;
  const double vf = double(solid_design(run.sites, state.solid)) / double(run.sites.design_sites);
  const double left_vol =
      vf > ff.target_volume_fraction + 1e-12
          ? std::log(ff.target_volume_fraction / vf) / std::log(1 - ff.evolution_rate)
          : 0;
  const double eta =
      per * (std::ceil(left_vol) + std::max(0.0, 10.0 - double(state.history.size())));
  std::fprintf(stderr,
               "formfind: it %3d  C/C0 %.4f  vf %.4f  -%ld +%ld (cleanup %ld)  %s %ld Newton"
               " %ld CG  %.2f s/it  ETA >= %.0f s\n",
               rec.iteration, rec.objective / state.solid_objective, vf, rec.removed, rec.added,
               rec.cleaned, rec.linear ? "linear" : "nonlinear", rec.newton, rec.cg, per, eta);
}

std::string stop_message(const Run& run, const StopDecision& d, long design) {
  const Settings& ff = run.settings;
  switch (d.status) {
    case Status::converged:
      return "converged: volume fraction reached and objective change " + std::to_string(d.change) +
             " < " + std::to_string(ff.convergence_tolerance);
    case Status::stationary:
      return "stationary: the cleanup rules remove every addition (min_member_size, "
             "min_moment_ratio); volume fraction " +
             std::to_string(double(design) / double(run.sites.design_sites)) +
             " against the target " + std::to_string(ff.target_volume_fraction) +
             ", objective change " + std::to_string(d.change);
    default:
      return "iteration limit " + std::to_string(ff.max_iterations) + " reached";
  }
}

double thinning_baseline(const Run& run, const LoopState& state) {
  const Sites& s = run.sites;
  InnerOptions io = inner_options(run, state.linear);
  // the form's design material spread uniformly over the design sites: their E and density
  // (so their self-weight) times the design volume fraction; non-design sites and the other
  // loads as they are, so that the baseline has the form's mass
  const long design = solid_design(s, state.solid);
  const double ratio = double(design) / double(s.design_sites);
  io.site_scale.assign(s.n, 1.0);
  for (int i = 0; i < s.n; ++i)
    if (s.role[i] == 0) io.site_scale[i] = ratio;
  io.removal_energy = true;
  std::vector<Eigen::Matrix3Xd> w(run.domain.load_cases.size(), Eigen::Matrix3Xd::Zero(3, s.n));
  const InnerResult b = analyse(s, std::vector<std::uint8_t>(s.n, 1), run.domain.material, io, w);
  return b.ok ? b.objective : NAN;
}

}  // namespace hmps::formfinding
