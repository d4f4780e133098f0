#pragma once
/// \file The inner HMPS analysis of the current form, for every load case.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "sites.hpp"
#include "solver/material.hpp"
#include "solver/model.hpp"
#include "solver/newton.hpp"

namespace hmps::solver {
class TangentCG;
}

namespace hmps::formfinding {

/// Settings of one inner analysis.
struct InnerOptions {
  bool linear = false;      ///< small-strain stiffness instead of the nonlinear equilibrium
  double tolerance = 1e-5;  ///< relative residual of each static solve [-]
  /// CG iterations per Newton step: a form that has become a mechanism (or nearly) fails with
  /// a message instead of running on (multigrid-preconditioned solves of forms take 20–300).
  long max_cg = 5000;
  /// Per site, a factor on the stiffness and on the self-weight (Sites::self_weight) of its
  /// particle (the uniform-thinning baseline: the design sites' material spread thinner);
  /// empty: 1. Set, the whole form is solved (no mirror images).
  std::vector<double> site_scale;
  double stabilisation = 0;  ///< c of the non-affine penalty (solver::Model::stabilisation) [-]
  /// The inner model's gradient fit; with Fit::quadratic the sensitivity is V ψ_i (the removal
  /// energy is the linear fit's).
  solver::Fit fit = solver::Fit::linear;
  /// Solve only the symmetric part (mirror images across the planes, solver::Mirror) when the
  /// domain has symmetry planes, its supports and loads are symmetric and so is the form;
  /// false: always the whole form.
  bool mirror = true;
  /// Sensitivity: the removal energy (solver::removal_energy) instead of V ψ_i.
  bool removal_energy = true;
  /// A supported particle's sensitivity also counts the energy its support releases when it
  /// goes, ½ Rᵀ K_ii⁻¹ R over its fixed components (R its reaction [N], K_ii its diagonal
  /// stiffness block: (K⁻¹)_ii ≥ K_ii⁻¹, so a lower bound of what the released structure
  /// loses); for supports that the optimiser may remove (attachment zones). Solving only the
  /// symmetric part, K_ii of the particles within re of a plane misses the ghosts' rows.
  bool support_release = false;
  /// The static solves; empty: solver::solve_newton with a preconditioner kept for the form
  /// (InnerCache). Set (an MPI run: distributed::static_solve(), which every rank
  /// calls), the whole form is solved (no mirror images) and the load-path fallback is left out.
  solver::StaticSolve static_solve;
};

/// What an inner analysis produced.
struct InnerResult {
  bool ok = false;                 ///< every load case converged
  std::string message;             ///< why not
  std::vector<double> compliance;  ///< per load case, end compliance f_ext · u [J]
  double objective = 0;            ///< Σ weight_c · compliance_c [J]
  /// Per site, Σ weight_c R_c (the removal energy; V ψ_c with removal_energy false) [J]; 0 on
  /// void sites.
  Eigen::VectorXd sensitivity;
  Eigen::VectorXd von_mises;      ///< per site, max over load cases [Pa]; 0 on void sites
  Eigen::Matrix3Xd displacement;  ///< per site, of the first load case [m], 3×n
  long newton = 0, cg = 0;        ///< Newton and CG iterations over the load cases
  int particles = 0;              ///< particles of the form
  int solved = 0;                 ///< particles of the model solved (the symmetric part's)
  bool mirrored = false;          ///< only the symmetric part was solved
  double build_s = 0;             ///< wall time of the model build (neighbour lists, A_i) [s]
  int reused_rows = 0;            ///< model rows taken from the cache (unchanged neighbourhoods)
  double solve_s = 0;             ///< wall time of the static solves [s]
};

/// What the next inner analysis of a run may reuse: the last model built and its sites, so that
/// only the particles near the changed surface get new neighbour rows and moment matrices; and
/// its solver (the multigrid hierarchy), so that a second analysis of the same form (the
/// nonlinearity check after a linear one) builds neither the model nor the preconditioner.
struct InnerCache {
  InnerCache();
  ~InnerCache();
  InnerCache(const InnerCache&) = delete;
  InnerCache& operator=(const InnerCache&) = delete;
  bool valid = false;
  solver::Model model;              ///< the last inner model
  std::vector<int> site;            ///< its particles' sites (ghosts too)
  std::vector<std::uint8_t> solid;  ///< the solid set it was built for
  bool mirrored = false;            ///< it was the symmetric part's
  /// The CG solver built for `model` (its preconditioner); null until an analysis builds one.
  std::unique_ptr<solver::TangentCG> cg;
  int reused_models = 0;  ///< analyses that took the whole model and solver from the cache
  /// On a refined lattice (Sites::fine): the last analysis's solutions on it (per load case,
  /// fine-site-indexed 3×n_fine [m]) and the site-level warm starts it returned, so that an
  /// analysis of the same form from those starts (a re-solve of the update check, a
  /// nonlinearity check) begins at the fine solution instead of its site means.
  std::vector<Eigen::Matrix3Xd> fine_solution, site_solution;
};

/// Builds the model of the solid sites and solves each load case by Newton–CG (block-Jacobi
/// preconditioned), warm-started from `warm` (per load case, site-indexed 3×n displacements;
/// sites without a previous value take the mean of their solid face neighbours'). On success
/// `warm` holds the new solutions.
/// With a cache, rows whose neighbourhood (within re) did not change since the cached model are
/// taken from it (renumbered) instead of rebuilt, and the new model is left in it; when the form
/// and the way it is solved (whole or symmetric part) are those of the cached model, the model
/// and its CG solver are used as they are. Sites with a refined lattice (Sites::fine) are
/// analysed on it, from refine_displacement() of `warm`: a site's sensitivity is the sum of
/// its children's, its von Mises stress their largest, its displacement (and new warm start)
/// their mean; `particles` counts sites, `solved` refined particles, and the cache holds the
/// refined model.
InnerResult analyse(const Sites& sites, const std::vector<std::uint8_t>& solid,
                    const solver::Material& material, const InnerOptions& options,
                    std::vector<Eigen::Matrix3Xd>& warm,
                    const std::vector<std::uint8_t>* warm_valid = nullptr,
                    InnerCache* cache = nullptr);

/// A site-indexed displacement field (3×n [m]) on the refined lattice (Sites::fine, 3×n_fine):
/// each solid site's value (one not `valid`: its valid solid face neighbours' mean) moved to its
/// children along the gradient of its valid solid face neighbours' values (central differences,
/// else one-sided, else none), so that a linear field is reproduced; void sites' children 0.
/// analyse() starts the refined lattice's solves from it.
Eigen::Matrix3Xd refine_displacement(const Sites& sites, const std::vector<std::uint8_t>& solid,
                                     const Eigen::Matrix3Xd& u,
                                     const std::vector<std::uint8_t>* valid = nullptr);

/// The buckling pass of a form.
struct BucklingPass {
  bool compressed = false;    ///< some particle has a negative principal stress
  bool ok = false;            ///< a buckling mode was found
  double load_factor = 0;     ///< λ1 of load case 0 [-]
  Eigen::VectorXd indicator;  ///< per site, the buckling indicator (0 on void sites)
  double seconds = 0;         ///< wall time [s]
};

/// Linearised buckling (solver::linear_buckling) of the solid sites under load case 0; skipped
/// (compressed = false) when no particle of the small-strain solution is in compression.
BucklingPass buckling_pass(const Sites& sites, const std::vector<std::uint8_t>& solid,
                           const solver::Material& material, double stabilisation,
                           solver::Fit fit = solver::Fit::linear);

}  // namespace hmps::formfinding
