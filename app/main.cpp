// hmps: the command line. Each subcommand is registered by one function below with its
// options; main only parses and runs the chosen one.
#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>
#if defined(__GLIBC__)
#include <malloc.h>
#endif
#include <unistd.h>

#include "app/commands.hpp"
#include "bench/bench.hpp"
#include "distributed/world.hpp"
#include "solver/lattice.hpp"
#include "studies/studies.hpp"

namespace {

// the chosen subcommand runs its action; each returns the exit code
using Commands = std::vector<std::pair<CLI::App*, std::function<int()>>>;

// a closed range of a real option that also refuses NaN (CLI::Range lets it through)
CLI::Validator within(double lo, double hi) {
  std::ostringstream range;
  range << lo << " to " << hi;
  return CLI::Validator(
      [lo, hi, r = range.str()](std::string& text) -> std::string {
        double v = 0;
        if (!CLI::detail::lexical_cast(text, v)) return "Value " + text + " is not a number";
        if (!(v >= lo && v <= hi)) return "Value " + text + " not in range " + r;
        return "";
      },
      "FLOAT in [" + range.str() + "]");
}

// --max-particles of a command that reads a case or a domain; `what` is "case" or "domain"
// `bytes`: the memory per particle of the default limit (solver::default_particle_limit; 0: the
// fixed limit 2e7)
void add_max_particles(CLI::App* command, double& limit, const std::string& what, double bytes) {
  command
      ->add_option("--max-particles", limit,
                   "refuse a " + what + " with more particles" +
                       (bytes > 0 ? " (default: what the memory holds at about " +
                                        std::to_string(std::lround(bytes / 1e3)) +
                                        " kB per particle, at most 2e7)"
                                  : std::string(" (default 2e7)")))
      ->check(within(1.0, 1e12));
}

void add_analyze(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<hmps::app::AnalyzeArgs>();
  CLI::App* analyze = app.add_subcommand("analyze", "run the static analysis of a case JSON");
  analyze->add_option("case", a->case_file, "analysis JSON")->required();
  analyze->add_option("--out", a->out_dir, "output folder (created)")->required();
  analyze->add_option("--threads", a->threads, "threads (0: all cores)")->check(CLI::Range(0, 256));
  add_max_particles(analyze, a->max_particles, "case", hmps::solver::kAnalysisBytesPerParticle);
  commands.emplace_back(analyze, [a] { return hmps::app::run_analyze(*a); });
}

void add_verify(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<hmps::studies::VerifyOptions>();
  CLI::App* verify = app.add_subcommand("verify", "run the thesis's verification cases");
  verify->add_flag("--full", a->full, "all of table 3 including l0 = 0.001 (slow)");
  verify->add_option("--json", a->json_file, "write the rows as a JSON array");
  verify->add_option("--only", a->only, "run only the cases whose file name contains this");
  verify->add_flag("--no-sweep", a->no_sweep, "skip the viscosity sweep");
  verify->add_flag("--no-elastica", a->no_elastica, "skip the elastica rows");
  verify->add_flag("--no-beams", a->no_beams, "skip the figure 5 beams");
  verify->add_flag("--no-buckling", a->no_buckling, "skip the linearised buckling rows");
  verify->add_flag("--modes", a->modes,
                   "lowest natural frequencies of a coarse cantilever, seed and stabilised");
  verify
      ->add_option("--strategy", a->strategy,
                   "solve every case with this strategy instead (relaxation, newton)")
      ->check(CLI::IsMember({"relaxation", "newton"}));
  verify->add_option("--model", a->model, "seed (the thesis's plain model), stabilised, or both")
      ->check(CLI::IsMember({"seed", "stabilised", "both"}));
  verify
      ->add_option("--fit", a->fit,
                   "linear, or quadratic: the stabilised rows and the beams with the quadratic fit")
      ->check(CLI::IsMember({"linear", "quadratic"}));
  verify->add_flag("--stabilisation-study", a->stabilisation_study,
                   "cantilever tip deflection against the penalty coefficient c (Newton)");
  verify->add_flag("--thin-members", a->thin_members,
                   "members 2-6 particles thick against CalculiX FE of the same voxels");
  verify->add_flag("--suite", a->suite,
                   "the reference suite as stated (face clamps, face loads) at 5 / 10 / 20 "
                   "across, both fits, against the stored FE of the stated problem");
  verify->add_flag("--coarse", a->coarse, "with --suite: only 5 and 10 particles across");
  verify->add_flag("--sensitivity-study", a->sensitivity_study,
                   "form-finding sensitivities against the compliance increase of removing a "
                   "particle (re-solves)");
  verify->add_option("--out", a->out_dir, "folder for the viscosity sweep CSV/SVG");
  verify->add_option("--cases", a->cases_dir, "folder of the case JSONs");
  verify->add_option("--threads", a->threads, "threads (0: all cores)")->check(CLI::Range(0, 256));
  commands.emplace_back(verify, [a] { return hmps::studies::run_verify(*a); });
}

void add_buckle(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<hmps::app::BuckleArgs>();
  CLI::App* buckle = app.add_subcommand("buckle", "linearised buckling loads and modes of a case");
  buckle->add_option("case", a->case_file, "analysis JSON")->required();
  buckle->add_option("--out", a->out_dir, "output folder (created)")->required();
  buckle->add_option("--modes", a->modes, "number of modes")->check(CLI::Range(1, 100));
  buckle->add_option("--threads", a->threads, "threads (0: all cores)")->check(CLI::Range(0, 256));
  buckle
      ->add_option("--path", a->path,
                   "follow the geometrically nonlinear path of the imperfect structure to this "
                   "multiple of the first load factor (path.csv, path.svg)")
      ->check(within(0.0, 100.0));
  buckle
      ->add_option("--imperfection", a->imperfection,
                   "imperfection load along mode 1 as a share of the load's norm (1e-3)")
      ->check(within(0.0, 1.0));
  buckle
      ->add_option("--elastica", a->elastica_length,
                   "free length L [m] of a clamped-free column: add its post-buckling elastica "
                   "at the same P / lambda1 to path.csv, path.svg and stdout")
      ->check(within(0.0, 1e6));
  add_max_particles(buckle, a->max_particles, "case", hmps::solver::kBuckleBytesPerParticle);
  commands.emplace_back(buckle, [a] { return hmps::app::run_buckle(*a); });
}

void add_voxelize(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<hmps::app::VoxelizeArgs>();
  CLI::App* voxelize = app.add_subcommand("voxelize", "voxelise a design-domain JSON");
  voxelize->add_option("domain", a->domain_file, "design-domain JSON")->required();
  voxelize->add_option("--out", a->out_dir, "output folder (created)")->required();
  add_max_particles(voxelize, a->max_particles, "domain", 0);
  voxelize
      ->add_option("--particles", a->particles,
                   "choose l0 for about this many particles (printed; the domain's l0 stays)")
      ->check(within(1.0, 1e9));
  commands.emplace_back(voxelize, [a] { return hmps::app::run_voxelize(*a); });
}

void add_mesh(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<hmps::app::MeshArgs>();
  CLI::App* mesh = app.add_subcommand("mesh", "watertight STL surface of a particle set");
  mesh->add_option("result", a->result, "particle VTU or result folder")->required();
  mesh->add_option("--out", a->out, "STL file")->required();
  mesh->add_flag("--ascii", a->ascii, "ASCII STL (default binary)");
  mesh->add_option("--units", a->units,
                   "STL units (default: the file's, else the domain's, else m)")
      ->check(CLI::IsMember({"m", "mm"}));
  mesh->add_option("--smooth", a->smoothing, "mean-curvature smoothing steps (default 16)")
      ->check(CLI::Range(0, 1000));
  mesh->add_flag("--staircase", a->staircase, "the particles' cube union, not smoothed");
  mesh->add_option("--refinement", a->refinement, "meshing voxels per particle and axis")
      ->check(CLI::Range(1, 8));
  mesh->add_option("--max-offset", a->max_offset,
                   "largest distance of the smooth surface from the particles' [l0]")
      ->check(within(0.0, 0.49));
  mesh->add_option("--adaptivity", a->adaptivity, "merge flat polygons, 0 to 1 (default 0)")
      ->check(within(0.0, 1.0));
  mesh->add_option("--l0", a->l0, "particle spacing in the file's unit (default: inferred)")
      ->check(within(1e-12, 1e12));
  mesh->add_option("--remesh", a->remesh, "isotropic remeshing to this edge length (file's unit)")
      ->check(within(1e-12, 1e12));
  commands.emplace_back(mesh, [a] { return hmps::app::run_mesh(*a); });
}

void add_formfind(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<hmps::app::FormFindArgs>();
  CLI::App* formfind =
      app.add_subcommand("formfind", "evolve a structural form in a design domain");
  formfind->add_option("domain", a->domain_file, "design-domain JSON");
  formfind->add_option("--out", a->out_dir, "output folder (created)");
  formfind->add_option("--resume", a->resume_dir, "continue the interrupted run in this folder");
  formfind->add_option("--threads", a->threads, "threads (0: all cores)")
      ->check(CLI::Range(0, 256));
  formfind->add_flag("--quiet", a->quiet, "no progress lines");
  add_max_particles(formfind, a->max_particles, "domain", hmps::solver::kFormFindBytesPerParticle);
  formfind->add_option("--stop-after", a->stop_after, "stop after this many iterations (tests)")
      ->check(CLI::Range(0, 1000000));
  formfind->add_flag("--whole", a->whole,
                     "solve the whole form even where domain and loads are symmetric (the default "
                     "solves the symmetric part with mirror images)");
  formfind->add_flag("--rebuild-all", a->rebuild_all,
                     "rebuild every particle's neighbour row and moment matrix each iteration "
                     "(the default rebuilds only those near the changed surface)");
  commands.emplace_back(formfind, [a] { return hmps::app::run_formfind(*a); });
}

void add_picture(CLI::App& app, Commands& commands) {
  auto a = std::make_shared<hmps::app::PictureArgs>();
  CLI::App* picture = app.add_subcommand(
      "picture", "PNG of a particle field of a VTU, or a shaded view of an STL (headless)");
  picture->add_option("FILE", a->vtu_file, "a VTU written by hmps, or an STL")->required();
  picture
      ->add_option("--view", a->view,
                   "iso, side, plan or front (shaded; default iso); a VTU also x, y or z "
                   "(flat squares looking along that axis)")
      ->check(CLI::IsMember({"iso", "side", "plan", "front", "x", "y", "z"}));
  picture->add_option("--out", a->out_file, "PNG file")->required();
  picture->add_option("--field", a->field, "point array (default von_mises)");
  picture->add_option("--width", a->width, "image width [px]")->check(CLI::Range(16, 8192));
  commands.emplace_back(picture, [a] { return hmps::app::run_picture(*a); });
}

void add_bench(CLI::App& app, Commands& commands) {
  auto be = std::make_shared<hmps::bench::BenchOptions>();
  CLI::App* bench = app.add_subcommand("bench", "benchmarks");
  CLI::App* kernel = bench->add_subcommand("kernel", "ns per neighbour entry per step");
  kernel->add_option("--json", be->json_file, "write the rows as a JSON array");
  kernel->add_option("--repeats", be->repeats, "repeats per configuration (median)");
  CLI::App* vbench = bench->add_subcommand("voxelize", "voxeliser particles/s and memory");
  vbench->add_option("--json", be->json_file, "write the rows as a JSON array");
  vbench->add_option("--repeats", be->repeats, "repeats per configuration (median)");
  auto bs = std::make_shared<hmps::bench::BenchOptions>();
  bs->repeats = 3;
  CLI::App* sbench = bench->add_subcommand("static", "wall time against error per static strategy");
  sbench->add_option("--json", bs->json_file, "write the rows as a JSON array");
  sbench->add_option("--repeats", bs->repeats, "Newton solves per tolerance (median)");
  sbench->add_flag("--full", bs->full, "add the l0 = 0.001 cases (slow)");
  sbench->add_option("--model", bs->model, "seed or stabilised")
      ->check(CLI::IsMember({"seed", "stabilised"}));
  sbench->add_option("--out", bs->out_dir, "folder of static.md and the SVG plots");
  sbench->add_option("--time-limit", bs->time_limit, "wall-time limit of a dynamic run [s]");
  CLI::App* mbench =
      bench->add_subcommand("multigrid", "Newton CG iterations and time against particle count");
  mbench->add_option("--json", bs->json_file, "write the rows as a JSON array");
  mbench->add_option("--repeats", bs->repeats, "solves per configuration (median)");
  mbench->add_flag("--full", bs->full, "add l0 = 0.0005 (525,000 particles) and a 10^6 plate");
  mbench->add_option("--out", bs->out_dir, "folder of multigrid.md");
  mbench->add_option("--case", bs->cases, "further analysis case files (e.g. a form_edge.json)")
      ->check(CLI::ExistingFile);
  CLI::App* fbench =
      bench->add_subcommand("formfind", "the bundled design domains to their forms (case table)");
  fbench->add_option("--json", bs->json_file, "write the rows as a JSON array");
  fbench->add_flag("--full", bs->full, "add the 64 x 32 x 32 cantilever domain (slow)");
  fbench->add_option("--out", bs->out_dir, "folder of formfind.md, the runs and the pictures");
  CLI::App* qbench = bench->add_subcommand(
      "quality", "final forms judged by continuum FE of their own voxels (CalculiX)");
  qbench->add_option("--json", bs->json_file, "write the rows as a JSON array");
  qbench->add_flag("--full", bs->full, "add the 128 x 64 x 64 cantilever (slow)");
  qbench->add_option("--out", bs->out_dir, "folder of quality.md and the domains");
  qbench->add_option("--only", bs->only,
                     "only the runs whose name (domain_variant, e.g. cantilever_64_beso) "
                     "contains this; a comma-separated list runs each, an item ending in $ "
                     "ends the name (cantilever_32_beso$,cantilever_64_beso$)");
  qbench->add_flag("--progress", bs->progress, "the SIMP reference's iterations on stderr");
  CLI::App* spbench = bench->add_subcommand(
      "speed",
      "the cantilever domain at 32 x 16 x 16 and 64 x 32 x 32 to convergence (speed goal)");
  spbench->add_option("--json", bs->json_file, "write the rows as a JSON array");
  spbench->add_flag("--full", bs->full, "add 128 x 64 x 64 (524,288 particles, slow)");
  spbench->add_option("--out", bs->out_dir, "folder of speed.md and the runs");
  CLI::App* membench = bench->add_subcommand(
      "memory", "peak memory per particle and time split of one static solve (block, plate)");
  membench->add_option("--json", bs->json_file, "write the rows as a JSON array");
  membench->add_flag("--full", bs->full, "add a 10^7-particle block and a 10^6 plate (slow)");
  membench->add_option("--only", bs->only, "only the shape (block or plate) containing this");
  bench->require_subcommand(1);
  commands.emplace_back(kernel, [be] { return hmps::bench::run_kernel(*be); });
  commands.emplace_back(vbench, [be] { return hmps::bench::run_voxelize(*be); });
  commands.emplace_back(sbench, [bs] { return hmps::bench::run_static(*bs); });
  commands.emplace_back(mbench, [bs] { return hmps::bench::run_multigrid(*bs); });
  commands.emplace_back(fbench, [bs] { return hmps::bench::run_formfind(*bs); });
  commands.emplace_back(qbench, [bs] { return hmps::bench::run_quality(*bs); });
  commands.emplace_back(spbench, [bs] { return hmps::bench::run_speed(*bs); });
  commands.emplace_back(membench, [bs] { return hmps::bench::run_memory(*bs); });
}

}  // namespace

// OpenMP threads wait passively at barriers unless the user chose a policy: on a machine that
// does other work, the runtime's spinning waits made runs 7-8 times slower than one thread
// (bench/threads.md). libgomp reads OMP_WAIT_POLICY while it loads, before main, so the process
// restarts itself once with the variable set (HMPS_KEEP_WAIT_POLICY=1 keeps the runtime's own).
void prefer_passive_waits(char** argv) {
  if (std::getenv("OMP_WAIT_POLICY") || std::getenv("HMPS_KEEP_WAIT_POLICY")) return;
  setenv("OMP_WAIT_POLICY", "passive", 1);
  execv("/proc/self/exe", argv);  // returns only when it fails: go on as we are
}

int main(int argc, char** argv) {
  prefer_passive_waits(argv);
#if defined(__GLIBC__)
  // the solvers allocate and free the same large arrays every solve (models, multigrid levels,
  // states); keeping freed memory in the process instead of returning it to the kernel saves
  // the page faults of re-touching it (multigrid set-up about 30 % faster at 36,000 particles)
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
  // under an MPI launcher (the HMPS_MPI build): PETSc and MPI for the whole run
  hmps::distributed::Session mpi;
  CLI::App app{"hmps: Hamiltonian MPS structural analysis and form finding"};
  app.set_version_flag("--version", std::string("hmps ") + HMPS_VERSION);
  app.require_subcommand(1);
  Commands commands;
  add_analyze(app, commands);
  add_verify(app, commands);
  add_buckle(app, commands);
  add_voxelize(app, commands);
  add_mesh(app, commands);
  add_formfind(app, commands);
  add_picture(app, commands);
  add_bench(app, commands);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  // under MPI only analyze and formfind distribute their work; any other command would run
  // once per rank
  if (const hmps::distributed::World w = hmps::distributed::world(); w.size > 1)
    for (const auto& [command, run] : commands)
      if (*command && command->get_name() != "analyze" && command->get_name() != "formfind") {
        if (w.rank == 0)
          std::fprintf(stderr,
                       "hmps %s: runs on one process; under MPI (%d ranks) only `hmps analyze` "
                       "and `hmps formfind` are distributed (docs/cluster.md)\n",
                       command->get_name().c_str(), w.size);
        return 2;
      }
  // the last net: a failure no command expected is a message and exit 1, never an abort
  try {
    for (const auto& [command, run] : commands)
      if (*command) return run();
  } catch (const std::bad_alloc&) {
    std::fprintf(stderr, "hmps: out of memory (lower --max-particles or raise l0)\n");
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps: %s\n", e.what());
    return 1;
  }
  return 2;
}
