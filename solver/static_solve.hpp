#pragma once
/// \file Static solutions with the dynamic solver: dynamic relaxation and dynamic load increment.

#include <functional>
#include <string>

#include "model.hpp"
#include "state.hpp"

namespace hmps::solver {

/// Preconditioner of the conjugate-gradient solves.
enum class Preconditioner {
  none,          ///< plain CG
  block_jacobi,  ///< inverse 3×3 diagonal blocks of the reference stiffness
  multigrid,     ///< geometric multigrid V-cycle (multigrid.hpp); block Jacobi below 4,000
                 ///< particles, where it does not pay
};

/// How the static load is applied.
enum class Strategy {
  relaxation,      ///< full load from t = 0; the damped motion settles (thesis: 動的緩和法)
  load_increment,  ///< load ramped linearly over ramp_time, then held (thesis: 動的荷重増分法)
  newton,          ///< Newton–CG on the static equations (solve_newton), no time stepping
  fire,            ///< FIRE relaxation (Bitzek et al. 2006): velocity mixing toward the force,
                   ///< reset on uphill motion, adaptive time step up to StaticOptions::dt
  adr,             ///< adaptive dynamic relaxation (after Kilic and Madenci 2010): fictitious
                   ///< diagonal masses from a spectral bound, damping from a Rayleigh quotient
};

/// Settings of a static solve. Defaults are what `hmps analyze` uses.
struct StaticOptions {
  Strategy strategy = Strategy::relaxation;  ///< load application
  double dt = 0;              ///< time step [s]; must be set (see stable_time_step)
  double nu = 0;              ///< MPS viscosity ν_mps [m²/s]; 0 disables the viscosity pass
  double tolerance = 1e-6;    ///< stop when both convergence measures fall below it [-]
  long max_steps = 1000000;   ///< step limit; reaching it is a failure (Stop::step_limit)
  double ramp_time = 0;       ///< load_increment: ramp duration [s]
  double divergence_ratio = 3;  ///< diverged when kinetic + elastic > ratio · external work
  long check_interval = 1;    ///< steps between convergence checks (1 = every step)
};

/// Why a solve stopped.
enum class Stop { converged, step_limit, diverged };

/// What one step reports to an observer.
struct StepInfo {
  long step = 0;               ///< completed steps
  double time = 0;             ///< simulated time [s]
  double load_scale = 0;       ///< current load factor [-]
  double kinetic = 0;          ///< kinetic energy [J]
  double elastic = 0;          ///< elastic energy at the start of the step [J]
  double external_work = 0;    ///< work of the external load [J]
  double residual = 0;         ///< |f_int + f_ext| / |f_ext| over free components [-]
  double kinetic_ratio = 0;    ///< sqrt(kinetic / elastic) [-]
  double min_det = 1;          ///< min det F [-]
};

/// Result of a static solve.
struct StaticResult {
  Stop stop = Stop::step_limit;  ///< why it stopped
  std::string message;           ///< human-readable reason (cause and step for divergence)
  StepInfo last;                 ///< the last step's measures
};

/// Called after every step with the step's measures and the state; return false to abort.
using StepObserver = std::function<bool(const StepInfo&, const State&)>;

/// Runs symplectic Euler from `state` until the static equilibrium under model.load is reached:
/// converged when, with the full load applied, the relative residual
/// |V f + f_ext| / |f_ext| and the kinetic ratio sqrt(KE / W_elastic) are both below the
/// tolerance (the residual alone vanishes whenever an oscillation passes the equilibrium).
/// Diverged when a value is not finite, det F ≤ 0, or kinetic + elastic energy exceeds
/// divergence_ratio × external work (an unstable run can saturate without NaN).
StaticResult solve_static(const Model& model, State& state, const StaticOptions& options,
                          const StepObserver& observer = {});

/// Load factor at time t [s] for the strategy.
double load_scale_at(const StaticOptions& options, double t);

}  // namespace hmps::solver
