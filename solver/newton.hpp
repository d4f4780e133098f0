#pragma once
/// \file Static equilibrium by Newton's method with a matrix-free conjugate-gradient solve.

#include "static_solve.hpp"

namespace hmps::solver {

/// Settings of solve_newton.
struct NewtonOptions {
  double tolerance = 1e-6;  ///< stop when |V f + f_ext| / |f_ext| < tolerance [-]
  int max_newton = 50;      ///< Newton iterations
  long max_cg = 100000;     ///< conjugate-gradient iterations per Newton step
  int line_search = 12;     ///< halvings of the step before giving up
  bool block_jacobi = true; ///< precondition CG with the inverse 3×3 diagonal blocks of K
  /// Small-strain (linear) analysis: solve K0 u = f_ext with K0 the stiffness at the reference
  /// state (one CG solve from the current u, which warm-starts it); state.H is left at the
  /// solution's deformation gradient for outputs.
  bool linear = false;
};

/// Work counts of a Newton solve.
struct NewtonStats {
  int newton_iterations = 0;  ///< Newton steps taken
  long cg_iterations = 0;     ///< conjugate-gradient iterations in all
};

/// The 3×3 diagonal blocks of the small-strain stiffness K = −V ∂f/∂u at the reference state,
/// exactly: K_ii = V Σ_k [μ |c_ki|² I + (λ + μ) c_ki c_kiᵀ], with c_ki = A_k⁻¹ w0 r0_ki for
/// the neighbours i of k and c_kk = −A_k⁻¹ Σ_j w0 r0_kj. Column-major, 9×n.
Eigen::Matrix<double, 9, Eigen::Dynamic> stiffness_diagonal_blocks(const Model& model);

/// Solves V f(u) + f_ext = 0 (or, with options.linear, f_ext − K0 u = 0) on the free components by Newton's method: each step solves
/// K du = r (K = −V ∂f/∂u from tangent_product, symmetric) by conjugate gradients with a
/// forcing tolerance that aims at the final tolerance, then backtracks on |r|. The same discrete
/// equilibrium as the dynamic strategies. Stop::diverged when K is not positive definite along
/// a search direction (a stability loss) or no step reduces the residual.
StaticResult solve_newton(const Model& model, State& state, const NewtonOptions& options,
                          NewtonStats* stats = nullptr);

}  // namespace hmps::solver
