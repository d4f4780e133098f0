#pragma once
/// \file Geometric multigrid preconditioner for the tangent stiffness on the particle lattice.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <cstdint>
#include <memory>
#include <vector>

#include "block_jacobi.hpp"
#include "kernels.hpp"
#include "strategy.hpp"

namespace hmps::solver {

/// Settings of the multigrid cycle.
struct MultigridOptions {
  /// The cycle's shape. W takes fewer CG iterations where the rediscretised levels are weakest
  /// (`hmps bench multigrid`, two runs: a plate eight particles thick at 3 × 10⁵ particles 82
  /// instead of 198 and 16.7 / 23.2 s instead of 32.4 / 24.4 s; saved forms of the 64 and 128
  /// cantilever runs 81 / 71 instead of 103 / 119, but 0.73 / 0.91 s against 0.56 / 0.69 s and
  /// 3.7 / 5.0 s against 4.2 / 4.2 s: each iteration costs more and the set-up estimates ω), so
  /// the default takes it for plates and shells only.
  MultigridCycle cycle = MultigridCycle::automatic;
  /// Chebyshev polynomial degree of the pre- and post-smoother on the coarse levels.
  int smoothing_degree = 2;
  /// The same on the fine level, whose products are most of a cycle's cost: degree 1 (one
  /// damped block-Jacobi step, x += D⁻¹ r / θ) takes two fine products per cycle instead of
  /// four. `hmps bench multigrid --repeats 3`, idle 2-core VM, 2026-12-17, degree 2 then 1: a
  /// few more CG iterations (solid cantilevers 33 → 39 at 8,400 and 39 → 43 at 65,600
  /// particles, the 3 × 10⁵ plate 82 → 84, saved forms of the 64 and 128 cantilever runs
  /// 101 → 116 and 129 → 139) but 7–22 % less time (0.217 → 0.177, 1.38 → 1.28, 16.0 → 13.1,
  /// 0.483 → 0.394, 3.99 → 3.10 s; 1,100 particles a tie); the 64 × 32 × 32 cantilever's form
  /// finding, three pairs alternating, 16–18 % less time, the same form.
  int fine_smoothing_degree = 1;
  /// The smoother damps eigenvalues of D⁻¹K in [λmax / smoothing_range, λmax] [-].
  double smoothing_range = 8;
  int coarsest_particles = 250;  ///< a level this small (or smaller) is factorised densely
  /// TangentCG uses block Jacobi instead below this many particles, where the hierarchy's set-up
  /// costs more than it saves. Linear solves to 1e-5: solid cantilevers, block Jacobi
  /// 0.02 s against 0.06 s at 1,100 particles, a tie at 4,400, multigrid 1.3× faster at 8,400;
  /// perforated forms (the 32 × 16 × 16 cantilever run), a tie at 1,085, multigrid 2.7× faster
  /// at 1,995 (0.07 against 0.19 s) and at 3,651 (0.08 against 0.22 s).
  int min_particles = 2000;
  /// TangentCG uses block Jacobi instead for models whose stabilisation coefficient c is below
  /// this: the plain model's zero-energy modes are low-energy patterns that are not smooth, so
  /// neither the smoother nor the coarse levels reduce them (`hmps verify --stabilisation-study`,
  /// 65,600-particle cantilever with c = 0: 19,692 CG iterations and 855 s with multigrid,
  /// 6,103 and 38 s with block Jacobi; c = 1: 40 iterations at 8,400 particles)
  double min_stabilisation = 0.5;
  /// Coarse levels keep only the bonds their children's material connects (see Multigrid);
  /// false: every pair within the coarse radius of influence (plain rediscretisation).
  bool connected_bonds = true;
  /// Where neither full nor semi-coarsening gives a coarse model with regular moment matrices
  /// (the thin members of a perforated form), coarsen fully and lift the near-singular ones
  /// (BuildOptions::regularise_moments) instead of ending the hierarchy: a form of the
  /// 64 × 32 × 32 cantilever at 27,000 particles took 297 CG iterations without a coarse level,
  /// 43 with the lifted ones, 35 with connected_bonds as well.
  bool regularise_moments = true;
  /// Full coarsening with lifted moment matrices is taken before semi-coarsening when at most
  /// this share of the coarse particles needs lifting [-].
  double max_lifted_share = 0.25;
  int max_levels = 10;  ///< levels including the fine one
  /// Lanczos steps of the λmax(D⁻¹K) estimate per level (one product each); the smoother's
  /// bound is lmax_factor × the largest Ritz value. Measured against 60 steps (the fine
  /// levels of clamped boxes of 2,560 and 20,480 particles and of the 64 and 128 cantilevers'
  /// final forms): 8 steps reach 0.995 / 0.986 / 0.984 / 0.965 of λmax, 6 steps 0.91 / 0.86 /
  /// 0.89 / 0.93, where the 12-step power iteration that this replaced reached 0.84 / 0.75 /
  /// 0.97 / 0.95 (with its factor 1.25: below λmax on the larger box). A smoother whose
  /// bound falls short of λmax can make the V-cycle indefinite (with 6 power steps the demo
  /// domain's first form did: rᵀ M r < 0, which PETSc's CG refuses).
  int lanczos_steps = 8;
  double lmax_factor = 1.1;  ///< the smoother's bound over the λmax estimate [-]
  /// Power iterations of a W-cycle's estimate of its coarse correction's largest eigenvalue
  /// (its weight ω, see Multigrid).
  int power_iterations = 12;
};

/// What the hierarchy looks like (for reports and tests).
struct MultigridInfo {
  std::vector<int> particles;   ///< particles per level, fine first
  bool dense_coarsest = false;  ///< the coarsest level is solved by a factorisation
  /// Per level but the coarsest, the colours of its restriction's parallel scatter (0: serial)
  std::vector<int> scatter_colours;
  /// Per coarse level, 1 where its sites were indexed through a hash map (a sparse body in a
  /// large bounding box) instead of a dense array over the box
  std::vector<std::uint8_t> hashed_sites;
  /// Per level, the smoother's bound of λmax(D⁻¹K) at the reference state [-]
  /// (MultigridOptions::lmax_factor × the Lanczos estimate)
  std::vector<double> lmax;
  MultigridCycle cycle = MultigridCycle::v;  ///< the cycle's shape (V or W, never automatic)
  /// W-cycle: per level but the coarsest, the weight ω of its second coarse correction (1 where
  /// the level visits the coarser one once)
  std::vector<double> omega;
};

/// The coarsest level's factorisation: pivoted LDLᵀ of the assembled tangent whose pivots at or
/// below `drop` × the largest are left out of the solve (that component of the correction is
/// zero). A coarse model can have a mechanism that the fine form does not (a support or a thin
/// member lost in the rediscretisation): a plain Cholesky factorisation then fails and its solve
/// is not finite, this one stays a positive semidefinite correction and leaves that mode to the
/// smoother.
struct CoarseFactor {
  static constexpr double drop = 1e-12;  ///< relative pivot below which a mode is dropped [-]
  Eigen::LDLT<Eigen::MatrixXd> ldlt;
  Eigen::VectorXd dinv;  ///< 1 / D_k, 0 for a dropped pivot
  bool definite = true;  ///< no pivot below −drop × the largest (an indefinite tangent)
  int dropped = 0;       ///< pivots dropped
  void compute(const Eigen::MatrixXd& K);
  Eigen::VectorXd solve(const Eigen::VectorXd& b) const;
};

/// A geometric multigrid cycle (V or W, MultigridOptions::cycle) for K = −V ∂f/∂u. The coarse
/// levels are the same HMPS model rediscretised on lattices of spacing 2ˡ l0 (a coarse site
/// wherever one of its 8 children exists; a component is fixed if it is fixed at any child; with
/// connected_bonds, a coarse pair is bonded only where a child of one is bonded to a child of the
/// other, or, two cells apart, through the middle site; where a coarse lattice has particles in
/// sheets or strands, their moment matrices are lifted, see regularise_moments), with trilinear
/// prolongation from the coarse cell centres (weights ¾ and ¼ per axis, renormalised over the
/// coarse sites that exist) and restriction by its transpose. Smoother: Chebyshev on block-Jacobi,
/// the same polynomial before and after the coarse correction, so that the cycle is a fixed
/// symmetric positive definite operator as conjugate gradients need. The coarsest level is
/// factorised (CoarseFactor).
///
/// A W-cycle corrects twice between its smoothers, the second time from the residual the first
/// correction left and weighted by ω ≤ 1: its error operator is S·(I−ωT)·(I−T)·S with
/// T = P·B·R·K, symmetric like the V-cycle's S·(I−T)·S, and positive definite for every
/// eigenvalue of T below 1 + 1/ω; ω follows from a power-iteration estimate of T's largest
/// eigenvalue at set-up (MultigridInfo::omega).
///
/// update() carries the fine state's deformation to the coarse levels (weighted averages of the
/// displacement), so that every level uses the tangent at the current deformation.
class Multigrid {
 public:
  /// Builds the hierarchy for `fine`, whose block-Jacobi inverse blocks are `fine_dinv`.
  /// Coarsening stops where a coarse model cannot be built (a singular moment matrix).
  Multigrid(const Model& fine, std::vector<SymBlock> fine_dinv,
            const MultigridOptions& options = {});
  ~Multigrid();
  /// Prepares the cycle for the tangent of `state` (state.H current): coarse states from the
  /// restricted displacement, the coarsest factorisation.
  void update(const State& state);
  /// z = M⁻¹ r, one V-cycle from zero (fixed components of z are zero). `r` must be zero at
  /// the fixed components (as a CG residual is); `work` is scratch of r's size, which the
  /// cycle uses as its fine level's product vector (3×n each; no fine-level copies).
  void apply(const Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& z, Eigen::Matrix3Xd& work);
  /// The hierarchy.
  MultigridInfo info() const;
  /// The scratch of the fine level's tangent products (TangentCG shares it).
  TangentScratch& fine_scratch();

  struct Level;

 private:
  void cycle(int l);
  // x += weight P B R r: restrict r from level l, cycle the coarser level, prolong
  void correct(int l, const Eigen::Matrix3Xd& r, Eigen::Matrix3Xd& x, double weight);
  bool second_visit(int l) const;  // a W-cycle's level l visits the coarser one twice
  void smooth(int l, bool from_zero, int degree);
  void coarsest(int l);
  void factorise();
  void product(int l, const Eigen::Matrix3Xd& v, Eigen::Matrix3Xd& out);
  void restrict_to(const Level& fine, const Eigen::Matrix3Xd& in, Eigen::Matrix3Xd& out) const;
  const Eigen::Matrix3Xd& b(int l) const;     // level l's right-hand side
  Eigen::Matrix3Xd& scratch(int l);           // level l's product scratch
  const Eigen::Matrix3Xd* fine_b_ = nullptr;  // during apply(): the caller's r
  Eigen::Matrix3Xd* fine_t_ = nullptr;        // during apply(): the caller's work
  MultigridOptions o_;
  std::vector<std::unique_ptr<Level>> levels_;
  const State* fine_state_ = nullptr;
  CoarseFactor factor_;      // coarsest level, current tangent
  CoarseFactor factor_ref_;  // coarsest level, reference tangent (fallback)
  bool use_ref_ = false;
  bool at_reference_ = true;
  std::vector<int> dof_;  // coarsest: free dof index per component, or −1
  int nd_ = 0;            // coarsest: free dofs
  bool dense_ = true;     // the coarsest level is factorised
  bool w_cycle_ = false;  // the cycle is a W-cycle (MultigridOptions::cycle)
};

}  // namespace hmps::solver
