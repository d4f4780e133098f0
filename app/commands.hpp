#pragma once
/// \file The hmps subcommands. Exit codes: 0 success, 1 run failed, 2 bad input.

#include <nlohmann/json.hpp>
#include <string>

namespace hmps::app {

/// `hmps analyze CASE --out DIR`.
struct AnalyzeArgs {
  std::string case_file;
  std::string out_dir;
  int threads = 0;
};
int run_analyze(const AnalyzeArgs& args);

/// `hmps verify [--full] [--json FILE] [--out DIR]`.
struct VerifyArgs {
  bool full = false;
  std::string only;                  ///< run only the cases whose file name contains this
  bool no_sweep = false;             ///< skip the viscosity sweep
  std::string strategy;              ///< override the cases' strategy (e.g. "newton")
  std::string model = "both";        ///< "seed", "stabilised" or "both"
  bool stabilisation_study = false;  ///< run the stabilisation-coefficient study instead
  bool sensitivity_study = false;    ///< run the form finder's sensitivity study instead
  bool no_elastica = false;          ///< skip the elastica rows
  bool no_beams = false;             ///< skip the figure 5 beams
  bool no_buckling = false;          ///< skip the linearised buckling rows
  bool modes = false;                ///< run the natural-frequency study instead
  std::string json_file;
  std::string out_dir = "results/verify";
  std::string cases_dir = HMPS_CASES_DIR;
  int threads = 0;
};
int run_verify(const VerifyArgs& args);
/// The elastica rows of hmps verify: a markdown table and JSON rows; false when a run failed.
bool verify_elastica(const VerifyArgs& args, std::string& markdown, nlohmann::json& rows);
/// The thesis's figure 5 beams in hmps verify (CSV, SVG, VTU, PNG per beam); false on a failure.
bool verify_beams(const VerifyArgs& args, std::string& markdown, nlohmann::json& rows);
/// The linearised buckling rows of hmps verify (columns, portal frame); false on a failure.
bool verify_buckling(const VerifyArgs& args, std::string& markdown, nlohmann::json& rows);
/// `hmps verify --modes`: lowest natural frequencies, seed against stabilised model.
int run_modes_study(const VerifyArgs& args);
/// `hmps verify --stabilisation-study`: cantilever tip deflection against the penalty coefficient.
int run_stabilisation_study(const VerifyArgs& args);
/// `hmps verify --sensitivity-study`: the form finder's sensitivities against re-solves.
int run_sensitivity_study(const VerifyArgs& args);

/// `hmps buckle CASE --out DIR`: linearised buckling.
struct BuckleArgs {
  std::string case_file;
  std::string out_dir;
  int modes = 3;
  int threads = 0;
  double path = 0;  ///< nonlinear check: follow the imperfect path to path × λ1 (0: no)
  double imperfection = 1e-3;  ///< imperfection load along mode 1, as a share of |f_ext| [-]
  /// free length of a clamped–free column [m]: compare the path with its elastica (0: no)
  double elastica_length = 0;
};
int run_buckle(const BuckleArgs& args);

/// `hmps voxelize DOMAIN --out DIR`.
struct VoxelizeArgs {
  std::string domain_file;
  std::string out_dir;
};
int run_voxelize(const VoxelizeArgs& args);

/// `hmps mesh RESULT --out form.stl`.
struct MeshArgs {
  std::string result;  ///< particle VTU or result folder
  std::string out;     ///< STL file
  bool ascii = false;  ///< ASCII instead of binary STL
  std::string units;   ///< "m" or "mm" for the STL; "": the result's summary.json, else m
  int smoothing = 0;   ///< level-set smoothing steps
  double l0 = 0;       ///< spacing [m]; 0: inferred from the particles
  double remesh = 0;   ///< isotropic remeshing target edge [m]; 0: off
};
int run_mesh(const MeshArgs& args);

/// `hmps formfind DOMAIN --out DIR` or `hmps formfind --resume DIR`.
struct FormFindArgs {
  std::string domain_file;
  std::string out_dir;
  std::string resume_dir;  ///< continue the run whose checkpoint is in this folder
  int threads = 0;
  bool quiet = false;        ///< no progress lines
  int stop_after = 0;        ///< stop (as if interrupted) after this many iterations (tests)
  bool whole = false;        ///< solve the whole form even where it and its loads are symmetric
  bool rebuild_all = false;  ///< rebuild every model row each iteration (no incremental update)
};
int run_formfind(const FormFindArgs& args);

/// `hmps bench kernel [--json FILE]`.
struct BenchArgs {
  std::string json_file;
  int repeats = 7;
  bool full = false;                 ///< static: add the l0 = 0.001 cases (slow)
  std::string model = "stabilised";  ///< static: "seed" or "stabilised"
  std::string out_dir;               ///< static: folder of the table and plots (results/bench)
  double time_limit = 60;            ///< static: wall-time limit of a dynamic run [s]
};
int run_bench_kernel(const BenchArgs& args);

/// `hmps bench static [--full] [--model seed|stabilised]`: time against error per strategy.
int run_bench_static(const BenchArgs& args);

/// `hmps bench formfind [--full]`: the bundled design domains to their forms (case table).
int run_bench_formfind(const BenchArgs& args);

/// `hmps bench speed [--full]`: the cantilever domain at 32 and 64 (and 128) particles along x
/// to convergence, with the wall-time split (the form-finding speed goal).
int run_bench_speed(const BenchArgs& args);

/// `hmps picture FRAME.vtu --out PICTURE.png [--field NAME] [--width PX]`.
struct PictureArgs {
  std::string vtu_file;
  std::string out_file;
  std::string field = "von_mises";
  int width = 1200;
};
int run_picture(const PictureArgs& args);

/// `hmps bench multigrid [--full]`: CG iterations and wall time against particle count.
int run_bench_multigrid(const BenchArgs& args);

/// `hmps bench voxelize [--json FILE]`.
int run_bench_voxelize(const BenchArgs& args);

/// Creates `dir` (and parents) and checks that a file can be written there; returns an error
/// message or "" when it is writable.
std::string prepare_output_dir(const std::string& dir);

}  // namespace hmps::app
