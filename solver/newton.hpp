#pragma once
/// \file Static equilibrium by Newton's method with a matrix-free conjugate-gradient solve.

#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "multigrid.hpp"
#include "strategy.hpp"

namespace hmps::solver {

class TangentCG;

/// Settings of solve_newton.
struct NewtonOptions {
  double tolerance = 1e-6;  ///< stop when |V f + f_ext| / |f_ext| < tolerance [-]
  int max_newton = 50;      ///< Newton iterations
  long max_cg = 100000;     ///< conjugate-gradient iterations per Newton step
  int line_search = 12;     ///< halvings of the step before giving up
  Preconditioner preconditioner = Preconditioner::multigrid;  ///< of the CG solves
  MultigridOptions multigrid;  ///< settings of the multigrid preconditioner
  /// Small-strain (linear) analysis: solve K0 u = f_ext with K0 the stiffness at the reference
  /// state (one CG solve from the current u, which warm-starts it); state.H is left at the
  /// solution's deformation gradient for outputs.
  bool linear = false;
  double load_scale = 1;  ///< factor on model.load (the path solver's load level) [-]
};

/// Work counts of a Newton solve.
struct NewtonStats {
  int newton_iterations = 0;  ///< Newton steps taken
  long cg_iterations = 0;     ///< conjugate-gradient iterations in all
};

/// The record of a static state: `newton` iterations done, relative `residual` [-], load factor
/// `load_scale` [-], elastic energy and min det F from the stress pass `sums` at state.u, and the
/// external work load_scale · f_ext · u [J].
StepInfo static_step_info(const Model& model, const State& state, const StressSums& sums,
                          int newton, double residual, double load_scale);

/// The CG tolerance of a Newton step at relative residual `rel` (the forcing term), relative to
/// the step's right-hand side: 0.1 · options.tolerance / rel, so that Newton aims a decade below
/// its target, within [1e-14, 0.1]; for a linear solve, which reaches the target in one step,
/// 0.5 · options.tolerance / rel within [1e-14, 0.5]. The serial and the distributed Newton
/// solves both take it from here.
double newton_forcing(const NewtonOptions& options, double rel);

/// The message of a Newton solve stopped at `iteration` because no step of the line search
/// reduced the residual norm.
std::string newton_no_descent_message(int iteration);

/// The message of a Newton solve that reached options.max_newton at relative `residual` [-].
std::string newton_limit_message(int max_newton, double residual);

/// Solves V f(u) + f_ext = 0 (or, with options.linear, f_ext − K0 u = 0) on the free components by
/// Newton's method: each step solves K du = r (K = −V ∂f/∂u from tangent_product, symmetric) by
/// conjugate gradients with a forcing tolerance that aims at the final tolerance, then backtracks
/// on |r|. The same discrete equilibrium as the dynamic strategies. Stop::diverged when K is not
/// positive definite along a search direction (a stability loss) or no step reduces the residual.
/// `cg`: a solver built for `model` with options' preconditioner and multigrid settings, whose
/// preconditioner (the multigrid hierarchy, built from the model alone) and work vectors are
/// reused, e.g. across the load cases of one form or the increments of a load path; nullptr: one
/// of its own. Converged, `state` holds the solution's stress fields (H) with its u.
StaticResult solve_newton(const Model& model, State& state, const NewtonOptions& options,
                          NewtonStats* stats = nullptr, TangentCG* cg = nullptr);

/// A static solve in the form of solve_newton without a reused solver: the serial one, or the
/// distributed one of an MPI run (distributed::static_solve()); empty: solve_newton. Converged,
/// the state holds its solution's stress fields, as solve_newton's.
using StaticSolve =
    std::function<StaticResult(const Model&, State&, const NewtonOptions&, NewtonStats*)>;

/// Settings of solve_newton_path.
struct PathOptions {
  NewtonOptions newton;        ///< per increment (tolerance, preconditioner); load_scale is set
  double initial_step = 0.25;  ///< first load-factor increment [-]
  double min_step = 1e-4;      ///< smallest increment before giving up [-]
  int fast_iterations = 5;     ///< an increment converged within this many Newton iterations
                               ///< enlarges the next one by 1.5
};

/// Called at every converged increment with its load factor and state.
using PathObserver = std::function<void(double load_factor, const State& state)>;

/// Follows the equilibrium path in load from factor `from` (the state's displacement must be its
/// equilibrium) to `to` by Newton with automatic increments: a failed increment (no convergence,
/// a non-positive-definite tangent, no descent) is retried with half the step from the last
/// converged state, a fast one enlarges the next by 1.5; each increment starts from the secant
/// through the last two equilibria. Stop::diverged when the step falls
/// below min_step (the message names the load factor reached); the state is then the last
/// converged one; converged, the state holds the solution's stress fields, as solve_newton's.
/// Every increment reuses `cg` (as solve_newton does), or one solver built for the whole path.
StaticResult solve_newton_path(const Model& model, State& state, double from, double to,
                               const PathOptions& options, NewtonStats* stats = nullptr,
                               const PathObserver& observer = {}, TangentCG* cg = nullptr);

}  // namespace hmps::solver
