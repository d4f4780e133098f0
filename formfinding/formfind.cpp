#include "formfind.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>

#include "checkpoint.hpp"
#include "geometry/voxelize.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "steps.hpp"
#include "update.hpp"

namespace hmps::formfinding {

namespace fs = std::filesystem;

RunTotals run_totals(const std::vector<IterationRecord>& history) {
  RunTotals t;
  for (const IterationRecord& h : history) {
    t.build_s += h.build_s, t.solve_s += h.solve_s, t.update_s += h.update_s, t.io_s += h.io_s;
    t.newton += h.newton, t.cg += h.cg, t.linear += h.linear;
    // inf (a nonlinearity check without equilibrium) counts too, and so do the update's re-solves
    t.solves += 1 + (h.nonlinearity >= 0) + h.rechecks;
    t.rechecks += h.rechecks;
  }
  return t;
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

// the particle limit of a run: the option, or what the memory holds
double particle_limit(const FormFindOptions& o) {
  return o.max_particles > 0 ? o.max_particles : solver::default_particle_limit();
}

// the centres of the solid sites [m], 3×n
Eigen::Matrix3Xd solid_centres(const Sites& s, const std::vector<std::uint8_t>& solid) {
  long n = 0;
  for (auto v : solid) n += v;
  Eigen::Matrix3Xd x(3, n);
  for (int i = 0, p = 0; i < s.n; ++i)
    if (solid[i]) x.col(p++) = s.x.col(i);
  return x;
}

// the result of a finished loop: the final form, the uniform-thinning baseline, its buckling
void finish_result(const Run& run, const LoopState& state, FormFindResult& res) {
  const Sites& s = run.sites;
  res.status = static_cast<Status>(state.status);
  res.message = state.message;
  res.history = state.history;
  res.solid = state.solid;
  res.solid_objective = state.solid_objective;
  res.linear = state.linear;
  res.mirrored = state.mirrored, res.solved_particles = state.solved_particles;
  res.wall_s = since(run.start);
  if (res.status == Status::failed) return;
  res.final_objective = state.history.back().objective;
  res.particles = solid_centres(s, state.solid);
  res.baseline_objective = thinning_baseline(run, state);
  if (run.settings.buckling > 0) {
    const BucklingPass bp = buckling_pass(s, state.solid, run.domain.material,
                                          run.settings.stabilisation, run.settings.fit);
    res.final_buckling_factor = bp.ok ? bp.load_factor : 0.0;
  }
  res.wall_s = since(run.start);
}

}  // namespace

void clean_output_dir(const fs::path& out_dir, bool resume) {
  std::error_code ec;
  if (fs::exists(out_dir, ec) && !fs::is_directory(out_dir, ec))
    throw io::InputError("--out", out_dir.string() + " names a file, not a folder");
  if (!fs::exists(out_dir, ec)) return;
  // not removable (a read-only folder): the run's first write says so, with the OS's reason
  for (const auto& e : fs::directory_iterator(out_dir, ec)) {
    const std::string n = e.path().filename().string();
    const bool stale_temporary = n.rfind(".", 0) == 0 && n.find(".tmp") != std::string::npos;
    const bool earlier_output = n.rfind("frame_", 0) == 0 || n == "checkpoint.bin" ||
                                n.rfind("form.", 0) == 0 || n == "summary.json" ||
                                n.rfind("form_", 0) == 0 || n == "particles.csv" ||
                                n == "history.csv" || n == "history.svg" || n == "report.html";
    if (stale_temporary || (!resume && earlier_output)) fs::remove(e.path(), ec);
  }
}

FormFindResult form_find(const io::Domain& d, const Settings& settings, const FormFindOptions& o) {
  const auto t_start = Clock::now();
  if (d.load_cases.empty()) throw io::InputError("/load_cases", "form finding needs a load case");
  if (d.supports.empty()) throw io::InputError("/supports", "form finding needs a support");
  geometry::ParticleSet ps;
  geometry::VoxelizeStats vs;
  try {
    ps = geometry::voxelize(d, &vs, particle_limit(o));
  } catch (const io::InputError& e) {
    const std::string what = e.what();
    if (o.max_particles > 0 || what.find("--max-particles") == std::string::npos) throw;
    // the default limit comes from this machine's memory: say so
    char extra[160];
    std::snprintf(extra, sizeof extra,
                  " (the default limit: this machine's %.1f GB of memory at about %.0f kB per "
                  "particle)",
                  solver::physical_memory() / 1e9, solver::kFormFindBytesPerParticle / 1e3);
    throw io::InputError(e.path(), what.substr(what.find(": ") + 2) + extra);
  }
  // the refined inner analysis must fit the particle limit: the rule's choice gives way, an
  // explicit one is refused
  int refinement = settings.analysis_refinement;
  const int r3 = refinement * refinement * refinement;
  if (const double analysed = double(ps.size()) * r3;
      refinement > 1 && analysed > particle_limit(o)) {
    if (!settings.analysis_refinement_auto)
      throw io::InputError("/form_finding/analysis_refinement",
                           "the inner analysis would have " + std::to_string(long(analysed)) +
                               " particles (" + std::to_string(r3) +
                               " per design particle), more than the limit of " +
                               std::to_string(long(particle_limit(o))) +
                               " (--max-particles); lower analysis_refinement");
    vs.notes.push_back(
        "the inner analysis runs on the design lattice: refined " + std::to_string(refinement) +
        " times (for the filter radius below 2 l0) it would have " +
        std::to_string(long(analysed)) + " particles, more than the limit (--max-particles)");
    refinement = 1;
  }
  for (const std::string& note : vs.notes)
    std::fprintf(stderr, "hmps formfind: %s\n", note.c_str());
  if (const std::string motion = solver::free_rigid_motion(ps.x, ps.fixed); !motion.empty())
    throw io::InputError(
        "/supports",
        "the supports leave a rigid-body motion of the domain free (" + motion + "); add supports");
  Settings used = settings;  // as run: the refinement chosen
  used.analysis_refinement = refinement;
  FormFindResult res;
  res.sites =
      std::make_shared<const Sites>(make_refined_sites(d, used, ps, o.re_factor, refinement));
  res.settings = used;
  const Sites& s = *res.sites;
  if (s.design_sites == 0) throw io::InputError("/bodies", "the domain has no design particle");
  const Run run = make_run(d, used, s, o, t_start);
  if (run.write())
    if (const std::string err = io::prepare_output_dir(o.out_dir.string()); !err.empty())
      throw io::InputError("--out", err);
  LoopState st = o.resume ? resumed_state(run) : initial_state(run);
  // a checkpoint from the start, so that a run killed at any point after this can be resumed
  if (run.write() && !o.resume) save_checkpoint(o.out_dir / "checkpoint.bin", st);
  const StopRule rule{run.target_final, run.volume_slack, run.settings.convergence_tolerance,
                      run.settings.max_iterations};
  auto finish = [&](Status status, const std::string& message) {
    st.done = true, st.status = static_cast<int>(status), st.message = message;
    if (run.write()) save_checkpoint(o.out_dir / "checkpoint.bin", st);
  };

  int iterations_this_call = 0;
  InnerCache cache;  // the last inner model: unchanged rows are reused (incremental update)
  InnerCache* reuse = o.incremental ? &cache : nullptr;
  while (!st.done) {
    const int k = st.next_iteration;
    IterationRecord rec;
    rec.iteration = k;
    InnerResult ir = analyse_form(run, st, rec, reuse);
    if (!ir.ok) {
      finish(Status::failed, "iteration " + std::to_string(k) + ": " + ir.message);
      break;
    }
    if (nonlinearity_check_due(run.settings, st, k)) check_nonlinearity(run, st, rec, ir, reuse);
    rec.linear = st.linear, rec.compliance = ir.compliance, rec.objective = ir.objective;
    rec.particles = ir.particles;
    st.mirrored = ir.mirrored, st.solved_particles = ir.solved;
    const long design = solid_design(s, st.solid);
    rec.volume_fraction = double(design) / double(s.design_sites);
    if (k == 0) st.solid_objective = ir.objective;
    buckling_step(run, st, rec, ir);

    const auto t_update = Clock::now();
    const double inner_before = rec.build_s + rec.solve_s;  // the update's re-solves count there
    Eigen::VectorXd alpha = process_sensitivities(run, st, ir.sensitivity);
    const StopDecision stop = decide_stop(rule, st.history, rec, design);
    if (!stop.stop) {
      st.target = next_volume_target(st.target, run.target_final, run.settings.evolution_rate);
      const std::string problem = certified_update(run, st, ir, alpha, rec, reuse);
      if (k == 0) st.solid_objective = rec.objective;  // the checked solution's
      if (!problem.empty()) {
        st.history.push_back(rec);
        finish(Status::failed, "iteration " + std::to_string(k) + ": " + problem);
        break;
      }
      st.alpha_prev = alpha;
    }
    rec.update_s = since(t_update) - (rec.build_s + rec.solve_s - inner_before);

    const auto t_io = Clock::now();
    if (frame_due(run, k, stop.stop)) write_frame(run, st, k, ir, alpha, stop.stop);
    rec.io_s = since(t_io);
    st.history.push_back(rec);
    st.next_iteration = k + 1;
    if (run.write()) write_history(run, st);
    ++iterations_this_call;
    if (o.progress) report_progress(run, st, rec, iterations_this_call);
    const bool go_on = !o.on_iteration || o.on_iteration(st.history.back(), s, st.solid);
    if (stop.stop) {
      finish(stop.status, stop_message(run, stop, design));
      break;
    }
    if (run.write()) save_checkpoint(o.out_dir / "checkpoint.bin", st);
    if (!go_on || (o.interrupt && o.interrupt->load()) ||
        (o.stop_after > 0 && iterations_this_call >= o.stop_after)) {
      res.status = Status::interrupted;
      res.message = "interrupted after iteration " + std::to_string(k) +
                    (run.write() ? "; continue with --resume " + o.out_dir.string() : "");
      res.history = st.history, res.solid = st.solid, res.wall_s = since(t_start);
      res.particles = solid_centres(s, st.solid);
      return res;
    }
  }
  finish_result(run, st, res);
  return res;
}

}  // namespace hmps::formfinding
