#pragma once
/// \file The form-finding loop: inner HMPS analyses and bidirectional particle updates (BESO).

#include <Eigen/Core>
#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "inner.hpp"
#include "io/domain_format.hpp"
#include "loop_state.hpp"
#include "settings.hpp"
#include "sites.hpp"

namespace hmps::formfinding {

/// Settings of a run that are not part of the domain (those are Settings).
struct FormFindOptions {
  std::filesystem::path out_dir;  ///< output folder; empty: write nothing
  bool resume = false;            ///< continue from out_dir/checkpoint.bin
  bool progress = false;          ///< a progress line per iteration on stderr
  double re_factor = 2.1;         ///< radius of influence re / l0 of the inner analysis
  /// Solve only the symmetric part of a symmetric domain under symmetric loads (InnerOptions::
  /// mirror); false: the whole form (comparisons). The buckling pass always takes the whole.
  bool mirror = true;
  /// Rebuild only the model rows near the changed surface (InnerCache); false: every row each
  /// iteration (comparisons; the models are identical).
  bool incremental = true;
  /// Stop as if interrupted after this many iterations of this call (0: never); for tests.
  int stop_after = 0;
  /// Refuse a domain with more particles than this (geometry::voxelize's estimate); 0: what
  /// the machine's memory holds at solver::kFormFindBytesPerParticle per site, at most
  /// geometry::kDefaultMaxParticles.
  double max_particles = 0;
  /// Set from outside (Ctrl-C): the loop stops after the current iteration's checkpoint.
  const std::atomic<bool>* interrupt = nullptr;
  /// Called on the calling thread after every iteration, with its record, the sites and the
  /// solid mask over them after its update (a live plot, the Python module's callback);
  /// returning false stops the loop as an interrupt does, after the iteration's checkpoint.
  std::function<bool(const IterationRecord&, const Sites&, const std::vector<std::uint8_t>& solid)>
      on_iteration;
  /// The inner static solves (InnerOptions::static_solve); empty: the serial ones. The MPI
  /// build passes the distributed solve, and every rank runs the same loop (rank 0 with
  /// out_dir, the others without).
  solver::StaticSolve static_solve;
};

/// The result of form_find.
struct FormFindResult {
  Status status = Status::failed;
  std::string message;
  std::vector<IterationRecord> history;
  std::vector<std::uint8_t> solid;  ///< final solid mask over the sites
  Eigen::Matrix3Xd particles;       ///< final particle centres [m], 3×n (also when interrupted)
  double solid_objective = 0;       ///< objective of the full design domain [J]
  /// Uniform thinning to the final mass: the full domain whose design sites have E and
  /// self-weight times the final design volume fraction (non-design sites and the other loads
  /// unchanged) [J].
  double baseline_objective = 0;
  double final_objective = 0;  ///< objective of the final form [J]
  double wall_s = 0;           ///< wall time of this call [s]
  int ranks = 1;  ///< MPI ranks of the inner solves (set by the caller; summary.json when > 1)
  std::shared_ptr<const Sites> sites;  ///< the candidate lattice (loads, supports, roles)
  Settings settings;                   ///< the settings of the run
  bool linear = true;                  ///< the last inner analysis was linear
  bool mirrored = false;               ///< the last inner analysis solved only the symmetric part
  long solved_particles = 0;           ///< particles of that analysis's model (its real particles)
  double final_buckling_factor = -1;   ///< λ1 of the final form (buckling report/avoid), −1: off
};

/// Runs the form finding of `domain` with `settings` (read_settings(domain)). Writes into out_dir
/// (when set): checkpoint.bin every iteration, history.csv, history.svg, frames and
/// form.pvd, and at the end summary.json (form.stl and the re-analysis are the caller's,
/// see report.hpp). Throws io::InputError for an unusable domain or checkpoint.
FormFindResult form_find(const io::Domain& domain, const Settings& settings,
                         const FormFindOptions& options);

/// Prepares `out_dir` for a run: removes the temporary files a killed run left
/// (".NAME.tmpPID") and, unless `resume`, the outputs of an earlier run (frames, checkpoint,
/// form.*, summary, history, report); other files stay. Throws io::InputError (path "--out")
/// when out_dir names a file.
void clean_output_dir(const std::filesystem::path& out_dir, bool resume);

/// Sums over a run's history (summary.json's time split, the benches' tables).
struct RunTotals {
  double build_s = 0, solve_s = 0, update_s = 0, io_s = 0;  ///< wall times [s]
  long newton = 0, cg = 0;                                  ///< inner iterations
  long linear = 0;  ///< iterations whose inner analysis was linear
  long solves = 0;  ///< inner analyses (a nonlinearity check and the update check's re-solves too)
  long rechecks = 0;  ///< the update check's re-solves
};
RunTotals run_totals(const std::vector<IterationRecord>& history);

/// Name of a Status as written in summaries.
const char* status_name(Status s);

}  // namespace hmps::formfinding
