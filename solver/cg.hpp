#pragma once
/// \file Preconditioned conjugate gradients on the tangent stiffness (matrix-free).

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "kernels.hpp"
#include "multigrid.hpp"
#include "strategy.hpp"

namespace hmps::solver {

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
  /// `r` is b on entry and the residual b − K x on return (it is the iteration's residual, so
  /// that the solver holds no copy of b; fixed components zeroed). Returns −1 when p·Kp ≤ 0 for
  /// a search direction p (K not positive definite); then `curvature` holds that p·Kp.
  long solve(const State& state, Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& x, double tol, long max_it);
  double curvature = 0;  ///< p·Kp of the last failed solve
  /// The preconditioner in use (multigrid falls back to block Jacobi on small models).
  Preconditioner kind() const;
  /// The scratch of tangent products on this model, shared by the CG iteration and the
  /// multigrid's fine level (they never run at once); a caller may use it between solves.
  TangentScratch& scratch();

 private:
  void precondition(const Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& z);
  const Model& m_;
  std::vector<SymBlock> minv_;
  std::unique_ptr<Multigrid> mg_;
  TangentScratch scratch_;
  Eigen::Matrix3Xd z_, p_, q_;  // preconditioned residual, direction, K times it
};

}  // namespace hmps::solver
