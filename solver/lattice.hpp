#pragma once
/// \file Cubic particle lattices filled into boxes.

#include <Eigen/Core>
#include <cstdint>
#include <vector>

namespace hmps::solver {

/// Axis-aligned box [m]; a lattice cell centre c is inside when lo < c < hi componentwise.
struct Box {
  Eigen::Vector3d lo = Eigen::Vector3d::Zero();  ///< lower corner [m]
  Eigen::Vector3d hi = Eigen::Vector3d::Zero();  ///< upper corner [m]
  /// Whether point p [m] lies strictly inside, with a tolerance tol [m] that widens the box.
  bool contains(const Eigen::Vector3d& p, double tol = 0.0) const {
    return (p.array() > lo.array() - tol).all() && (p.array() < hi.array() + tol).all();
  }
};

/// A 64-bit key of an integer lattice index k (each component in [−2²⁰, 2²⁰), 21 bits each),
/// for hash maps of lattice sites; distinct indices in that range have distinct keys.
inline std::int64_t lattice_key(const Eigen::Vector3i& k) {
  const std::int64_t b = std::int64_t(1) << 20;
  return ((std::int64_t(k[0]) + b) << 42) | ((std::int64_t(k[1]) + b) << 21) |
         (std::int64_t(k[2]) + b);
}

/// Cell centres (k + 1/2) l0, k integer, of the global cubic lattice of spacing l0 [m] that lie
/// inside at least one box. Each centre appears once; ordered by (k_x, k_y, k_z) with k_z
/// fastest, so the order is exactly reproducible. Returns a 3×n matrix [m].
Eigen::Matrix3Xd fill_boxes(const std::vector<Box>& boxes, double l0);

/// A lattice filled into boxes with volume weights at faces that do not lie on voxel faces.
struct WeightedFill {
  Eigen::Matrix3Xd X;  ///< cell centres [m], 3×n, in fill_boxes's order
  /// Per particle, the distance from the centre to where its material ends on each side [m],
  /// 6×n (row 2a: the − side of axis a, row 2a + 1: the + side): l0/2 where the neighbouring
  /// site exists, else the distance to the boxes' boundary along that ray, in [0, l0).
  Eigen::Matrix<double, 6, Eigen::Dynamic> reach;
  /// Volume weight α_i = Π_axes (reach⁻ + reach⁺) / l0 [-], 1 inside and at voxel-aligned faces.
  std::vector<double> weight;
  int weighted = 0;  ///< number of particles whose weight is not 1
};

/// Cell centres of the lattice of spacing l0 [m] inside or on the boundary of the union of the
/// boxes, each with the share of material it stands for: a face of a box that falls between two
/// lattice planes ends its outermost particles' material there (a face through the centres
/// gives them half a voxel, a face a quarter spacing beyond them 3/4 more), so the material
/// volume Σ α_i l0³ is the union's exactly for boxes that do not overlap at their edges, and
/// it moves continuously with the faces. Where every face lies on voxel faces (k l0), the
/// centres are fill_boxes's and every weight is 1. Centres whose weight would be 0 (a box of
/// zero thickness through a row of centres) are left out.
WeightedFill fill_boxes_weighted(const std::vector<Box>& boxes, double l0);

/// Upper bound of the number of centres fill_boxes returns (the sum over the boxes, without
/// allocating); +inf or NaN for boxes beyond any lattice.
double estimate_box_sites(const std::vector<Box>& boxes, double l0);

/// Default particle limit of an input (`--max-particles`): at most 2 × 10⁷.
constexpr double kDefaultMaxParticles = 2e7;

/// This machine's physical memory [bytes] (0 when unknown).
double physical_memory();

/// Memory of a form-finding run per lattice site [bytes]: the 128 × 64 × 64 cantilever peaked at
/// 885,544 kB for 524,288 sites (1.7 kB; 11.5 kB while the filter's neighbourhoods were stored),
/// the 64 × 32 × 32 one solved whole (`--whole`) at 190,868 kB for 65,536 sites (3.0 kB); with a
/// margin.
constexpr double kFormFindBytesPerParticle = 4e3;

/// Memory of a buckling analysis per particle [bytes] (the form finder's figure before its filter
/// stopped storing neighbourhoods; not remeasured since).
constexpr double kBuckleBytesPerParticle = 12e3;

/// Memory of a static analysis per particle [bytes]: `hmps bench memory` measured 1.47 kB (a
/// Newton solve with multigrid CG, 10⁶ and 10⁷ particles), with a margin.
constexpr double kAnalysisBytesPerParticle = 2e3;

/// The particle limit of a run when none is given: what the memory holds at
/// `bytes_per_particle`, at most kDefaultMaxParticles.
double default_particle_limit(double bytes_per_particle = kFormFindBytesPerParticle);

}  // namespace hmps::solver
