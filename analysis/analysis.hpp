#pragma once
/// \file One analysis run from a case: time step, static solve, history, ParaView output.

#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include "case_model.hpp"
#include "io/case_format.hpp"
#include "solver/dynamics.hpp"
#include "solver/newton.hpp"
#include "solver/time_step.hpp"

namespace hmps::analysis {

/// A case with its model and resolved time-step settings, ready to run.
struct PreparedCase {
  io::AnalysisCase spec;
  CaseModel cm;
  solver::Spectrum spectrum;
  double nu = 0;         ///< MPS viscosity used [m²/s]
  double alpha = 0;      ///< α used in dt = α l0 / c
  double alpha_max = 0;  ///< computed stability limit of α for nu
  double dt = 0;         ///< time step [s]
  double ramp_time = 0;  ///< load_increment ramp used [s]
};

/// Default β = ν dt / l0² when the viscosity is not given.
constexpr double kDefaultBeta = 0.1;
/// Default α as a fraction of the computed stability limit.
constexpr double kDefaultAlphaFraction = 0.9;

/// Builds the model and resolves α, ν and dt. Throws InputError (path /solver/alpha) when a
/// given α exceeds the stability limit for the viscosity.
PreparedCase prepare_case(const io::AnalysisCase& spec,
                          double max_particles = solver::kDefaultMaxParticles);

/// Options of run_analysis.
struct RunOptions {
  std::filesystem::path out_dir;  ///< where files go; empty: write nothing
  int threads = 0;                ///< 0: the case's setting (0 there: all cores)
  bool progress = false;          ///< progress line on stderr
  bool keep_history = false;      ///< keep the history rows in the result
  bool keep_fields = false;       ///< keep the final per-particle fields in the result
  /// Called with every history row's step (each history_interval steps; a Newton solve once at
  /// its end); returning false stops the run there (stop step_limit, "aborted by observer").
  std::function<bool(const solver::StepInfo&)> on_step;
  /// The newton strategy's solve; empty: solver::solve_newton. The MPI build passes the
  /// distributed one (distributed::static_solve()), which every rank calls.
  solver::StaticSolve static_solve;
  int ranks = 1;  ///< MPI ranks of static_solve (written to summary.json when more than one)
};

/// One history row: step measures plus the probe values.
struct HistoryRow {
  solver::StepInfo info;
  std::vector<double> probes;
};

/// What a run produced.
struct AnalysisResult {
  solver::StaticResult solve;  ///< stop reason, last step
  std::vector<std::string> probe_names;
  std::vector<double> probes;       ///< final probe values (SI units)
  std::vector<HistoryRow> history;  ///< when keep_history
  double wall_s = 0;                ///< wall time of the solve [s]
  int threads = 1;                  ///< threads used
  long cg_iterations = 0;           ///< newton: conjugate-gradient iterations in all
  /// With keep_fields: the reference positions X [m] (3×n), the final displacements u [m]
  /// (3×n) and von Mises stresses [Pa] (n) of the model's particles.
  Eigen::Matrix3Xd positions, displacement;
  Eigen::VectorXd von_mises;
  solver::TensorField stress;  ///< with keep_fields: Cauchy stress [Pa], column-major 3×3, 9×n
  Eigen::VectorXd det_F;       ///< with keep_fields: det F per particle [-]
  double compliance = 0;       ///< f_ext · u of the final state [J]
};

/// Probe values (region means of displacement [m] or Cauchy stress [Pa]) for the state.
std::vector<double> evaluate_probes(const PreparedCase& pc, const solver::State& state);

/// Runs the static solve; writes summary.json, history.csv, particles.pvd and frames into
/// out_dir when it is set (each file atomically). Returns the result; never throws for a
/// diverged or unconverged run (see result.solve.stop).
AnalysisResult run_analysis(const PreparedCase& pc, const RunOptions& options);

/// Name of a solver::Strategy as written in JSON ("relaxation", "load_increment", "newton").
const char* strategy_name(solver::Strategy s);

/// Name of a solver::Stop value as written in summaries ("converged", "step_limit", "diverged").
const char* stop_name(solver::Stop s);

}  // namespace hmps::analysis
