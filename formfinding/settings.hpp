#pragma once
/// \file The settings of a form-finding run: the "form_finding" object of the design-domain
/// JSON (docs/design-domain.md; defaults here and in docs/design-domain.schema.json).

#include <vector>

#include "io/domain_format.hpp"
#include "solver/model.hpp"

namespace hmps::formfinding {

/// How the form finder's inner analysis treats geometric nonlinearity.
enum class InnerAnalysis {
  automatic,  ///< linear while the measured nonlinearity stays below its tolerance, then nonlinear
  linear,     ///< small-strain stiffness at the reference state throughout
  nonlinear,  ///< geometric-nonlinear (St. Venant–Kirchhoff) equilibrium throughout
};

/// Settings that the form finder reads from the domain (docs/design-domain.md, defaults here).
struct Settings {
  double min_member_size = 0;           ///< smallest member thickness [m]; 0: no rule
  std::vector<io::SelectBox> keep_out;  ///< boxes where the optimiser never adds material
  double target_volume_fraction = 0.3;  ///< final solid design volume / design-domain volume [-]
  double evolution_rate = 0.02;      ///< volume removed per iteration, fraction of the current [-]
  double max_addition_ratio = 0.02;  ///< most particles added per iteration / design sites [-]
  double filter_radius = 0;          ///< sensitivity filter radius [m]; 0: 3 l0
  bool history_average = true;       ///< average each sensitivity with the previous iteration's
  double convergence_tolerance = 1e-3;  ///< on the objective's change over 2 × 5 iterations [-]
  int max_iterations = 100;             ///< outer iterations
  /// Relative residual of each inner static solve [-]. 1e-4: on the 64 × 32 × 32 cantilever
  /// 1e-5 / 1e-4 / 1e-3 gave final compliances within 0.6 % of each other (the spread that
  /// round-off alone causes in the BESO path) and 5,851 / 4,892 / 3,556 CG iterations.
  double inner_tolerance = 1e-4;
  /// The tightest inner tolerance to which an update is checked [-]: after each update the form
  /// is re-solved a decade tighter (warm-started; the model and preconditioner reused) until two
  /// successive solutions give the same update, at most down to this; then the update rarely
  /// depends on which thread or rank count solved it (certified_update; a heuristic, not a
  /// bound: a tie closer than the last solution's error can still go either way, as the torsion
  /// bar's did when the multigrid smoother changed, docs/results.md). 0: no check (the update
  /// of the inner_tolerance solution).
  double decision_tolerance = 1e-8;
  InnerAnalysis analysis = InnerAnalysis::automatic;  ///< inner analysis model
  double nonlinearity_tolerance = 0.01;  ///< automatic: |C_nl − C_lin| / C_nl that switches [-]
  int nonlinearity_interval = 5;         ///< automatic: iterations between nonlinearity checks
  double min_moment_ratio = 0.1;  ///< remove design particles whose λmin/λmax(A_i) is below [-]
  int frame_interval = 5;         ///< iterations between ParaView frames (0: final only)
  /// form.stl: the smooth surface (a faired level set within 0.4 l0 of the particles' cube
  /// union, their volume kept), or the cube union itself (staircase).
  bool smooth_surface = true;
  double stabilisation =
      solver::kDefaultStabilisation;  ///< c of the inner model's penalty (0: seed)
  /// The inner model's gradient fit (solver::Fit; quadratic: stabilisation defaults to
  /// solver::kQuadraticStabilisation and the sensitivity is the strain energy).
  solver::Fit fit = solver::Fit::linear;
  /// Buckling pass: 0 off, 1 report (λ1 and the indicator in history and frames), 2 avoid (the
  /// indicator also raises the sensitivity of buckling-prone particles).
  int buckling = 0;
  int buckling_interval = 5;   ///< iterations between buckling passes
  double buckling_weight = 1;  ///< avoid: indicator share of the strain energy added [-]
  /// Sensitivity of a particle: true, the removal energy (the energy lost when it is taken out,
  /// its neighbours' least-squares fits included); false, its own strain energy V ψ_i.
  bool removal_energy = true;
  /// Supports: false, attachment zones (the optimiser may remove supported design particles as
  /// long as the form stays connected to some); true, every supported particle stays solid.
  bool freeze_supports = false;
  /// The inner analysis on a lattice r times finer than the design's (each design particle
  /// analysed as r³ particles of spacing l0 / r filling its voxel), so that members one or two
  /// design particles thick are analysed with two to four particles across [-]; 1: the design
  /// lattice itself. The JSON's 0 (the default) chooses r = ⌈2 l0 / filter_radius⌉: 2 where the
  /// filter radius is below 2 l0 (members that thin), else 1.
  int analysis_refinement = 1;
  bool analysis_refinement_auto = true;  ///< r was chosen by the rule above
};

/// The analysis refinement that Settings::analysis_refinement's 0 chooses: ⌈2 l0 / filter_radius⌉
/// (l0 and filter_radius [m]; 1 or 2 for radii of at least l0).
int auto_refinement(double l0, double filter_radius);

/// Validates domain.form_finding and fills its defaults (lengths to metres); throws
/// io::InputError with the JSON path.
Settings read_settings(const io::Domain& domain);

}  // namespace hmps::formfinding
