#include "formfind.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "checkpoint.hpp"
#include "geometry/voxelize.hpp"
#include "inner.hpp"
#include "solver/json_reader.hpp"
#include "solver/output.hpp"
#include "update.hpp"

namespace hmps::formfinding {

namespace fs = std::filesystem;

RunTotals run_totals(const std::vector<IterationRecord>& history) {
  RunTotals t;
  for (const IterationRecord& h : history) {
    t.build_s += h.build_s, t.solve_s += h.solve_s, t.update_s += h.update_s, t.io_s += h.io_s;
    t.newton += h.newton, t.cg += h.cg, t.linear += h.linear;
    t.solves += 1 + (h.nonlinearity >= 0);  // inf (a check without equilibrium) counts too
  }
  return t;
}

bool is_stationary(const std::vector<IterationRecord>& history, long particles) {
  if (history.size() < 5) return false;
  for (size_t h = history.size() - 5; h < history.size(); ++h)
    if (history[h].removed != 0 || history[h].added != history[h].cleaned ||
        history[h].particles != particles)
      return false;
  return true;
}

const char* status_name(Status s) {
  switch (s) {
    case Status::converged:
      return "converged";
    case Status::stationary:
      return "stationary";
    case Status::max_iterations:
      return "max_iterations";
    case Status::interrupted:
      return "interrupted";
    case Status::failed:
      return "failed";
  }
  return "?";
}

namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// relative change of the objective's sum over the last 5 iterations (the earlier ones in h, then
// `current`) against the 5 before
double objective_change(const std::vector<IterationRecord>& h, double current) {
  const size_t n = h.size() + 1;
  if (n < 10) return INFINITY;
  auto at = [&](size_t i) { return i + 1 == n ? current : h[i].objective; };
  double a = 0, b = 0;
  for (size_t i = 0; i < 5; ++i) a += at(n - 1 - i), b += at(n - 6 - i);
  return std::abs(a - b) / a;
}

std::string history_csv(const std::vector<IterationRecord>& h, const geometry::Domain& d) {
  std::ostringstream os;
  os.precision(10);
  os << "iteration,objective";
  for (const auto& lc : d.load_cases) os << ",compliance_" << lc.name;
  os << ",volume_fraction,particles,removed,added,cleaned,newton,cg,linear,nonlinearity,"
        "build_s,solve_s,update_s,io_s,buckling_factor,buckling_s\n";
  for (const IterationRecord& r : h) {
    os << r.iteration << "," << r.objective;
    for (double c : r.compliance) os << "," << c;
    os << "," << r.volume_fraction << "," << r.particles << "," << r.removed << "," << r.added
       << "," << r.cleaned << "," << r.newton << "," << r.cg << "," << (r.linear ? 1 : 0) << ","
       << r.nonlinearity << "," << r.build_s << "," << r.solve_s << "," << r.update_s << ","
       << r.io_s << "," << r.buckling_factor << "," << r.buckling_s << "\n";
  }
  return os.str();
}

std::string history_svg(const std::vector<IterationRecord>& h) {
  solver::PlotSeries obj{"objective / full domain's", {}, {}}, vol{"volume fraction", {}, {}};
  const double c0 = h.empty() ? 1 : h.front().objective;
  for (const IterationRecord& r : h) {
    obj.x.push_back(r.iteration), obj.y.push_back(r.objective / c0);
    vol.x.push_back(r.iteration), vol.y.push_back(r.volume_fraction);
  }
  solver::PlotOptions po;
  po.title = "form finding";
  po.xlabel = "iteration";
  po.ylabel = "ratio [-]";
  return solver::svg_line_plot({obj, vol}, po);
}

}  // namespace

FormFindResult form_find(const geometry::Domain& d, const FormFindOptions& o) {
  const auto t_start = Clock::now();
  const geometry::FormFindingSettings& ff = d.form_finding;
  if (d.load_cases.empty())
    throw solver::InputError("/load_cases", "form finding needs a load case");
  if (d.supports.empty()) throw solver::InputError("/supports", "form finding needs a support");
  const geometry::ParticleSet ps = geometry::voxelize(d);
  FormFindResult res;
  res.sites = std::make_shared<const Sites>(make_sites(d, ps, o.re_factor, ff.filter_radius));
  const Sites& s = *res.sites;
  if (s.design_sites == 0) throw solver::InputError("/bodies", "the domain has no design particle");
  const int cases = static_cast<int>(d.load_cases.size());
  const bool write = !o.out_dir.empty();
  const fs::path ckpt = o.out_dir / "checkpoint.bin";
  if (write) fs::create_directories(o.out_dir);

  // loop state
  Checkpoint c;
  c.domain_file = fs::absolute(d.file).lexically_normal().string();
  c.sites = s.n;
  c.l0 = s.l0;
  c.linear = ff.analysis != geometry::InnerAnalysis::nonlinear;
  c.target = solid_design(s, std::vector<std::uint8_t>(s.n, 1));
  c.solid.assign(s.n, 1);
  c.warm_valid.assign(s.n, 1);
  c.pinned = s.frozen;
  c.warm.assign(cases, Eigen::Matrix3Xd::Zero(3, s.n));
  if (o.resume) {
    Checkpoint r = load_checkpoint(ckpt);
    if (r.sites != s.n || r.l0 != s.l0 || static_cast<int>(r.warm.size()) != cases)
      throw solver::InputError("checkpoint", "the checkpoint in " + o.out_dir.string() +
                                                 " belongs to another domain or spacing");
    c = std::move(r);
  }
  const long target_final =
      std::max(1L, std::lround(ff.target_volume_fraction * double(s.design_sites)));
  int orbit_max = 1;
  {
    std::vector<int> size(s.n, 0);
    for (int i = 0; i < s.n; ++i) orbit_max = std::max(orbit_max, ++size[s.orbit[i]]);
  }

  auto finish = [&](Status st, const std::string& msg) {
    c.done = true;
    c.status = static_cast<int>(st);
    c.message = msg;
    if (write) save_checkpoint(ckpt, c);
  };

  int iterations_this_call = 0;
  InnerCache cache;  // the last inner model: unchanged rows are reused (incremental update)
  while (!c.done) {
    const int k = c.next_iteration;
    IterationRecord rec;
    rec.iteration = k;
    // inner analysis of the current form
    InnerOptions io;
    io.linear = c.linear;
    io.tolerance = ff.inner_tolerance;
    io.stabilisation = ff.stabilisation;
    io.mirror = o.mirror;
    io.removal_energy = ff.removal_energy;
    InnerResult ir = analyse(s, c.solid, d.material, io, c.warm, &c.warm_valid,
                             o.incremental ? &cache : nullptr);
    if (!ir.ok) {
      finish(Status::failed, "iteration " + std::to_string(k) + ": " + ir.message);
      break;
    }
    rec.newton = ir.newton;
    rec.cg = ir.cg;
    rec.build_s = ir.build_s;
    rec.solve_s = ir.solve_s;
    if (ff.analysis == geometry::InnerAnalysis::automatic && c.linear &&
        k % ff.nonlinearity_interval == 0) {
      // measure the nonlinearity: the nonlinear equilibrium from the linear solution
      std::vector<Eigen::Matrix3Xd> wn = c.warm;
      InnerOptions nl = io;
      nl.linear = false;
      InnerResult irn =
          analyse(s, c.solid, d.material, nl, wn, nullptr, o.incremental ? &cache : nullptr);
      // the check's work counts in this iteration
      rec.newton += irn.newton;
      rec.cg += irn.cg;
      rec.build_s += irn.build_s;
      rec.solve_s += irn.solve_s;
      if (!irn.ok) {
        // no nonlinear equilibrium (a limit point below the full load, or Newton stalled): the
        // linear analysis goes on, the record says so (history: inf; summary: the message)
        rec.nonlinearity = INFINITY;
        rec.nonlinear_message = irn.message;
        if (o.progress)
          std::fprintf(stderr,
                       "formfind: it %3d  nonlinear check found no equilibrium (%s); the inner "
                       "analysis stays linear\n",
                       k, irn.message.c_str());
      } else {
        rec.nonlinearity = std::abs(irn.objective - ir.objective) / std::abs(irn.objective);
      }
      if (irn.ok && rec.nonlinearity > ff.nonlinearity_tolerance) {
        c.linear = false;
        c.warm = std::move(wn);
        ir = std::move(irn);
      }
    }
    rec.linear = c.linear;
    rec.compliance = ir.compliance;
    rec.objective = ir.objective;
    rec.particles = ir.particles;
    res.mirrored = ir.mirrored;
    res.solved_particles = ir.solved;
    const long design_now = solid_design(s, c.solid);
    rec.volume_fraction = double(design_now) / double(s.design_sites);
    if (k == 0) c.solid_objective = ir.objective;

    // buckling pass: λ1 and the indicator of the current form (load case 0)
    if (ff.buckling > 0 && k % ff.buckling_interval == 0) {
      const BucklingPass bp = buckling_pass(s, c.solid, d.material, ff.stabilisation);
      rec.buckling_factor = bp.ok ? bp.load_factor : (bp.compressed ? 0.0 : -1.0);
      rec.buckling_s = bp.seconds;
      if (bp.ok) c.buckling_indicator = bp.indicator;
    }
    // avoid: buckling-prone particles count as if they stored more energy
    if (ff.buckling == 2 && c.buckling_indicator.size() == s.n)
      for (int i = 0; i < s.n; ++i)
        if (c.solid[i])
          ir.sensitivity[i] += ff.buckling_weight * 0.5 * ir.objective * c.buckling_indicator[i];

    // sensitivity: filter, symmetrise, average with the previous iteration's
    const auto t_up = Clock::now();
    Eigen::VectorXd alpha = filter_sensitivity(s, ir.sensitivity);
    if (ff.history_average && c.alpha_prev.size() == s.n) alpha = 0.5 * (alpha + c.alpha_prev);
    symmetrize(s, alpha);

    // stop tests on the analysed form (it is the result)
    // the volume counts as reached within half a percent of the design sites (the cleanup after
    // an update may take a few more than the target; the next update adds them back)
    const long slack = std::max<long>(orbit_max, std::lround(0.005 * double(s.design_sites)));
    const bool volume_reached = std::abs(design_now - target_final) <= slack;
    const double change = objective_change(c.history, rec.objective);
    Status stop = Status::converged;
    bool stopping = false;
    const bool stationary = is_stationary(c.history, rec.particles);
    if (volume_reached && change < ff.convergence_tolerance)
      stopping = true;
    else if (stationary && change < ff.convergence_tolerance)
      stopping = true, stop = Status::stationary;
    else if (k >= ff.max_iterations)
      stopping = true, stop = Status::max_iterations;

    if (!stopping) {
      // next volume: V_{k+1} = max(V*, V_k (1 − ER)) (or up to V* when below it)
      const double vk = double(c.target);
      c.target = c.target > target_final
                     ? std::max(target_final, std::lround(vk * (1 - ff.evolution_rate)))
                     : std::min(target_final, std::lround(vk * (1 + ff.evolution_rate)));
      c.warm_valid = c.solid;
      UpdateOptions uo;
      uo.target_design = c.target;
      uo.max_addition_ratio = ff.max_addition_ratio;
      const UpdateCounts uc = beso_update(s, alpha, uo, c.pinned, c.solid);
      CleanupOptions co;
      co.min_moment_ratio = ff.min_moment_ratio;
      co.min_member_size = ff.min_member_size;
      const CleanupCounts cc = cleanup(s, co, c.pinned, c.solid);
      rec.removed = uc.removed;
      rec.added = uc.added;
      rec.cleaned = cc.thin + cc.singular + cc.islands - cc.restored;  // net
      if (!cc.problem.empty()) {
        c.history.push_back(rec);
        finish(Status::failed, "iteration " + std::to_string(k) + ": " + cc.problem);
        break;
      }
      c.alpha_prev = alpha;
    }
    rec.update_s = since(t_up);

    // outputs of this iteration
    const auto t_io = Clock::now();
    const bool frame = write && ((ff.frame_interval > 0 && k % ff.frame_interval == 0) || stopping);
    if (frame) {
      // the analysed form (before this iteration's update)
      const std::vector<std::uint8_t>& shown = stopping ? c.solid : c.warm_valid;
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
        buck[p] = c.buckling_indicator.size() == s.n ? c.buckling_indicator[i] : 0.0;
      }
      const std::string vtu = solver::vtu_points(x, {{"displacement", 3, u.data()},
                                                     {"sensitivity", 1, sens.data()},
                                                     {"energy_density", 1, psi.data()},
                                                     {"von_mises", 1, vm.data()},
                                                     {"frozen", 1, role.data()},
                                                     {"buckling_indicator", 1, buck.data()}});
      char name[32];
      std::snprintf(name, sizeof(name), "frame_%04d.vtu", k);
      solver::write_file_atomic(o.out_dir / name, vtu);
      c.frames.push_back(k);
      std::vector<std::pair<double, std::string>> list;
      for (int f : c.frames) {
        std::snprintf(name, sizeof(name), "frame_%04d.vtu", f);
        list.emplace_back(double(f), name);
      }
      solver::write_file_atomic(o.out_dir / "form.pvd", solver::pvd_collection(list));
    }
    rec.io_s = since(t_io);
    c.history.push_back(rec);
    c.next_iteration = k + 1;
    if (write) {
      solver::write_file_atomic(o.out_dir / "history.csv", history_csv(c.history, d));
      solver::write_file_atomic(o.out_dir / "history.svg", history_svg(c.history));
    }
    ++iterations_this_call;
    if (o.progress) {
      const double per = since(t_start) / iterations_this_call;
      const double vf = double(solid_design(s, c.solid)) / double(s.design_sites);
      const double left_vol =
          vf > ff.target_volume_fraction + 1e-12
              ? std::log(ff.target_volume_fraction / vf) / std::log(1 - ff.evolution_rate)
              : 0;
      const double eta =
          per * (std::ceil(left_vol) + std::max(0.0, 10.0 - double(c.history.size())));
      std::fprintf(stderr,
                   "formfind: it %3d  C/C0 %.4f  vf %.4f  -%ld +%ld (cleanup %ld)  %s %ld Newton"
                   " %ld CG  %.2f s/it  ETA >= %.0f s\n",
                   k, rec.objective / c.solid_objective, vf, rec.removed, rec.added, rec.cleaned,
                   rec.linear ? "linear" : "nonlinear", rec.newton, rec.cg, per, eta);
    }
    if (stopping) {
      const double vf_now = double(design_now) / double(s.design_sites);
      finish(stop, stop == Status::converged
                       ? "converged: volume fraction reached and objective change " +
                             std::to_string(change) + " < " +
                             std::to_string(ff.convergence_tolerance)
                   : stop == Status::stationary
                       ? "stationary: the cleanup rules remove every addition (min_member_size, "
                         "min_moment_ratio); volume fraction " +
                             std::to_string(vf_now) + " against the target " +
                             std::to_string(ff.target_volume_fraction) + ", objective change " +
                             std::to_string(change)
                       : "iteration limit " + std::to_string(ff.max_iterations) + " reached");
      break;
    }
    if (write) save_checkpoint(ckpt, c);
    if ((o.interrupt && o.interrupt->load()) ||
        (o.stop_after > 0 && iterations_this_call >= o.stop_after)) {
      res.status = Status::interrupted;
      res.message = "interrupted after iteration " + std::to_string(k) +
                    "; continue with --resume " + o.out_dir.string();
      res.history = c.history;
      res.solid = c.solid;
      res.wall_s = since(t_start);
      return res;
    }
  }

  res.status = static_cast<Status>(c.status);
  res.message = c.message;
  res.history = c.history;
  res.solid = c.solid;
  res.solid_objective = c.solid_objective;
  res.linear = c.linear;
  res.wall_s = since(t_start);
  if (res.status == Status::failed) return res;
  res.final_objective = c.history.back().objective;
  long n = 0;
  for (auto v : c.solid) n += v;
  res.particles.resize(3, n);
  for (int i = 0, p = 0; i < s.n; ++i)
    if (c.solid[i]) res.particles.col(p++) = s.x.col(i);
  // equal-mass uniform thinning: the full domain with E scaled by the particle-count ratio
  {
    InnerOptions io;
    io.linear = c.linear;
    io.tolerance = ff.inner_tolerance;
    io.stiffness_scale = double(n) / double(s.n);
    io.stabilisation = ff.stabilisation;
    io.mirror = o.mirror;
    std::vector<Eigen::Matrix3Xd> w(cases, Eigen::Matrix3Xd::Zero(3, s.n));
    const InnerResult b = analyse(s, std::vector<std::uint8_t>(s.n, 1), d.material, io, w);
    res.baseline_objective = b.ok ? b.objective : NAN;
  }
  if (ff.buckling > 0) {
    const BucklingPass bp = buckling_pass(s, c.solid, d.material, ff.stabilisation);
    res.final_buckling_factor = bp.ok ? bp.load_factor : 0.0;
  }
  res.wall_s = since(t_start);
  return res;
}

}  // namespace hmps::formfinding
