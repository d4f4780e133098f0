// `hmps formfind DOMAIN --out DIR` and `hmps formfind --resume DIR`: the form-finding loop.
#include "formfinding/formfind.hpp"

#include <omp.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>

#include "app/commands.hpp"
#include "distributed/world.hpp"
#include "formfinding/checkpoint.hpp"
#include "formfinding/report.hpp"
#include "formfinding/settings.hpp"
#include "io/json.hpp"

namespace hmps::app {

namespace {
std::atomic<bool> g_interrupt{false};
extern "C" void on_sigint(int) { g_interrupt.store(true); }
}  // namespace

int run_formfind(const FormFindArgs& a) {
  namespace fs = std::filesystem;
  using namespace hmps::formfinding;
  FormFindOptions o;
  // under an MPI launcher (the HMPS_MPI build) every rank runs the same loop with the inner
  // solves distributed; rank 0 prints and writes, the others stay silent
  int rank = 0, ranks = 1;
  if (const distributed::World w = distributed::world(); w.active) {
    rank = w.rank, ranks = w.size;
    o.static_solve = distributed::static_solve();
    if (!a.resume_dir.empty()) {
      if (rank == 0) std::fprintf(stderr, "hmps formfind: --resume runs on one process only\n");
      return 2;
    }
    if (a.threads == 0) omp_set_num_threads(distributed::threads_per_rank());
    if (rank == 0)
      std::fprintf(stderr, "hmps formfind: inner solves on %d MPI rank%s (PETSc), the whole form\n",
                   ranks, ranks == 1 ? "" : "s");
  }
  const bool root = rank == 0;
  o.progress = !a.quiet && root;
  o.stop_after = a.stop_after;
  o.mirror = !a.whole;
  o.incremental = !a.rebuild_all;
  o.max_particles = a.max_particles;
  std::string domain_file = a.domain_file;
  if (!a.resume_dir.empty() && (!a.domain_file.empty() || !a.out_dir.empty())) {
    std::fprintf(stderr, "hmps formfind: give DOMAIN --out DIR, or --resume DIR, not both\n");
    return 2;
  }
  if (!a.resume_dir.empty()) {
    o.out_dir = a.resume_dir;
    o.resume = true;
    try {
      domain_file = load_checkpoint(o.out_dir / "checkpoint.bin").domain_file;
    } catch (const io::InputError& e) {
      std::fprintf(stderr, "hmps formfind: %s\n", e.what());
      return 2;
    }
  } else {
    o.out_dir = a.out_dir;
  }
  if (domain_file.empty() || o.out_dir.empty()) {
    std::fprintf(stderr, "hmps formfind: give DOMAIN --out DIR, or --resume DIR\n");
    return 2;
  }
  io::Domain d;
  try {
    d = io::load_domain(domain_file);
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "hmps formfind: %s: %s\n", domain_file.c_str(), e.what());
    return 2;
  }
  if (a.threads > 0) omp_set_num_threads(a.threads);
  if (root) {
    try {
      clean_output_dir(o.out_dir, o.resume);
    } catch (const io::InputError& e) {
      std::fprintf(stderr, "hmps formfind: %s\n", e.what());
      return 2;
    }
  } else {
    o.out_dir.clear();  // the other ranks write nothing
  }
  // (an MPI run is stopped by its launcher: a rank that stopped alone would leave the others
  // waiting in a collective call)
  if (ranks == 1) {
    o.interrupt = &g_interrupt;
    std::signal(SIGINT, on_sigint);
  }
  FormFindResult r;
  try {
    r = form_find(d, read_settings(d), o);
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "hmps formfind: %s: %s\n", domain_file.c_str(), e.what());
    return 2;
  } catch (const std::exception& e) {
    const bool write = std::string(e.what()).rfind("cannot write", 0) == 0;
    const bool resumable = write && fs::exists(o.out_dir / "checkpoint.bin");
    std::fprintf(stderr, "hmps formfind: %s%s%s\n", e.what(),
                 resumable ? "; once there is room, continue with --resume " : "",
                 resumable ? o.out_dir.string().c_str() : "");
    if (ranks > 1) distributed::abort_world(1);  // the others would wait for this rank
    return 1;
  }
  std::signal(SIGINT, SIG_DFL);
  r.ranks = ranks;
  if (!root) return r.status == Status::failed ? 1 : 0;
  if (r.status == Status::interrupted) {
    std::fprintf(stderr, "hmps formfind: %s\n", r.message.c_str());
    return 130;
  }
  ReportResult rep;
  try {
    rep = write_report(d, r, o.out_dir);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps formfind: writing the report: %s\n", e.what());
    return 1;
  }
  // the message of a converged or stationary run begins with its status already
  const std::string status = status_name(r.status);
  std::fprintf(stderr, "hmps formfind: %s%s\n",
               r.message.rfind(status, 0) == 0 ? "" : (status + ": ").c_str(), r.message.c_str());
  if (r.status == Status::failed) return 1;
  std::printf(
      "%s: %s after %zu iterations, %.1f s; volume fraction %.4f; compliance / full domain %.4f, "
      "/ uniform thinning %.4f; results in %s\n",
      d.name.c_str(), status_name(r.status), r.history.size(), r.wall_s,
      r.history.back().volume_fraction, r.final_objective / r.solid_objective,
      r.final_objective / r.baseline_objective, o.out_dir.string().c_str());
  if (!rep.ok) {
    std::fprintf(stderr, "hmps formfind: %s\n", rep.message.c_str());
    return 1;
  }
  // 0: a form and every output, also at max_iterations once the volume target is met (the
  // status in summary.json says which); 1: the target volume was not reached
  const double vf = r.history.back().volume_fraction, target = r.settings.target_volume_fraction;
  if (r.status == Status::max_iterations && std::abs(vf - target) > 0.02 * target) {
    std::fprintf(stderr,
                 "hmps formfind: max_iterations reached at volume fraction %.4f, before the "
                 "target %.4f\n",
                 vf, target);
    return 1;
  }
  return 0;
}

}  // namespace hmps::app
