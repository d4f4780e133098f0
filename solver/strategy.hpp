#pragma once
/// \file The vocabulary of the static solves: strategies, preconditioners, the measures of a
/// step and the result (dynamics.hpp and newton.hpp implement them).

#include <functional>
#include <string>

#include "state.hpp"

namespace hmps::solver {

/// Preconditioner of the conjugate-gradient solves.
enum class Preconditioner {
  none,          ///< plain CG
  block_jacobi,  ///< inverse 3×3 diagonal blocks of the reference stiffness
  multigrid,     ///< geometric multigrid V-cycle (multigrid.hpp); block Jacobi below
                 ///< MultigridOptions::min_particles, where it does not pay
};

/// How a multigrid level's cycle visits the next coarser level (MultigridOptions::cycle).
enum class MultigridCycle {
  v,  ///< once: a V-cycle
  /// twice, the second time on the residual the first correction left (a W-cycle; once above
  /// the factorised coarsest level)
  w,
  /// W where the hierarchy has a semi-coarsened level (a body thin along some axis: a plate, a
  /// shell), else V
  automatic,
};

/// How the static load is applied.
enum class Strategy {
  relaxation,      ///< full load from t = 0; the damped motion settles (thesis: 動的緩和法)
  load_increment,  ///< load ramped linearly over ramp_time, then held (thesis: 動的荷重増分法)
  newton,          ///< Newton–CG on the static equations (solve_newton), no time stepping
  fire,            ///< FIRE relaxation (Bitzek et al. 2006): velocity mixing toward the force,
                   ///< reset on uphill motion, adaptive time step up to DynamicOptions::dt
  adr,             ///< adaptive dynamic relaxation (after Kilic and Madenci 2010): fictitious
                   ///< diagonal masses from a spectral bound, damping from a Rayleigh quotient
};

/// Why a solve stopped.
enum class Stop { converged, step_limit, diverged };

/// What one step reports to an observer.
struct StepInfo {
  long step = 0;             ///< completed steps
  double time = 0;           ///< simulated time [s]
  double load_scale = 0;     ///< current load factor [-]
  double kinetic = 0;        ///< kinetic energy [J]
  double elastic = 0;        ///< elastic energy at the start of the step [J]
  double external_work = 0;  ///< work of the external load [J]
  double residual = 0;       ///< |f_int + f_ext| / |f_ext| over free components [-]
  double kinetic_ratio = 0;  ///< sqrt(kinetic / elastic) [-]
  double min_det = 1;        ///< min det F [-]
};

/// Result of a static solve.
struct StaticResult {
  Stop stop = Stop::step_limit;  ///< why it stopped
  std::string message;           ///< human-readable reason (cause and step for divergence)
  StepInfo last;                 ///< the last step's measures
};

/// Called after every step with the step's measures and the state; return false to abort.
using StepObserver = std::function<bool(const StepInfo&, const State&)>;

}  // namespace hmps::solver
