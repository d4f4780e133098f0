#pragma once
/// \file The analysis JSON format (docs/analysis-format.md, docs/analysis.schema.json): loading
/// and validation.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "json.hpp"
#include "solver/lattice.hpp"
#include "solver/model.hpp"
#include "solver/strategy.hpp"

namespace hmps::io {

/// A set of particles chosen by geometry.
struct Region {
  enum class Kind { box, point };
  Kind kind = Kind::box;
  solver::Box box;                                  ///< kind box: particles inside [m]
  Eigen::Vector3d point = Eigen::Vector3d::Zero();  ///< kind point: the nearest particle [m]
};

/// Fixed components on the particles of a region or, with a face, on the outer faces of their
/// voxels on that side (a clamp that holds the face itself; see analysis::build_case_model).
struct ConstraintSpec {
  Region region;
  std::uint8_t fix = 0;  ///< FixedBits
  int face_axis = -1;    ///< "face": the axis of the held face (0 x, 1 y, 2 z); −1 the particles
  int face_side = 0;     ///< "face": +1 the face on the axis's positive side, −1 the negative one
  std::string path;      ///< JSON pointer, for messages
};

/// A total force spread evenly over the particles of a region, acting on their centres or, with
/// a face, on the outer faces of their voxels on that side (see analysis::build_case_model).
struct LoadSpec {
  Region region;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  ///< total force [N]
  int face_axis = -1;  ///< "face": the axis of the loaded face (0 x, 1 y, 2 z); −1 the centres
  int face_side = 0;   ///< "face": +1 the face on the axis's positive side, −1 the negative one
  std::string path;    ///< JSON pointer, for messages
};

/// A region average written to history and summary.
struct ProbeSpec {
  enum class Quantity { displacement, stress };
  std::string name;
  Quantity quantity = Quantity::displacement;
  int row = 0, col = 0;  ///< component: displacement uses row; stress (Cauchy) uses row, col
  Region region;
  std::string path;
};

/// Solver settings; unset optionals are filled from the stability analysis.
struct SolverSpec {
  /// load application; newton (the default) won `hmps bench static` at every size and accuracy
  solver::Strategy strategy = solver::Strategy::newton;
  std::optional<double> alpha;  ///< dt = α l0 / c; default 0.9 of the computed limit
  std::optional<double> nu;     ///< MPS viscosity [m²/s]; default from β = ν dt / l0² = 0.1
  double tolerance = 1e-6;      ///< convergence tolerance [-]
  long max_steps = 2000000;     ///< step limit
  double ramp_time = 0;         ///< load_increment ramp [s]; 0: 10 periods of the slowest wave
  int threads = 0;              ///< 0: all cores
  /// newton: CG preconditioner "multigrid" (default), "block_jacobi" or "none"
  solver::Preconditioner preconditioner = solver::Preconditioner::multigrid;
  /// newton with multigrid: the cycle, "automatic" (default: W for plates and shells), "v", "w"
  solver::MultigridCycle multigrid_cycle = solver::MultigridCycle::automatic;
};

/// Output settings.
struct OutputSpec {
  long history_interval = 100;  ///< steps between history rows
  long vtu_interval = 0;        ///< steps between ParaView frames; 0: final state only
  std::vector<ProbeSpec> probes;
};

/// One analysis, as read from JSON with all defaults filled.
struct AnalysisCase {
  std::filesystem::path file;  ///< the JSON file it came from
  std::string name;            ///< "name" or the file stem
  solver::Material material;
  double l0 = 0;  ///< particle spacing [m] (the JSON's l0 / refinement)
  /// The JSON's lattice.refinement r: its l0 is a voxel edge, each voxel analysed as r³
  /// particles (a form finder's form_<case>.json after a refined run) [-].
  int refinement = 1;
  std::vector<solver::Box> boxes;  ///< lattice boxes [m]
  double re_factor = 2.1;          ///< re / l0
  /// The gradient fit: linear (the seed's) or quadratic (solver/quadratic.hpp).
  solver::Fit fit = solver::Fit::linear;
  /// c of the non-affine penalty [-]; 0: seed model. Default kDefaultStabilisation, or
  /// kQuadraticStabilisation for the quadratic fit.
  double stabilisation = solver::kDefaultStabilisation;
  std::vector<ConstraintSpec> constraints;
  std::vector<LoadSpec> loads;
  SolverSpec solver;
  OutputSpec output;
};

/// Reads a material object {E, poisson, density} at `path`, checking E > 0, ν in (−1, 0.5),
/// ρ > 0; shared by every JSON format of the project.
solver::Material parse_material(const nlohmann::json& value, const std::string& path);

/// Reads an inner model's "fit" ("linear" or "quadratic") and "stabilisation" (c in [0, 100]) from
/// `r` (the analysis format's lattice, the design domain's form_finding): an absent c is
/// solver::kQuadraticStabilisation for the quadratic fit, else `stabilisation` as given.
void parse_inner_model(ObjectReader& r, solver::Fit& fit, double& stabilisation);

/// Reads an array of "x", "y", "z" at `path` into FixedBits.
std::uint8_t parse_fix(const nlohmann::json& value, const std::string& path);

/// Parses and validates an analysis JSON; throws InputError with the JSON path.
AnalysisCase load_case(const std::filesystem::path& file);

/// Same, from an already parsed document (paths resolve against `base_dir`).
AnalysisCase parse_case(const nlohmann::json& doc, const std::filesystem::path& file);

}  // namespace hmps::io
