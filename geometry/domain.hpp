#pragma once
/// \file The design-domain JSON format (docs/design-domain.md): bodies with roles, supports,
/// loads and load cases. Lengths are converted to metres on reading.

#include <Eigen/Core>
#include <filesystem>
#include <string>
#include <vector>

#include "solver/material.hpp"
#include "solver/model.hpp"

namespace hmps::geometry {

/// What the form finder may do with a body's particles.
enum class Role {
  design,      ///< the optimiser may remove or add material
  non_design,  ///< always solid (decks, support plates)
  void_,       ///< never solid (passages)
};

/// How a body combines with the earlier bodies of its role.
enum class Op { add, subtract };

/// The shape of a body (all lengths in metres).
enum class Shape { box, sphere, cylinder, stl };

/// One solid of the domain.
struct Body {
  std::string name;
  Role role = Role::design;
  Op op = Op::add;
  Shape shape = Shape::box;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  ///< box [m]
  Eigen::Vector3d center = Eigen::Vector3d::Zero();                            ///< sphere [m]
  Eigen::Vector3d p0 = Eigen::Vector3d::Zero(),
                  p1 = Eigen::Vector3d::Zero();  ///< cylinder axis [m]
  double radius = 0;                             ///< sphere, cylinder [m]
  std::filesystem::path stl;                     ///< STL file, resolved against the JSON's folder
  double stl_scale = 1;                          ///< metres per STL unit (the domain's units)
  std::string path;                              ///< JSON pointer, for messages
};

/// Where supports and loads act, chosen by geometry.
struct SelectBox {
  enum class Kind {
    box,    ///< particles strictly inside [lo, hi]
    point,  ///< the particle nearest to `point` (within l0)
    plane,  ///< particles whose centre lies within l0/2 of the plane x_axis = `at`
    face,   ///< the particle layer just inside one face of a box body
  };
  Kind kind = Kind::box;
  Eigen::Vector3d lo = Eigen::Vector3d::Zero(), hi = Eigen::Vector3d::Zero();  ///< box [m]
  Eigen::Vector3d point = Eigen::Vector3d::Zero();                             ///< point [m]
  int axis = 0;   ///< plane, face: 0 x, 1 y, 2 z
  double at = 0;  ///< plane: coordinate [m]
  int side = 1;   ///< face: −1 for the min face, +1 for the max face
};

/// Fixed components on the particles inside a box.
struct Support {
  std::string name;
  SelectBox region;
  std::uint8_t fix = 0;  ///< bit 0 x, bit 1 y, bit 2 z
  std::string path;
};

/// A total force spread over the particles inside a box.
struct Load {
  SelectBox region;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< [N]
  std::string path;
};

/// A named set of loads with a weight in the objective.
struct LoadCase {
  std::string name;
  double weight = 1;
  bool self_weight = false;  ///< add gravity ρ g V per particle, g = 9.81 m/s² in −z
  std::vector<Load> loads;
  std::string path;
};

/// A mirror plane x_axis = at [m] of the domain (its geometry must be symmetric about it).
struct SymmetryPlane {
  int axis = 0;   ///< 0 x, 1 y, 2 z
  double at = 0;  ///< [m], on a lattice face or centre plane
  std::string path;
};

/// How the form finder's inner analysis treats geometric nonlinearity.
enum class InnerAnalysis {
  automatic,  ///< linear while the measured nonlinearity stays below its tolerance, then nonlinear
  linear,     ///< small-strain stiffness at the reference state throughout
  nonlinear,  ///< geometric-nonlinear (St. Venant–Kirchhoff) equilibrium throughout
};

/// Settings that the form finder reads from the domain (docs/design-domain.md, defaults here).
struct FormFindingSettings {
  double min_member_size = 0;           ///< smallest member thickness [m]; 0: no rule
  std::vector<SelectBox> keep_out;      ///< boxes where the optimiser never adds material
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
  InnerAnalysis analysis = InnerAnalysis::automatic;  ///< inner analysis model
  double nonlinearity_tolerance = 0.01;  ///< automatic: |C_nl − C_lin| / C_nl that switches [-]
  int nonlinearity_interval = 5;         ///< automatic: iterations between nonlinearity checks
  double min_moment_ratio = 0.1;  ///< remove design particles whose λmin/λmax(A_i) is below [-]
  int frame_interval = 1;         ///< iterations between ParaView frames (0: final only)
  double stabilisation =
      solver::kDefaultStabilisation;  ///< c of the inner model's penalty (0: seed)
  /// Buckling pass: 0 off, 1 report (λ1 and the indicator in history and frames), 2 avoid (the
  /// indicator also raises the sensitivity of buckling-prone particles).
  int buckling = 0;
  int buckling_interval = 5;   ///< iterations between buckling passes
  double buckling_weight = 1;  ///< avoid: indicator share of the strain energy added [-]
  /// Sensitivity of a particle: true, the removal energy (the energy lost when it is taken out,
  /// its neighbours' least-squares fits included); false, its own strain energy V ψ_i.
  bool removal_energy = true;
};

/// A design domain with all defaults filled and lengths in metres.
struct Domain {
  std::filesystem::path file;
  std::string name;
  std::string units = "m";  ///< "m" or "mm" as written; values below are in metres
  double l0 = 0;            ///< particle spacing [m]
  solver::Material material;
  std::vector<Body> bodies;
  std::vector<Support> supports;
  std::vector<LoadCase> load_cases;
  std::vector<SymmetryPlane> symmetry;
  FormFindingSettings form_finding;
};

/// Reads and validates a domain JSON; throws solver::InputError with the JSON path.
Domain load_domain(const std::filesystem::path& file);

}  // namespace hmps::geometry
