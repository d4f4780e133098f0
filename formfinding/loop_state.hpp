#pragma once
/// \file The changing state of a form-finding run: one record per iteration and the loop state
/// that the steps update (saved as the checkpoint after every iteration).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

namespace hmps::formfinding {

/// One row of history.csv.
struct IterationRecord {
  int iteration = 0;               ///< 0: the full design domain
  std::vector<double> compliance;  ///< per load case [J]
  double objective = 0;            ///< Σ weight · compliance [J]
  double volume_fraction = 0;      ///< solid design sites / design sites [-]
  long particles = 0;              ///< particles analysed
  long removed = 0, added = 0;     ///< by the threshold update after this analysis
  long cleaned = 0;                ///< removed by the cleanup rules after the update
  long newton = 0, cg = 0;         ///< inner iterations of this analysis (re-solves included)
  long rechecks = 0;               ///< re-solves a decade tighter that checked the update
  bool linear = false;             ///< the inner analysis was linear
  double nonlinearity = -1;        ///< |C_nl − C_lin| / C_nl when measured, else −1; inf when
                                   ///< the check found no nonlinear equilibrium
  std::string nonlinear_message;   ///< why the check found none (nonlinearity = inf)
  double build_s = 0, solve_s = 0, update_s = 0, io_s = 0;  ///< wall times [s]
  double buckling_factor = -1;  ///< λ1 of the buckling pass; −1 none, 0 no mode found
  double buckling_s = 0;        ///< wall time of the buckling pass [s]
};

/// How a run ended.
enum class Status {
  converged,       ///< volume fraction reached and the objective's change below the tolerance
  stationary,      ///< the design no longer changes (every addition removed again by the
                   ///< cleanup rules) and the objective is steady, short of the target volume
  max_iterations,  ///< the iteration limit
  interrupted,     ///< Ctrl-C or FormFindOptions::stop_after; a checkpoint is left
  failed,          ///< see the message
};

/// Everything the loop needs to continue exactly where it stopped; the steps of formfind.cpp
/// update it in place, and checkpoint.hpp saves it after every iteration.
struct LoopState {
  std::string domain_file;               ///< absolute path of the domain JSON
  std::string domain_digest;             ///< digest of its canonical JSON (checked on resume)
  int sites = 0;                         ///< number of sites (checked on resume)
  double l0 = 0;                         ///< spacing [m] (checked on resume)
  int next_iteration = 0;                ///< the iteration to run next
  bool done = false;                     ///< the loop has finished (status below)
  int status = 0;                        ///< Status when done
  std::string message;                   ///< final message when done
  bool linear = true;                    ///< the inner analysis is linear
  long target = 0;                       ///< current target of solid design sites
  double solid_objective = 0;            ///< objective of the full domain [J]
  std::vector<std::uint8_t> solid;       ///< solid mask over the sites
  std::vector<std::uint8_t> pinned;      ///< sites the update may not remove
  std::vector<std::uint8_t> warm_valid;  ///< sites whose warm-start displacement is valid
  Eigen::VectorXd alpha_prev;            ///< previous averaged sensitivity (empty: none)
  Eigen::VectorXd buckling_indicator;    ///< the last buckling pass's indicator (empty: none)
  std::vector<Eigen::Matrix3Xd> warm;    ///< per load case, warm-start displacements [m], 3×n
  std::vector<IterationRecord> history;  ///< the finished iterations
  std::vector<int> frames;               ///< iterations with a ParaView frame
  bool mirrored = false;                 ///< the last analysis solved only the symmetric part
  long solved_particles = 0;             ///< particles of the last analysis's model
};

}  // namespace hmps::formfinding
