#pragma once
/// \file The design-domain JSON format (docs/design-domain.md): bodies with roles, supports,
/// loads and load cases. Lengths are converted to metres on reading.

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "solver/material.hpp"

namespace hmps::io {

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

/// Standard gravity g [m/s²] of a load case's self-weight.
constexpr double kGravity = 9.81;

/// A named set of loads with a weight in the objective.
struct LoadCase {
  std::string name;
  double weight = 1;
  bool self_weight = false;  ///< add gravity ρ g V per particle (g = kGravity) in −z
  std::vector<Load> loads;
  std::string path;
};

/// A mirror plane x_axis = at [m] of the domain (its geometry must be symmetric about it).
struct SymmetryPlane {
  int axis = 0;   ///< 0 x, 1 y, 2 z
  double at = 0;  ///< [m], on a lattice face or centre plane
  std::string path;
};

/// A design domain with all defaults filled and lengths in metres.
struct Domain {
  std::filesystem::path file;
  std::string name;
  std::string units = "m";  ///< "m" or "mm" as written; values below are in metres
  double unit_scale = 1;    ///< metres per unit of the file (1e-3 for "mm")
  double l0 = 0;            ///< particle spacing [m]
  solver::Material material;
  std::vector<Body> bodies;
  std::vector<Support> supports;
  std::vector<LoadCase> load_cases;
  /// Mirror planes as written; with symmetry_auto the form finder detects them instead.
  std::vector<SymmetryPlane> symmetry;
  /// No "symmetry" key: the form finder uses every plane about which the particle set, its
  /// roles, supports, loads and keep-out boxes are symmetric ("symmetry": [] turns this off).
  bool symmetry_auto = true;
  /// The "form_finding" object as written (null when absent); formfinding::read_settings
  /// validates it and fills its defaults.
  nlohmann::json form_finding;
  std::string form_finding_path = "/form_finding";  ///< its JSON pointer, for messages
  nlohmann::json document;  ///< the document as read (its digest identifies the domain on resume)
};

/// The self-weight of one particle of the domain, ρ g l0³ [N] (acting in −z).
inline double particle_self_weight(const Domain& d) {
  return d.material.density * kGravity * d.l0 * d.l0 * d.l0;
}

/// Reads and validates a domain JSON; throws InputError with the JSON path.
Domain load_domain(const std::filesystem::path& file);

/// Validates a parsed domain document as load_domain does; `file` stands for its file (the
/// default name is its stem, relative STL paths resolve against its folder).
Domain parse_domain(const nlohmann::json& document, const std::filesystem::path& file);

/// Reads a region (box, point, plane or face of an earlier box body) at `path`, lengths in units
/// of `scale` metres; throws InputError.
SelectBox read_select_box(const nlohmann::json& value, const std::string& path, double scale,
                          const std::vector<Body>& bodies);

}  // namespace hmps::io
