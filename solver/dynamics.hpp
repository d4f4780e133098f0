#pragma once
/// \file Static solutions with the dynamic solver: dynamic relaxation and dynamic load increment.

#include <functional>
#include <string>

#include "model.hpp"
#include "state.hpp"
#include "strategy.hpp"

namespace hmps::solver {

/// Settings of a static solve. Defaults are what `hmps analyze` uses.
struct DynamicOptions {
  Strategy strategy = Strategy::relaxation;  ///< load application
  double dt = 0;                             ///< time step [s]; must be set (see stable_time_step)
  double nu = 0;                ///< MPS viscosity ν_mps [m²/s]; 0 disables the viscosity pass
  double tolerance = 1e-6;      ///< stop when both convergence measures fall below it [-]
  long max_steps = 1000000;     ///< step limit; reaching it is a failure (Stop::step_limit)
  double ramp_time = 0;         ///< load_increment: ramp duration [s]
  double divergence_ratio = 3;  ///< diverged when kinetic + elastic > ratio · external work
  long check_interval = 1;      ///< steps between convergence checks (1 = every step)
};

/// Runs symplectic Euler from `state` until the static equilibrium under model.load is reached:
/// converged when, with the full load applied, the relative residual
/// |V f + f_ext| / |f_ext| and the kinetic ratio sqrt(KE / W_elastic) are both below the
/// tolerance (the residual alone vanishes whenever an oscillation passes the equilibrium).
/// Diverged when a value is not finite, det F ≤ 0, or kinetic + elastic energy exceeds
/// divergence_ratio × external work (an unstable run can saturate without NaN).
StaticResult solve_dynamic(const Model& model, State& state, const DynamicOptions& options,
                           const StepObserver& observer = {});

/// Load factor at time t [s] for the strategy.
double load_scale_at(const DynamicOptions& options, double t);

}  // namespace hmps::solver
