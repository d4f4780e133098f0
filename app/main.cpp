// hmps: the command line (analyze, verify, bench).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <filesystem>
#include <iostream>
#if defined(__GLIBC__)
#include <malloc.h>
#endif

#include "app/commands.hpp"

int main(int argc, char** argv) {
#if defined(__GLIBC__)
  // the solvers allocate and free the same large arrays every solve (models, multigrid levels,
  // states); keeping freed memory in the process instead of returning it to the kernel saves
  // the page faults of re-touching it (multigrid set-up about 30 % faster at 36,000 particles)
  mallopt(M_MMAP_THRESHOLD, 1 << 30);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
#endif
  CLI::App app{"hmps: Hamiltonian MPS structural analysis and form finding"};
  app.require_subcommand(1);

  hmps::app::AnalyzeArgs an;
  CLI::App* analyze = app.add_subcommand("analyze", "run the static analysis of a case JSON");
  analyze->add_option("case", an.case_file, "analysis JSON")->required();
  analyze->add_option("--out", an.out_dir, "output folder (created)")->required();
  analyze->add_option("--threads", an.threads, "threads (0: all cores)");

  hmps::app::VerifyArgs ve;
  CLI::App* verify = app.add_subcommand("verify", "run the thesis's verification cases");
  verify->add_flag("--full", ve.full, "all of table 3 including l0 = 0.001 (slow)");
  verify->add_option("--json", ve.json_file, "write the rows as a JSON array");
  verify->add_option("--only", ve.only, "run only the cases whose file name contains this");
  verify->add_flag("--no-sweep", ve.no_sweep, "skip the viscosity sweep");
  verify->add_flag("--no-elastica", ve.no_elastica, "skip the elastica rows");
  verify->add_flag("--no-beams", ve.no_beams, "skip the figure 5 beams");
  verify->add_flag("--no-buckling", ve.no_buckling, "skip the linearised buckling rows");
  verify->add_flag("--modes", ve.modes,
                   "lowest natural frequencies of a coarse cantilever, seed and stabilised");
  verify
      ->add_option("--strategy", ve.strategy,
                   "solve every case with this strategy instead (relaxation, newton)")
      ->check(CLI::IsMember({"relaxation", "newton"}));
  verify->add_option("--model", ve.model, "seed (the thesis's plain model), stabilised, or both")
      ->check(CLI::IsMember({"seed", "stabilised", "both"}));
  verify->add_flag("--stabilisation-study", ve.stabilisation_study,
                   "cantilever tip deflection against the penalty coefficient c (Newton)");
  verify->add_flag("--sensitivity-study", ve.sensitivity_study,
                   "form-finding sensitivities against the compliance increase of removing a "
                   "particle (re-solves)");
  verify->add_option("--out", ve.out_dir, "folder for the viscosity sweep CSV/SVG");
  verify->add_option("--cases", ve.cases_dir, "folder of the case JSONs");
  verify->add_option("--threads", ve.threads, "threads (0: all cores)");

  hmps::app::BuckleArgs bk;
  CLI::App* buckle = app.add_subcommand("buckle", "linearised buckling loads and modes of a case");
  buckle->add_option("case", bk.case_file, "analysis JSON")->required();
  buckle->add_option("--out", bk.out_dir, "output folder (created)")->required();
  buckle->add_option("--modes", bk.modes, "number of modes");
  buckle->add_option("--threads", bk.threads, "threads (0: all cores)");
  buckle->add_option("--path", bk.path,
                     "follow the geometrically nonlinear path of the imperfect structure to this "
                     "multiple of the first load factor (path.csv, path.svg)");
  buckle->add_option("--imperfection", bk.imperfection,
                     "imperfection load along mode 1 as a share of the load's norm (1e-3)");
  buckle->add_option("--elastica", bk.elastica_length,
                     "free length L [m] of a clamped-free column: add its post-buckling elastica "
                     "at the same P / lambda1 to path.csv, path.svg and stdout");

  hmps::app::VoxelizeArgs vx;
  CLI::App* voxelize = app.add_subcommand("voxelize", "voxelise a design-domain JSON");
  voxelize->add_option("domain", vx.domain_file, "design-domain JSON")->required();
  voxelize->add_option("--out", vx.out_dir, "output folder (created)")->required();

  hmps::app::MeshArgs me;
  CLI::App* mesh = app.add_subcommand("mesh", "watertight STL surface of a particle set");
  mesh->add_option("result", me.result, "particle VTU or result folder")->required();
  mesh->add_option("--out", me.out, "STL file")->required();
  mesh->add_flag("--ascii", me.ascii, "ASCII STL (default binary)");
  mesh->add_option("--units", me.units, "STL units (default: the domain's, else m)")
      ->check(CLI::IsMember({"m", "mm"}));
  mesh->add_option("--smooth", me.smoothing, "level-set smoothing steps");
  mesh->add_option("--l0", me.l0, "particle spacing [m] (default: inferred)");
  mesh->add_option("--remesh", me.remesh, "isotropic remeshing to this edge length [m]");

  hmps::app::FormFindArgs fo;
  CLI::App* formfind =
      app.add_subcommand("formfind", "evolve a structural form in a design domain");
  formfind->add_option("domain", fo.domain_file, "design-domain JSON");
  formfind->add_option("--out", fo.out_dir, "output folder (created)");
  formfind->add_option("--resume", fo.resume_dir, "continue the interrupted run in this folder");
  formfind->add_option("--threads", fo.threads, "threads (0: all cores)");
  formfind->add_flag("--quiet", fo.quiet, "no progress lines");
  formfind->add_option("--stop-after", fo.stop_after, "stop after this many iterations (tests)");
  formfind->add_flag("--whole", fo.whole,
                     "solve the whole form even where domain and loads are symmetric (the default "
                     "solves the symmetric part with mirror images)");
  formfind->add_flag("--rebuild-all", fo.rebuild_all,
                     "rebuild every particle's neighbour row and moment matrix each iteration "
                     "(the default rebuilds only those near the changed surface)");

  hmps::app::BenchArgs be;
  hmps::app::PictureArgs pa;
  CLI::App* picture = app.add_subcommand("picture", "PNG of a particle field of a VTU (headless)");
  picture->add_option("VTU", pa.vtu_file, "a VTU written by hmps")->required();
  picture->add_option("--out", pa.out_file, "PNG file")->required();
  picture->add_option("--field", pa.field, "point array (default von_mises)");
  picture->add_option("--width", pa.width, "image width [px]");
  CLI::App* bench = app.add_subcommand("bench", "benchmarks");
  CLI::App* kernel = bench->add_subcommand("kernel", "ns per neighbour entry per step");
  kernel->add_option("--json", be.json_file, "write the rows as a JSON array");
  kernel->add_option("--repeats", be.repeats, "repeats per configuration (median)");
  CLI::App* vbench = bench->add_subcommand("voxelize", "voxeliser particles/s and memory");
  vbench->add_option("--json", be.json_file, "write the rows as a JSON array");
  vbench->add_option("--repeats", be.repeats, "repeats per configuration (median)");
  hmps::app::BenchArgs bs;
  bs.repeats = 3;
  CLI::App* sbench = bench->add_subcommand("static", "wall time against error per static strategy");
  sbench->add_option("--json", bs.json_file, "write the rows as a JSON array");
  sbench->add_option("--repeats", bs.repeats, "Newton solves per tolerance (median)");
  sbench->add_flag("--full", bs.full, "add the l0 = 0.001 cases (slow)");
  sbench->add_option("--model", bs.model, "seed or stabilised")
      ->check(CLI::IsMember({"seed", "stabilised"}));
  sbench->add_option("--out", bs.out_dir, "folder of static.md and the SVG plots");
  sbench->add_option("--time-limit", bs.time_limit, "wall-time limit of a dynamic run [s]");
  CLI::App* mbench =
      bench->add_subcommand("multigrid", "Newton CG iterations and time against particle count");
  mbench->add_option("--json", bs.json_file, "write the rows as a JSON array");
  mbench->add_option("--repeats", bs.repeats, "solves per configuration (median)");
  mbench->add_flag("--full", bs.full, "add l0 = 0.0005 (525,000 particles)");
  mbench->add_option("--out", bs.out_dir, "folder of multigrid.md");
  CLI::App* fbench =
      bench->add_subcommand("formfind", "the bundled design domains to their forms (case table)");
  fbench->add_option("--json", bs.json_file, "write the rows as a JSON array");
  fbench->add_flag("--full", bs.full, "add the 64 x 32 x 32 cantilever domain (slow)");
  fbench->add_option("--out", bs.out_dir, "folder of formfind.md, the runs and the pictures");
  CLI::App* spbench = bench->add_subcommand(
      "speed",
      "the cantilever domain at 32 x 16 x 16 and 64 x 32 x 32 to convergence (speed goal)");
  spbench->add_option("--json", bs.json_file, "write the rows as a JSON array");
  spbench->add_flag("--full", bs.full, "add 128 x 64 x 64 (524,288 particles, slow)");
  spbench->add_option("--out", bs.out_dir, "folder of speed.md and the runs");
  bench->require_subcommand(1);

  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int code = app.exit(e);
    return code == 0 ? 0 : 2;
  }
  if (*analyze) return hmps::app::run_analyze(an);
  if (*verify) return hmps::app::run_verify(ve);
  if (*voxelize) return hmps::app::run_voxelize(vx);
  if (*mesh) return hmps::app::run_mesh(me);
  if (*buckle) return hmps::app::run_buckle(bk);
  if (*formfind) return hmps::app::run_formfind(fo);
  if (*kernel) return hmps::app::run_bench_kernel(be);
  if (*vbench) return hmps::app::run_bench_voxelize(be);
  if (*sbench) return hmps::app::run_bench_static(bs);
  if (*picture) return hmps::app::run_picture(pa);
  if (*mbench) return hmps::app::run_bench_multigrid(bs);
  if (*fbench) return hmps::app::run_bench_formfind(bs);
  if (*spbench) return hmps::app::run_bench_speed(bs);
  return 2;
}
