#pragma once
/// \file Static equilibrium by Newton's method with a matrix-free conjugate-gradient solve.

#include <functional>
#include <memory>
#include <vector>

#include "kernels.hpp"
#include "multigrid.hpp"
#include "static_solve.hpp"

namespace hmps::solver {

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

/// The 3×3 diagonal blocks of the small-strain stiffness K = −V ∂f/∂u at the reference state,
/// exactly: K_ii = V Σ_k [μ |c_ki|² I + (λ + μ) c_ki c_kiᵀ], with c_ki = A_k⁻¹ w0 r0_ki for
/// the neighbours i of k and c_kk = −A_k⁻¹ Σ_j w0 r0_kj. Column-major, 9×n.
Eigen::Matrix<double, 9, Eigen::Dynamic> stiffness_diagonal_blocks(const Model& model);

/// Inverse 3×3 diagonal blocks of the reference stiffness, with the rows and columns of fixed
/// components replaced by the identity (the block-Jacobi preconditioner).
std::vector<Eigen::Matrix3d> block_jacobi_inverse(const Model& model);

/// Preconditioned conjugate gradients on the tangent stiffness K = −V ∂f/∂u (free components),
/// matrix-free through tangent_product. Allocates its work vectors once.
class TangentCG {
 public:
  /// Builds the preconditioner (for multigrid its level hierarchy) for `model`.
  TangentCG(const Model& model, Preconditioner preconditioner,
            const MultigridOptions& multigrid = {});
  ~TangentCG();
  /// K v at the stresses of `state` (state.H current), fixed components zeroed [N/m].
  void apply(const State& state, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& out);
  /// Solves K x = b from x = 0 until |r| ≤ tol |b| or max_it iterations; returns the iterations.
  /// Returns −1 when p·Kp ≤ 0 for a search direction p (K not positive definite); then
  /// `curvature` holds that p·Kp.
  long solve(const State& state, const Eigen::Matrix3Xd& b, Eigen::Matrix3Xd& x, double tol,
             long max_it);
  double curvature = 0;  ///< p·Kp of the last failed solve
  /// The preconditioner in use (multigrid falls back to block Jacobi on small models).
  Preconditioner kind() const;

 private:
  void precondition(const Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& z);
  const Model& m_;
  std::vector<Eigen::Matrix3d> minv_;
  std::unique_ptr<Multigrid> mg_;
  TangentScratch scratch_;
  Eigen::Matrix3Xd r_, z_, p_, q_;
};

/// Solves V f(u) + f_ext = 0 (or, with options.linear, f_ext − K0 u = 0) on the free components by Newton's method: each step solves
/// K du = r (K = −V ∂f/∂u from tangent_product, symmetric) by conjugate gradients with a
/// forcing tolerance that aims at the final tolerance, then backtracks on |r|. The same discrete
/// equilibrium as the dynamic strategies. Stop::diverged when K is not positive definite along
/// a search direction (a stability loss) or no step reduces the residual.
StaticResult solve_newton(const Model& model, State& state, const NewtonOptions& options,
                          NewtonStats* stats = nullptr);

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
/// converged one.
StaticResult solve_newton_path(const Model& model, State& state, double from, double to,
                               const PathOptions& options, NewtonStats* stats = nullptr,
                               const PathObserver& observer = {});

}  // namespace hmps::solver
