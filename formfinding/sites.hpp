#pragma once
/// \file The candidate lattice of a form-finding run and what the optimiser may do at each site.

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <memory>
#include <vector>

#include "geometry/voxelize.hpp"
#include "io/domain_format.hpp"
#include "settings.hpp"
#include "solver/model.hpp"

namespace hmps::formfinding {

/// The sensitivity filter's neighbourhoods, not stored per site: the neighbours of every site
/// within the filter radius are the sites at one fixed set of lattice offsets (the stencil),
/// found through a grid of site indices over the lattice's bounding box padded by the stencil's
/// reach (4 bytes per cell; at a filter radius of 6 l0 a stored list took 905 entries of 12 bytes
/// per site). Where that grid would be far larger than the site set (a sparse, elongated
/// domain), the neighbourhoods are stored per site instead (`cell_site` empty).
struct FilterNeighbourhood {
  std::vector<std::int64_t> step;    ///< per stencil offset, its step in the grid's cell index
  std::vector<double> weight;        ///< per stencil offset, r_min − l0 |offset| [m]
  Eigen::Vector3i lo{0, 0, 0};       ///< lattice index of the grid's first cell
  Eigen::Vector3i dims{0, 0, 0};     ///< grid cells along x, y, z
  std::vector<int> cell_site;        ///< per grid cell (z fastest), its site; −1: none
  std::vector<int> offset, index;    ///< the stored neighbourhoods (CSR, ascending), if no grid
  std::vector<double> entry_weight;  ///< per stored entry, r_min − d [m]

  /// The grid cell of lattice index k.
  std::int64_t cell(const Eigen::Vector3i& k) const {
    return (std::int64_t(k[0] - lo[0]) * dims[1] + (k[1] - lo[1])) * dims[2] + (k[2] - lo[2]);
  }
};

/// Every lattice site of the voxelised design domain (all solid at the start), fixed for a run.
/// The changing solid set is a mask over these sites.
struct Sites {
  int n = 0;                         ///< number of sites
  double l0 = 0;                     ///< spacing [m]
  double re = 0;                     ///< radius of influence of the inner analysis [m]
  Eigen::Matrix3Xd x;                ///< centres [m], 3×n
  std::vector<Eigen::Vector3i> ijk;  ///< lattice indices
  std::vector<std::uint8_t> role;    ///< 0 design, 1 non-design
  /// 1: always solid (non-design, supported or loaded, or a mirror image of such a site)
  std::vector<std::uint8_t> frozen;
  std::vector<std::uint8_t> no_add;     ///< 1: inside a keep-out box (never re-added)
  std::vector<std::uint8_t> fixed;      ///< support bits (1 x, 2 y, 4 z)
  std::vector<Eigen::Matrix3Xd> loads;  ///< per load case, force per site [N], 3×n
  std::vector<double> case_weight;      ///< per load case, weight in the objective [-]
  /// Per load case, the self-weight ρ g V that `loads` includes per particle, in −z [N] (0 for
  /// a case without self-weight): it leaves with a removed particle.
  std::vector<double> self_weight;
  std::vector<std::array<int, 6>> face;  ///< face neighbours (−x, +x, −y, +y, −z, +z), −1: none
  /// Sites within re of each site (CSR, ascending; an entry's lattice offset is the difference
  /// of the two sites' ijk, not stored: 12 bytes per entry, about 380 per site, saved).
  std::vector<int> near_offset, near_index;
  FilterNeighbourhood filter;               ///< the sensitivity filter's neighbourhoods
  std::vector<double> filter_weight_sum;    ///< per site, Σ of its filter weights [m]
  std::vector<int> orbit;                   ///< smallest site index of the site's mirror orbit
  std::vector<solver::MirrorPlane> planes;  ///< the symmetry planes (the domain's or detected)
  bool planes_detected = false;             ///< the planes were detected (Domain::symmetry_auto)
  /// Per site, the site of its mirror orbit on the low side (x_axis ≤ at) of every plane: the
  /// particle that stands for it when the inner analysis solves only the symmetric part.
  std::vector<int> mirror_rep;
  std::vector<std::uint8_t> mirror_flip;  ///< per site, the axes reflected from mirror_rep
  /// Supports and every load case are symmetric about the planes (loads reflect into loads).
  bool symmetric_loads = false;
  long design_sites = 0;  ///< sites of role design (the volume fraction's base)
  /// The inner analysis's lattice where it is finer than the design's
  /// (Settings::analysis_refinement r > 1): every site split into r³ sites of spacing l0 / r,
  /// site i's being r³ i .. r³ i + r³ − 1 (refine_particles()); null: the inner analysis runs on
  /// these sites.
  std::shared_ptr<const Sites> fine;
  int refinement = 1;  ///< r: analysis sites per design site along each axis [-]
};

/// Builds the site set of a voxelised domain: neighbourhoods, filter weights for radius
/// settings.filter_radius [m], keep-out flags of settings.keep_out, mirror orbits of the domain's
/// symmetry planes, frozen and keep-out flags.
Sites make_sites(const io::Domain& domain, const Settings& settings,
                 const geometry::ParticleSet& particles, double re_factor);

/// Every particle split into r³ particles of spacing l0 / r filling its voxel (particle i's are
/// r³ i + (a r + b) r + c for the offsets a, b, c along x, y, z): role and support bits inherited,
/// each load case's force shared equally, so that totals and load regions stay the same.
geometry::ParticleSet refine_particles(const geometry::ParticleSet& particles, int r);

/// The sites of a design domain with the inner analysis on the lattice refined r times
/// (Sites::fine; r = 1: make_sites itself).
Sites make_refined_sites(const io::Domain& domain, const Settings& settings,
                         const geometry::ParticleSet& particles, double re_factor, int r);

/// The mirror planes of a site set: per axis, the mid-plane of the lattice's extent when every
/// site has a mirror image with the same role, support bits and keep-out flag and every load
/// case's load reflects into the image's (to 1e-9 of the largest load component).
std::vector<io::SymmetryPlane> detect_symmetry(const Sites& sites);

/// The lattice index of the mirror image of lattice index `k` across the plane x_axis = `at` [m]
/// on a lattice of spacing `l0` [m]: 2 at / l0 − 1 − k.
int mirror_index(double at, double l0, int k);

/// Per site, the site that is its mirror image across the plane x_axis = `at` [m] (axis 0 x,
/// 1 y, 2 z), or −1 where there is none.
std::vector<int> mirror_sites(const Sites& sites, int axis, double at);

/// The sites within `radius` [m] of each of the points `x` (3×n) as CSR, ascending, the point
/// itself included when `self`.
void sites_within(const Eigen::Matrix3Xd& x, double radius, bool self, std::vector<int>& offset,
                  std::vector<int>& index);

/// Smallest over largest eigenvalue of the moment matrix Σ w r0 r0ᵀ of site i's solid
/// neighbours (0 when it has none; 1 for a complete stencil).
double moment_ratio(const Sites& sites, const std::vector<std::uint8_t>& solid, int i);

/// How far two forms of one domain at two spacings are the same body: the volume of their
/// intersection over the volume of their union, 1 for the same voxels, 0 for disjoint ones.
/// Both lattices have their voxel corners at multiples of their spacing (geometry::voxelize), and
/// `coarse.l0` is an integer multiple of `fine.l0`, so that coarse voxels nest fine ones.
double form_overlap(const Sites& coarse, const std::vector<std::uint8_t>& coarse_solid,
                    const Sites& fine, const std::vector<std::uint8_t>& fine_solid);

}  // namespace hmps::formfinding
