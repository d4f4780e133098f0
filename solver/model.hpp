#pragma once
/// \file The constant HMPS model: reference lattice, neighbour data, material, constraints, loads.

#include <Eigen/Core>
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "material.hpp"
#include "neighbors.hpp"

namespace hmps::solver {

/// Default coefficient c of the non-affine penalty (Model::stabilisation), chosen by
/// `hmps verify --stabilisation-study` against continuum FE (CalculiX) of the same cantilever
/// cases: c = 3.5 keeps the tip deflection within 4.6 % at l0 = 0.004 and 0.002 for L = 0.04,
/// 0.08, 0.16 (the thesis's plain model c = 0: up to 62 %).
constexpr double kDefaultStabilisation = 3.5;

/// Bit flags of fixed displacement components of a particle.
enum FixedBits : std::uint8_t { kFixX = 1, kFixY = 2, kFixZ = 4 };

/// How a particle's neighbourhood relates to the complete lattice stencil.
enum class StencilKind : std::uint8_t {
  partial = 0,  ///< truncated (near a surface) or off-lattice neighbourhood
  full = 1,     ///< the complete stencil, in stencil order (pair ids 0..K−1)
};

/// Everything about the discrete body that does not change during a run. Built once by
/// build_model(); steps only read it. Per-pair data live in a small shared table (a cubic lattice
/// has the same r0 for every pair at the same offset), so a neighbour entry costs 8 bytes.
struct Model {
  int n = 0;                  ///< number of particles
  double l0 = 0;              ///< lattice spacing [m]
  double re = 0;              ///< radius of influence [m]
  double volume = 0;          ///< particle volume l0³ [m³]
  Material material;          ///< elastic constants
  double lambda = 0, mu = 0;  ///< Lamé parameters [Pa]

  Eigen::Matrix3Xd X;         ///< reference positions [m], 3×n
  std::vector<int> offset;    ///< neighbour row starts, n + 1
  std::vector<int> neighbor;  ///< neighbour indices j, one per entry e
  std::vector<int> pair;      ///< column of `pair_table` for each entry e
  /// Per-pair constants (w0 r0_ij [m], w0 [-]) as columns. The first K columns are the
  /// complete lattice stencil shared by every on-lattice pair; off-lattice pairs append theirs.
  Eigen::Matrix4Xd pair_table;
  int stencil_size = 0;                           ///< K, number of offsets of the complete stencil
  Eigen::Matrix<double, 9, Eigen::Dynamic> Ainv;  ///< A_i⁻¹, column-major [1/m²], 9×n
  Eigen::Matrix3Xd wr_sum;        ///< Σ_j w0_ij r0_ij [m], 3×n (zero at full stencils)
  std::vector<StencilKind> kind;  ///< stencil class per particle
  double n0 = 0;                  ///< Σ_j w0 of the complete stencil [-] (MPS number density)
  double lap_lambda = 0;  ///< MPS Laplacian λ = Σ w r² / Σ w of the complete stencil [m²]

  /// Coefficient c of the non-affine (zero-energy-mode) penalty [-]; 0: the seed's plain model.
  /// Energy (c E V / 2S) Σ_i Σ_j w_ij |u_j − u_i − H_i r0_ij|², S = Σ w r² of the complete stencil
  /// (after Kondo, Suzuki and Koshizuka 2010); its force is the exact gradient (see kernels).
  double stabilisation = 0;
  /// c E / S [Pa/m²], the penalty's coefficient per unit volume.
  double stab_coef() const { return stabilisation * material.youngs_modulus / (n0 * lap_lambda); }

  /// Per-particle stiffness factor α_i [-]: particle i's energy is α_i V ψ_i (and α_i times its
  /// penalty term). Empty: 1 everywhere. The multigrid's coarse levels set it to the share of
  /// their children that exist, so that a coarse site over a perforated region is not stiffer
  /// than the material it stands for.
  std::vector<double> scale;

  std::vector<std::uint8_t> fixed;  ///< FixedBits per particle
  Eigen::Matrix3Xd load;            ///< external force per particle at full load [N], 3×n

  /// Weight w0 of entry e.
  double weight(int e) const { return pair_table(3, pair[e]); }
  /// Reference vector r0 of entry e [m].
  Eigen::Vector3d r0(int e) const { return pair_table.col(pair[e]).head<3>() / weight(e); }
  /// Number of neighbour entries.
  int entries() const { return static_cast<int>(neighbor.size()); }
  /// Number of free (unconstrained) displacement components.
  long free_dofs() const;
  /// Euclidean norm of the full external load vector [N].
  double load_norm() const;
};

/// Sets the fixed components (model.fixed) of a 3×n field x to zero.
void zero_fixed(const Model& model, Eigen::Matrix3Xd& x);

/// Why a model cannot be built.
struct ModelError {
  std::string message;
};

/// Which of the pairs within the radius of influence are bonds: keep(i, j) must be symmetric.
using BondFilter = std::function<bool(int i, int j)>;

/// Variations of build_model for the multigrid's coarse levels (a preconditioner, where the
/// model need only be close to the fine one and must not fail).
struct BuildOptions {
  /// Only the pairs it accepts are neighbours; empty: every pair within the radius.
  BondFilter keep;
  /// A moment matrix whose eigenvalues fall below 1e-2 of its largest (or of the complete
  /// stencil's) is lifted to that floor instead of rejected: a particle in a sheet or a strand
  /// then has no strain across it, rather than no model.
  bool regularise_moments = false;
  int* lifted = nullptr;  ///< when set, receives the number of lifted moment matrices
  /// The pairs closer than re (rows ascending, as find_neighbors gives them) when the caller
  /// has them: the form finder filters its lattice's lists by the solid set instead of
  /// searching every iteration. Null: find_neighbors.
  const NeighborLists* neighbors = nullptr;
};

/// Builds the model for reference positions X [m] on a lattice of spacing l0 [m] with radius
/// re = re_factor · l0. `fixed` (n flags) and `load` (3×n, [N]) are copied in. Throws
/// ModelError when a particle's moment matrix A_i is singular (fewer than 3 non-coplanar
/// neighbours), naming the particle, unless options.regularise_moments.
Model build_model(const Eigen::Matrix3Xd& X, double l0, double re_factor, const Material& material,
                  std::vector<std::uint8_t> fixed, Eigen::Matrix3Xd load,
                  const BuildOptions& options = {});

}  // namespace hmps::solver
