#pragma once
/// \file The model of an analysis case: lattice, constraints, loads and probe particle sets.

#include <Eigen/Core>
#include <vector>

#include "io/case_format.hpp"
#include "solver/lattice.hpp"
#include "solver/model.hpp"

namespace hmps::analysis {

/// The model of a case plus the particle sets of its probes.
struct CaseModel {
  /// The lattice's particles, then the clamp points of face constraints (fixed, stiffness
  /// factor 0: points of the fits only, with no energy of their own).
  solver::Model model;
  std::vector<std::vector<int>> probe_particles;  ///< per probe, the selected particles
  int clamp_points = 0;                           ///< the model's last particles that are points
  /// Particles whose volume weight (stiffness factor) is not 1: the outermost particles at box
  /// faces that do not lie on voxel faces (solver::fill_boxes_weighted).
  int weighted_particles = 0;
};

/// Fills the lattice, applies constraints and loads, builds the model. Throws InputError when
/// the particle set is empty, a region selects no particle, or nothing is constrained.
CaseModel build_case_model(const io::AnalysisCase& c,
                           double max_particles = solver::kDefaultMaxParticles);

/// Particles selected by a region.
std::vector<int> select(const Eigen::Matrix3Xd& X, const io::Region& r, double l0);

}  // namespace hmps::analysis
