#pragma once
/// \file A model's particles split into parts (MPI ranks), and each part's local model: the
/// particles it owns plus a halo two or three radii of influence wide, so that the force and
/// tangent passes of the local model give the owned rows of the whole model exactly. Plain C++ (no
/// MPI): the distributed solve (petsc_newton.hpp) and the serial tests share it.

#include <stdexcept>
#include <vector>

#include "solver/model.hpp"

namespace hmps::distributed {

/// Why a model cannot be partitioned (a mirrored model, more parts than particles).
struct PartitionError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Per particle of `model`, the part (0 .. parts − 1) that owns it: slabs along x with equal
/// particle counts (the particles ordered by x, ties by index), so that part p's slab lies
/// between part p − 1's and p + 1's. Throws PartitionError when parts < 1 or parts > model.n.
std::vector<int> slab_owners(const solver::Model& model, int parts);

/// How far, in radii of influence re, the force on a particle reaches: 2 for the linear fit with
/// the local penalty (the force on i reads the stress of its neighbours j, whose gradient fits
/// read j's neighbours), 3 with the bond-averaged penalty or the quadratic fit (a bond j–k of a
/// neighbour j of i also reads k's gradient, and so k's neighbours).
int halo_radii(const solver::Model& model);

/// One part's share of a model.
struct Part {
  /// Particles of the whole model in the local model, ascending; local particle k is whole
  /// particle local[k].
  std::vector<int> local;
  /// Local indices of the owned particles, ascending.
  std::vector<int> owned;
  /// The local model: the local particles with the whole model's material, loads, fixed
  /// components, stiffness factors, stabilisation and fit. Its rows within halo_radii − 1 radii
  /// of influence of an owned particle hold the same neighbours in the same order as the whole
  /// model's, so that the stress of those particles, and the force and tangent of the owned
  /// ones, are the whole model's (to round-off in the weights); the rows further out are cut
  /// and serve only as the halo's displacements.
  solver::Model model;
  int lifted = 0;  ///< cut rows whose moment matrix was lifted (BuildOptions::lift_singular)
};

/// Builds part `part` of `model` for `owners` (from slab_owners): the local particles are those
/// whose x lies within halo_radii · re (and a little more) of the owned particles' x range. Throws
/// PartitionError for a mirrored model (its ghost rows are not partitioned) and solver::ModelError
/// from the local build.
Part make_part(const solver::Model& model, const std::vector<int>& owners, int part);

}  // namespace hmps::distributed
