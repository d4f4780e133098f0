#pragma once
/// \file Continuum FE of voxel geometry by CalculiX (Debian `calculix-ccx`), the independent
/// judge of forms and of the inner model: every particle becomes one cubic hexahedron of edge
/// l0 centred on it, supports and loads are placed as the particle model has them or as the
/// problem is stated on the faces, and the compliance f · u comes from CalculiX's linear static
/// solution. CalculiX is optional at run time: fe_available() says whether it can be run.

#include <Eigen/Core>
#include <cstdint>
#include <string>
#include <vector>

#include "formfinding/sites.hpp"
#include "io/domain_format.hpp"
#include "solver/material.hpp"

namespace hmps::studies {

/// The element of every voxel.
enum class FeElement {
  c3d8i,   ///< 8-node hexahedron with incompatible modes (bending-accurate at one per voxel)
  c3d20r,  ///< 20-node serendipity hexahedron, reduced integration (the check of C3D8I)
};

/// Where supports and loads act.
enum class FePlacement {
  /// hmps's own: every node of a supported particle's voxel is fixed in the supported
  /// components; each particle's force is split equally over its voxel's nodes (the model-error
  /// judge: the same problem as the particle model).
  particles,
  /// As the problem is stated: a support or load box at most l0 thick along an axis that touches
  /// the form's bounding-box face there acts on that face only (its voxels' nodes on the face
  /// are fixed, or share the load's total force equally): the clamp on the nodes of a
  /// cantilever's end face and the line load on the nodes of an edge, the SIMP benchmark's
  /// definition. Other boxes act on all their voxels' nodes; self-weight on every voxel's nodes.
  faces,
};

/// A voxel model with its supports and loads (one load case), lengths in metres.
struct FeProblem {
  double l0 = 0;                       ///< voxel edge [m]
  std::vector<Eigen::Vector3i> voxel;  ///< lattice index of each voxel (centre (ijk + ½) l0)
  solver::Material material;
  std::vector<std::uint8_t> fixed;  ///< per voxel, support bits (particles placement)
  Eigen::Matrix3Xd force;           ///< per voxel, force [N], 3×n (particles placement)
  /// faces placement: the stated supports and loads (box regions only) and the self-weight flag
  std::vector<io::Support> supports;
  std::vector<io::Load> loads;
  bool self_weight = false;
};

/// Settings of one FE solve.
struct FeOptions {
  FeElement element = FeElement::c3d8i;
  FePlacement placement = FePlacement::particles;
  int threads = 2;                 ///< OMP_NUM_THREADS of CalculiX
  std::string executable = "ccx";  ///< the CalculiX program
};

/// The FE compliance of a problem.
struct FeResult {
  bool ok = false;
  std::string message;    ///< why not (CalculiX missing or failed, a region not a box)
  double compliance = 0;  ///< f · u over the loaded nodes [J]
  long elements = 0, nodes = 0, fixed_nodes = 0, loaded_nodes = 0;
  double seconds = 0;  ///< wall time of the solve, CalculiX included [s]
};

/// Whether `executable` (CalculiX) can be run.
bool fe_available(const std::string& executable = "ccx");

/// Writes the CalculiX deck of the problem into a temporary folder, runs CalculiX there and
/// returns the compliance; never throws for a failed solve (ok = false with the reason).
FeResult fe_compliance(const FeProblem& problem, const FeOptions& options);

/// The FE objective Σ_c w_c C_c of a form (the solid sites of a form-finding run) under every
/// load case of its domain, one CalculiX solve per case; the first failure is returned as is.
FeResult form_fe_objective(const io::Domain& domain, const formfinding::Sites& sites,
                           const std::vector<std::uint8_t>& solid, const FeOptions& options);

}  // namespace hmps::studies
