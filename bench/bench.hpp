#pragma once
/// \file The benchmarks behind `hmps bench`: each prints a markdown table, optionally writes
/// its rows as JSON, and returns an exit code (0 success, 1 a run failed, 2 bad input).

#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace hmps::bench {

/// `hmps bench kernel [--json FILE]`.
struct BenchOptions {
  std::string json_file;
  int repeats = 7;
  bool full = false;                 ///< static: add the l0 = 0.001 cases (slow)
  std::string model = "stabilised";  ///< static: "seed" or "stabilised"
  std::string out_dir;               ///< static: folder of the table and plots (results/bench)
  double time_limit = 60;            ///< static: wall-time limit of a dynamic run [s]
  /// quality: run only the runs whose name (domain label _ variant) contains it (a
  /// comma-separated list: any item; an item ending in `$` must end the name)
  std::string only;
  bool progress = false;  ///< quality: the SIMP reference's iterations on stderr
  /// multigrid: further analysis case files (e.g. a form's form_edge.json), solved with each cycle
  std::vector<std::string> cases;
};
int run_kernel(const BenchOptions& args);

/// Writes a bench's rows (a JSON array) to `file` atomically, creating its folder; nothing when
/// `file` is empty (no --json). Throws std::runtime_error (the OS error) when it cannot be written.
void write_rows(const std::string& file, const nlohmann::json& rows);

/// `hmps bench static [--full] [--model seed|stabilised]`: time against error per strategy.
int run_static(const BenchOptions& args);

/// `hmps bench formfind [--full]`: the bundled design domains to their forms (case table).
int run_formfind(const BenchOptions& args);

/// `hmps bench quality [--full]`: final forms judged by continuum FE of their own voxels
/// (CalculiX; its columns are skipped when it is absent), the optimiser variants side by side.
int run_quality(const BenchOptions& args);

/// `hmps bench speed [--full]`: the cantilever domain at 32 and 64 (and 128) particles along x
/// to convergence, with the wall-time split (the form-finding speed goal).
int run_speed(const BenchOptions& args);

/// `hmps bench multigrid [--full] [--case FILE ...]`: CG iterations and wall time of Newton
/// per preconditioner and multigrid cycle (V, W): the cantilever family against particle count,
/// the thin plate at 10⁵ and 3 × 10⁵ particles (--full: 10⁶), and the given case files.
int run_multigrid(const BenchOptions& args);

/// `hmps bench memory [--full] [--only SHAPE]`: peak RSS per particle and the time split of one
/// static solve of a solid block (10⁵, 10⁶ particles; --full 10⁷) and a thin plate (10⁵,
/// 3 × 10⁵; --full 10⁶), each in a child process.
int run_memory(const BenchOptions& args);

/// The analysis case JSON of about `target` particles (steel, Newton to 10⁻⁶, no frames):
/// "block", a 4 : 1 : 1 cantilever clamped at x = 0 under a tip load; "plate", a square plate
/// eight particles thick (l0 = 2 mm) on four clamped corner patches under a load on its top
/// layer (the sparse domain: most of its particles are near a surface).
nlohmann::json static_case(const std::string& shape, double target);

/// `hmps bench voxelize [--json FILE]`.
int run_voxelize(const BenchOptions& args);

}  // namespace hmps::bench
