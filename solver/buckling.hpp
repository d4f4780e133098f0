#pragma once
/// \file Linearised buckling: load factors and modes of (K0 + λ K_G) φ = 0, matrix-free.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "model.hpp"
#include "state.hpp"
#include "strategy.hpp"

namespace hmps::solver {

/// Settings of linear_buckling.
struct BucklingOptions {
  int modes = 3;                   ///< load factors and modes returned (lowest positive first)
  int lanczos_steps = 40;          ///< Lanczos steps (each one preconditioned CG solve with K0)
  double cg_tolerance = 1e-9;      ///< relative residual of the inner K0 solves [-]
  double static_tolerance = 1e-9;  ///< relative residual of the pre-buckling solve [-]
  /// A principal stress counts as compression below −this × the largest principal stress
  /// magnitude (round-off and solver tolerance stay above it) [-].
  double compression_threshold = 1e-3;
  /// Called after each Lanczos step with (steps done, steps planned, CG iterations so far);
  /// for progress lines. Empty: nothing is called.
  std::function<void(int, int, long)> progress;
};

/// Result of linear_buckling.
struct BucklingResult {
  bool ok = false;
  std::string message;
  /// Some particle's small-strain stress has a principal stress below −compression_threshold ×
  /// the largest principal stress magnitude (else no eigen solve is done).
  bool compressed = false;
  /// The most compressive principal stress over the largest principal stress magnitude [-].
  double compression_ratio = 0;
  std::vector<double> load_factors;  ///< λ_k > 0 (critical load = λ_k × model.load), ascending
  std::vector<Eigen::Matrix3Xd> modes;  ///< φ_k (3×n), max |φ| = 1
  Eigen::Matrix3Xd prebuckling;         ///< linear solution u0 under model.load [m], 3×n
  /// Per particle, the share of the first mode's geometric (initial-stress) energy that is
  /// released, −½ φᵀ K_G,i φ normalised to sum 1 over the particles that release it (0 where
  /// the stress stiffens): where the structure buckles (the form finder's indicator).
  Eigen::VectorXd indicator;
  long cg_iterations = 0;  ///< inner CG iterations in all
};

/// Linearised buckling about the reference configuration: u0 = K0⁻¹ f_ext (small strain),
/// S_i the small-strain stress of u0, K_G the initial-stress stiffness of S (geometric_product),
/// and the generalised symmetric problem K_G φ = μ K0 φ solved by Lanczos in the K0 inner product
/// (full re-orthogonalisation; K0⁻¹ by block-Jacobi CG). Buckling load factors λ = −1/μ for the
/// negative μ (compression). ok = false when no particle is in compression (the eigen solve is
/// then skipped) or no mode buckles under the load (all μ ≥ 0).
BucklingResult linear_buckling(const Model& model, const BucklingOptions& options);

/// Settings of the imperfect-path check of a buckling result.
struct ImperfectPathOptions {
  double to = 1.5;             ///< the path ends at this multiple of λ1 [-]
  double imperfection = 1e-3;  ///< imperfection load along mode 1, as a share of |f_ext| [-]
  /// Called after every converged increment with its load factor and mode-1 amplitude [m].
  std::function<void(double load_factor, double amplitude)> progress;
};

/// The geometrically nonlinear load path of the structure with an imperfection load along mode 1.
struct ImperfectPath {
  std::vector<double> load_factor;  ///< per converged increment, 0 first [-]
  /// mode-1 amplitude: the displacement along φ1 where |φ1| ≥ 0.99 (e.g. a column's top
  /// layer), averaged there [m]
  std::vector<double> amplitude;
  std::vector<double> lateral;  ///< the same particles' displacement normal to the load [m]
  StaticResult result;          ///< how the path solve ended
  State state;                  ///< the last equilibrium
  /// Southwell estimate of λ_cr: δ/λ against δ is a line of slope 1/λ_cr (least squares over
  /// the increments between 0.3 λ1 and 0.95 λ1); NaN with fewer than two of them.
  double southwell = 0;
  /// The first load factor where the amplitude exceeds 10 × the small-load response (the
  /// linear amplification 1/(1 − λ/λ_cr) = 10 sits at 0.9 λ_cr); NaN when never.
  double takeoff = 0;
  double seconds = 0;  ///< wall time [s]
};

/// Follows the imperfect structure of a successful buckling result to options.to × λ1 (Newton
/// path, 5 % first increments) and fits the Southwell line.
ImperfectPath imperfect_path(const Model& model, const BucklingResult& buckling,
                             const ImperfectPathOptions& options);

/// The Southwell estimate of λ_cr from a path (see ImperfectPath::southwell), λ1 the linearised
/// load factor.
double southwell_load_factor(const std::vector<double>& load_factor,
                             const std::vector<double>& amplitude, double lambda1);

/// The take-off load factor of a path (see ImperfectPath::takeoff).
double takeoff_load_factor(const std::vector<double>& load_factor,
                           const std::vector<double>& amplitude, double lambda1);

}  // namespace hmps::solver
