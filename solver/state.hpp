#pragma once
/// \file The changing state of a run: displacements, velocities, stresses and scratch.

#include <Eigen/Core>
#include <vector>

#include "model.hpp"

namespace hmps::solver {

/// Column-major 3×3 tensors, one column of 9 per particle.
using TensorField = Eigen::Matrix<double, 9, Eigen::Dynamic>;

/// Per-block partial sums of one pass; reduced in a fixed order so that results do not depend
/// on the number of threads.
struct BlockSums {
  double a = 0, b = 0, c = 0;  ///< meaning depends on the pass
  double lo = 0;               ///< running minimum (e.g. det F)
  bool finite = true;          ///< all values finite
};

/// Everything a step changes. Allocated once by make_state(); steps do not allocate.
struct State {
  Eigen::Matrix3Xd u;       ///< displacement x − X [m], 3×n
  Eigen::Matrix3Xd v;       ///< velocity [m/s], 3×n (empty: a static state, at rest)
  Eigen::Matrix3Xd v_next;  ///< velocity scratch of the fused update [m/s], 3×n (or empty)
  TensorField H;            ///< displacement gradient F − I [-], 9×n
  /// Per particle, what the force pass gathers from a neighbour, in one block: rows 0–11 the
  /// first Piola–Kirchhoff stress times A⁻¹, F S A⁻¹ [Pa/m²], as three columns padded to four;
  /// a state in motion (Motion::dynamic) adds rows 12–14, the velocity at the stress pass [m/s],
  /// and a zero row 15 (16×n, 128 bytes), a static state has the stress columns only (12×n).
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic> Q;
  Eigen::Matrix3Xd f;  ///< elastic force per unit volume of the last step [N/m³], 3×n (or empty)
  /// Penalty Laplacian 2 (cE/S) Σ_j w (u_j − u_i) of the stress pass [N/m³], 3×n; empty when the
  /// model has no stabilisation.
  Eigen::Matrix3Xd g;
  /// Quadratic-fit models only: per particle ∂ψ/∂H [Pa] (rows 0–8, column-major 3×3, the
  /// penalty's ∂/∂H included) and ∂ψ/∂c [Pa·m²] (rows 9–26, column-major 3×6, c the fitted
  /// Hessian coefficients), 27×n; empty otherwise.
  Eigen::Matrix<double, 27, Eigen::Dynamic> PR;
  /// Quadratic-fit models only: the fitted Hessian coefficients c [1/m] (column-major 3×6 per
  /// particle, see QuadraticFit), 18×n; empty otherwise.
  Eigen::Matrix<double, 18, Eigen::Dynamic> Hc;
  std::vector<BlockSums> blocks;  ///< reduction scratch, one per particle block
  double time = 0;                ///< simulated time [s]
  long step = 0;                  ///< completed steps
};

/// Particles per reduction block (fixed, so sums are reproducible with any thread count).
constexpr int kBlockSize = 512;

/// What a state is for.
enum class Motion {
  dynamic,  ///< time stepping: velocities allocated
  statics,  ///< static solves only: v, v_next and f empty, Q without velocity rows (104 B less)
};

/// A state at rest in the reference configuration, sized for the model.
State make_state(const Model& model, Motion motion = Motion::dynamic);

}  // namespace hmps::solver
