#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "analysis/analysis.hpp"
#include "app/commands.hpp"
#include "io/output.hpp"

namespace hmps::app {

int run_analyze(const AnalyzeArgs& a) {
  using namespace hmps::solver;
  using namespace hmps::analysis;
  using namespace hmps::io;
  PreparedCase pc;
  try {
    pc = prepare_case(
        load_case(a.case_file),
        a.max_particles > 0 ? a.max_particles : default_particle_limit(kAnalysisBytesPerParticle));
  } catch (const InputError& e) {
    std::fprintf(stderr, "hmps analyze: %s: %s\n", a.case_file.c_str(), e.what());
    return 2;
  }
  const bool existed = std::filesystem::exists(a.out_dir);
  if (const std::string err = io::prepare_output_dir(a.out_dir); !err.empty()) {
    std::fprintf(stderr, "hmps analyze: %s\n", err.c_str());
    return 2;
  }
  const Model& m = pc.cm.model;
  if (pc.spec.solver.strategy == Strategy::newton)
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
  ro.out_dir = a.out_dir;
  ro.threads = a.threads;
  ro.progress = true;
  AnalysisResult r;
  try {
    r = run_analysis(pc, ro);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps analyze: %s\n", e.what());
    if (!existed) std::filesystem::remove_all(a.out_dir);
    return 1;
  }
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
