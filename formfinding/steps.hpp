#pragma once
/// \file The steps of one form-finding iteration (formfind.cpp calls them in order): analyse the
/// form, check its nonlinearity, buckling pass, process the sensitivities, decide the stop, next
/// volume target, update the design, write the frame and the history, report progress.

#include <Eigen/Core>
#include <chrono>
#include <string>
#include <vector>

#include "formfind.hpp"
#include "inner.hpp"
#include "loop_state.hpp"
#include "update.hpp"

namespace hmps::formfinding {

/// What stays fixed during a run (the steps read it, never change it).
struct Run {
  const io::Domain& domain;
  const formfinding::Settings& settings;  ///< domain.form_finding
  const Sites& sites;
  const FormFindOptions& options;
  long target_final = 0;  ///< solid design sites of the final form
  long volume_slack = 0;  ///< |design − target_final| within which the volume counts as reached
  std::chrono::steady_clock::time_point start;  ///< when form_find was called
  bool write() const { return !options.out_dir.empty(); }
};

/// The constant part of a run: the final volume (at least one site) and the slack of the volume
/// test, the larger of the largest mirror orbit and half a percent of the design sites (the
/// cleanup after an update may take a few more than the target; the next update adds them
/// back).
Run make_run(const io::Domain& domain, const Settings& settings, const Sites& sites,
             const FormFindOptions& options, std::chrono::steady_clock::time_point start);

/// Digest (16 hex digits) of the domain's canonical JSON and its STL files: a resumed run
/// refuses a domain that was edited since the checkpoint was written.
std::string domain_digest(const io::Domain& domain);

/// The state before iteration 0: everything solid, the target the full design, zero warm starts.
LoopState initial_state(const Run& run);

/// The state of `run`'s checkpoint; throws io::InputError when it belongs to another domain,
/// spacing or number of load cases.
LoopState resumed_state(const Run& run);

/// Inner analysis of the current form (linear or nonlinear as the state says), warm-started and
/// with the incremental model `cache` (may be null); records its work in `rec`.
InnerResult analyse_form(const Run& run, LoopState& state, IterationRecord& rec, InnerCache* cache);

/// Whether iteration k measures the nonlinearity (automatic analysis, still linear, every
/// nonlinearity_interval iterations).
bool nonlinearity_check_due(const Settings& settings, const LoopState& state, int k);

/// The nonlinear equilibrium from the linear solution `ir`: records |C_nl − C_lin| / C_nl (inf
/// when there is none: the analysis stays linear), and when it exceeds the tolerance switches
/// the run to nonlinear analyses and replaces `ir` by the nonlinear result.
void check_nonlinearity(const Run& run, LoopState& state, IterationRecord& rec, InnerResult& ir,
                        InnerCache* cache);

/// Buckling pass of the current form when due (λ1 and the indicator into `rec` and the state);
/// with buckling "avoid" the indicator raises the sensitivity of buckling-prone particles in `ir`.
void buckling_step(const Run& run, LoopState& state, IterationRecord& rec, InnerResult& ir);

/// The update's sensitivity from the inner analysis's: filtered, averaged with the previous
/// iteration's (history_average) and symmetrised over the mirror orbits.
Eigen::VectorXd process_sensitivities(const Run& run, const LoopState& state,
                                      const Eigen::VectorXd& sensitivity);

/// The rules of the stop decision.
struct StopRule {
  long target_final = 0;     ///< solid design sites wanted at the end
  long volume_slack = 0;     ///< the volume counts as reached within this many sites
  double tolerance = 1e-3;   ///< on the objective's change over 2 × 5 iterations [-]
  int max_iterations = 100;  ///< the iteration limit
};

/// What the stop decision found.
struct StopDecision {
  bool stop = false;                  ///< the analysed form is the result
  Status status = Status::converged;  ///< why, when stop
  double change = 0;  ///< relative change of the objective's 5-iteration sums (inf: < 10 iters)
};

/// Relative change of the objective's sum over the last 5 iterations (the earlier ones in
/// `history`, then `current`) against the 5 before; inf with fewer than 10 in all.
double objective_change(const std::vector<IterationRecord>& history, double current);

/// The stationary stop's test on the records of the earlier iterations: over the last 5
/// updates nothing was removed, the cleanup took back exactly what was added, and the analysed
/// form kept `particles` particles (so the design cannot move toward the target any more).
bool is_stationary(const std::vector<IterationRecord>& history, long particles);

/// The stop decision after analysing iteration `current` whose form has `design` solid design
/// sites: converged when the volume is reached and the objective steady; stationary when the
/// design can no longer move (is_stationary) and the objective is steady; max_iterations at the
/// limit; else go on.
StopDecision decide_stop(const StopRule& rule, const std::vector<IterationRecord>& history,
                         const IterationRecord& current, long design);

/// The volume schedule: V_{k+1} = max(V*, V_k (1 − ER)) above the final volume V*, and
/// min(V*, V_k (1 + ER)) below it [solid design sites].
long next_volume_target(long current, long target_final, double evolution_rate);

/// Whether the supported sites of the solid set hold every rigid-body motion
/// (solver::free_rigid_motion of its particles).
bool supports_hold(const Sites& sites, const std::vector<std::uint8_t>& solid);

/// The BESO threshold step's outcome on a solid set (beso_update's result and what it changed).
struct ThresholdStep {
  std::vector<std::uint8_t> solid;  ///< the solid set after the threshold step [site]
  UpdateCounts counts;              ///< sites it removed and added
};

/// BESO update of the state's solid set toward state.target with `alpha`, then the cleanup
/// rules; counts into `rec`. `step`: the threshold step already taken on the state's solid set
/// with this `alpha` (certified_update's last decision), which is then not ranked again.
/// Returns "" or the cleanup's problem (a frozen site fails a rule).
std::string update_design(const Run& run, LoopState& state, const Eigen::VectorXd& alpha,
                          IterationRecord& rec, const ThresholdStep* step = nullptr);

/// update_design made (nearly) independent of the inner solve's error: the form (solved to
/// settings.inner_tolerance, `ir`, `alpha`) is re-solved a decade tighter (warm-started from its
/// solution; with `cache`, its model and preconditioner reused) and its sensitivity processed
/// again until two successive solutions decide the same update, or the tolerance reaches
/// settings.decision_tolerance (0: no re-solve); then update_design with the last one. What
/// decides an update is the threshold step's solid set (the cleanup rules are a function of
/// it), or with min_member_size (a refill ranks again after the cleanup) the whole update.
/// Solutions whose errors lie below the sensitivity gaps at the update's cut then give the same
/// form whichever preconditioner, thread or rank count produced them; two agreeing solutions do
/// not prove that (they share the first one's slowest error components and the previous
/// iteration's solution in the history average), so this is a heuristic. `ir`, `alpha` and `rec`'s
/// compliances and objective end as the last solution's (this iteration's stop decision took the
/// first one's); the re-solves' work counts in `rec` (newton, cg, build_s, solve_s, rechecks).
std::string certified_update(const Run& run, LoopState& state, InnerResult& ir,
                             Eigen::VectorXd& alpha, IterationRecord& rec, InnerCache* cache);
/// With buckling "avoid": the buckling indicator of the state's last buckling pass added to
/// `ir`'s sensitivity (buckling-prone particles count as if they stored more energy).
void add_buckling_sensitivity(const Run& run, const LoopState& state, InnerResult& ir);
/// frame_KKKK.vtu of the analysed form (the solid set before this iteration's update, or the
/// final one when `final`) with its fields, and form.pvd listing every frame so far.
void write_frame(const Run& run, LoopState& state, int k, const InnerResult& ir,
                 const Eigen::VectorXd& alpha, bool final);

/// Whether iteration k writes a frame (every frame_interval iterations, and the last).
bool frame_due(const Run& run, int k, bool final);

/// history.csv and history.svg of the state's history.
void write_history(const Run& run, const LoopState& state);

/// The progress line of iteration `rec` on stderr: C/C0, volume, update counts, inner work,
/// seconds per iteration over the `iterations` of this call and a lower bound of the time left.
void report_progress(const Run& run, const LoopState& state, const IterationRecord& rec,
                     int iterations);

/// The final message of a run that stops with `decision` at `design` solid design sites.
std::string stop_message(const Run& run, const StopDecision& decision, long design);

/// Equal-mass uniform thinning: the objective of the full domain whose design sites have E and
/// self-weight times the final form's design volume fraction, non-design sites as they are (the
/// same mass as the form) [J] (NaN when that analysis fails).
double thinning_baseline(const Run& run, const LoopState& state);

}  // namespace hmps::formfinding
