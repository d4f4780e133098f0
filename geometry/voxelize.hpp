#pragma once
/// \file Design domain → particle set, through OpenVDB (the only translation unit that includes
/// OpenVDB's tools, to keep compile cost in one place).

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "io/domain_format.hpp"
#include "solver/lattice.hpp"

namespace hmps::geometry {

/// Particles of a voxelised domain, ordered by lattice index (i, j, k) with k fastest.
struct ParticleSet {
  double l0 = 0;                     ///< spacing [m]
  Eigen::Matrix3Xd x;                ///< centres (ijk + ½) l0 [m], 3×n
  std::vector<Eigen::Vector3i> ijk;  ///< lattice indices
  std::vector<std::uint8_t> role;    ///< 0 design, 1 non-design
  std::vector<std::uint8_t> fixed;   ///< support bits (1 x, 2 y, 4 z)
  /// Per load case, the external force per particle [N], 3×n (self-weight included).
  std::vector<Eigen::Matrix3Xd> loads;
  int size() const { return static_cast<int>(x.cols()); }
};

/// Default limit of the particle count of a voxelisation (`--max-particles`): 2 × 10⁷ particles
/// take about 1.2 GB to voxelise (10⁷ in 600 MB, docs/results.md).
constexpr double kDefaultMaxParticles = solver::kDefaultMaxParticles;

/// Counts and costs of a voxelisation.
struct VoxelizeStats {
  long design = 0, non_design = 0;  ///< particles per role
  long void_voxels = 0;             ///< voxels inside void bodies (never solid)
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  ///< bounding box [m]
  double volume = 0;      ///< particle volume n l0³ [m³]
  double grid_bytes = 0;  ///< peak memory of the OpenVDB masks [bytes]
  double seconds = 0;     ///< wall time [s]
  /// What a support or load region selected.
  struct Selection {
    std::string path;  ///< JSON path of the support or load
    long particles = 0;
    Eigen::Vector3d force_per_particle = Eigen::Vector3d::Zero();  ///< loads [N]
  };
  std::vector<Selection> supports;  ///< per support, in the domain's order
  std::vector<Selection> loads;     ///< per load of every load case, in order
  /// What was repaired on the way, one line each (welded seams, dropped zero-area facets, an
  /// inside-out STL turned, shells united): for the user, on stderr.
  std::vector<std::string> notes;
};

/// Voxelises the bodies (union/subtract per role; solid = non-design ∪ (design − void)), then
/// applies supports and loads. Throws io::InputError (with the JSON path) for an STL that is
/// not closed, an empty particle set, a support or load region that selects no particle, or a
/// symmetry plane about which the particle set (with its roles) is not symmetric, and — before
/// allocating — a domain whose bodies' bounding boxes hold more than `max_particles` lattice
/// sites (an upper bound of the particle count; the message names l0, the estimate and the
/// limit).
ParticleSet voxelize(const io::Domain& domain, VoxelizeStats* stats = nullptr,
                     double max_particles = kDefaultMaxParticles);

/// Upper bound of the particle count: the lattice sites in the bounding boxes of the bodies that
/// add design or non-design material (an STL body's box is known only once it is read).
double estimate_particles(const io::Domain& domain);

}  // namespace hmps::geometry
