#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "analysis/analysis.hpp"
#include "app/commands.hpp"
#include "distributed/world.hpp"
#include "io/output.hpp"

namespace hmps::app {

int run_analyze(const AnalyzeArgs& a) {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  // under an MPI launcher (the HMPS_MPI build): every rank builds the case, the Newton solve is
  // distributed over the ranks, and only rank 0 prints and writes files
  const distributed::World mpi = distributed::world();
  const bool root = mpi.rank == 0;
  // the other ranks stay silent: they report through rank 0
  auto err = [&](auto... args) {
    if (root) std::fprintf(stderr, args...);
  };
  PreparedCase pc;
  try {
    pc = prepare_case(
        load_case(a.case_file),
        a.max_particles > 0 ? a.max_particles : default_particle_limit(kAnalysisBytesPerParticle));
  } catch (const InputError& e) {
    err("hmps analyze: %s: %s\n", a.case_file.c_str(), e.what());
    return 2;
  }
  if (mpi.active && pc.spec.solver.strategy != Strategy::newton) {
    err("hmps analyze: %s: /solver/strategy: an MPI run solves the newton strategy only (this "
        "case asks for %s)\n",
        a.case_file.c_str(), strategy_name(pc.spec.solver.strategy));
    return 2;
  }
  const std::string out_dir = root ? a.out_dir : std::string();
  const bool existed = std::filesystem::exists(a.out_dir);
  if (root)
    if (const std::string why = io::prepare_output_dir(a.out_dir); !why.empty()) {
      err("hmps analyze: %s\n", why.c_str());
      return 2;
    }
  const Model& m = pc.cm.model;
  if (mpi.active)
    err("%s: %d particles, %d neighbour entries, Newton-CG on %d MPI ranks (PETSc)\n",
        pc.spec.name.c_str(), m.n, m.entries(), mpi.size);
  else if (pc.spec.solver.strategy == Strategy::newton)
    std::fprintf(stderr, "%s: %d particles, %d neighbour entries, Newton-CG (%s)\n",
                 pc.spec.name.c_str(), m.n, m.entries(),
                 pc.spec.solver.preconditioner == Preconditioner::multigrid ? "multigrid"
                 : pc.spec.solver.preconditioner == Preconditioner::block_jacobi
                     ? "block-Jacobi"
                     : "no preconditioner");
  else
    std::fprintf(stderr,
                 "%s: %d particles, %d neighbour entries, dt %.3e s (alpha %.3f of limit %.3f), "
                 "viscosity %.3g m^2/s\n",
                 pc.spec.name.c_str(), m.n, m.entries(), pc.dt, pc.alpha, pc.alpha_max, pc.nu);
  RunOptions ro;
  ro.out_dir = out_dir;
  ro.threads = a.threads;
  ro.progress = root;
  if (mpi.active) {
    // the ranks share the cores: by default each takes its share
    if (ro.threads == 0) ro.threads = distributed::threads_per_rank();
    ro.ranks = mpi.size;
    ro.static_solve = distributed::static_solve();
  }
  AnalysisResult r;
  try {
    r = run_analysis(pc, ro);
  } catch (const std::exception& e) {
    // a failure on one rank is a failure of the run: MPI_Abort would end the others
    std::fprintf(stderr, "hmps analyze: %s%s\n",
                 mpi.size > 1 ? ("rank " + std::to_string(mpi.rank) + ": ").c_str() : "", e.what());
    if (root && !existed) std::filesystem::remove_all(a.out_dir);
    if (mpi.size > 1) distributed::abort_world(1);
    return 1;
  }
  if (!root) return r.solve.stop == Stop::converged ? 0 : 1;
  std::printf("%s: %s after %ld steps (%.4g s simulated, %.2f s wall, %d threads)\n",
              pc.spec.name.c_str(), stop_name(r.solve.stop), r.solve.last.step, r.solve.last.time,
              r.wall_s, r.threads);
  std::printf("  %s\n", r.solve.message.c_str());
  for (size_t k = 0; k < r.probes.size(); ++k)
    std::printf("  %s = %.6e\n", r.probe_names[k].c_str(), r.probes[k]);
  std::printf("  results in %s (summary.json, history.csv, particles.pvd)\n", a.out_dir.c_str());
  return r.solve.stop == Stop::converged ? 0 : 1;
}

}  // namespace hmps::app
