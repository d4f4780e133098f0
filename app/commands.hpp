#pragma once
/// \file The hmps subcommands. Exit codes: 0 success, 1 run failed, 2 bad input.

#include <string>

namespace hmps::app {

/// `hmps analyze CASE --out DIR`.
struct AnalyzeArgs {
  std::string case_file;
  std::string out_dir;
  int threads = 0;
  double max_particles = 0;  ///< refuse cases beyond this many particles; 0: by memory
};
int run_analyze(const AnalyzeArgs& args);

/// `hmps buckle CASE --out DIR`: linearised buckling.
struct BuckleArgs {
  std::string case_file;
  std::string out_dir;
  int modes = 3;
  int threads = 0;
  double path = 0;  ///< nonlinear check: follow the imperfect path to path × λ1 (0: no)
  double imperfection = 1e-3;  ///< imperfection load along mode 1, as a share of |f_ext| [-]
  /// free length of a clamped–free column [m]: compare the path with its elastica (0: no)
  double elastica_length = 0;
  double max_particles = 0;  ///< refuse cases beyond this many particles; 0: by memory
};
int run_buckle(const BuckleArgs& args);

/// `hmps voxelize DOMAIN --out DIR`.
struct VoxelizeArgs {
  std::string domain_file;
  std::string out_dir;
  double max_particles = 2e7;  ///< refuse domains beyond this many particles (estimate)
  double particles = 0;        ///< choose l0 for about this many particles; 0: the domain's l0
};
int run_voxelize(const VoxelizeArgs& args);

/// `hmps mesh RESULT --out form.stl`.
struct MeshArgs {
  std::string result;  ///< particle VTU or result folder
  std::string out;     ///< STL file
  bool ascii = false;  ///< ASCII instead of binary STL
  std::string units;   ///< "m" or "mm" for the STL; "": the result's summary.json, else m
  int smoothing = 16;  ///< mean-curvature smoothing steps (smooth surface)
  bool staircase = false;  ///< the cube union instead of the smooth surface
  double adaptivity = 0;   ///< volumeToMesh adaptivity in [0, 1]
  int refinement = 0;      ///< meshing voxels per particle and axis; 0: the default
  double max_offset = -1;  ///< smooth surface's largest offset [l0]; < 0: the default
  double l0 = 0;       ///< spacing [file unit]; 0: inferred from the particles
  double remesh = 0;   ///< isotropic remeshing target edge [file unit]; 0: off
};
int run_mesh(const MeshArgs& args);

/// `hmps formfind DOMAIN --out DIR` or `hmps formfind --resume DIR`.
struct FormFindArgs {
  std::string domain_file;
  std::string out_dir;
  std::string resume_dir;  ///< continue the run whose checkpoint is in this folder
  int threads = 0;
  bool quiet = false;        ///< no progress lines
  int stop_after = 0;        ///< stop (as if interrupted) after this many iterations (tests)
  bool whole = false;        ///< solve the whole form even where it and its loads are symmetric
  bool rebuild_all = false;  ///< rebuild every model row each iteration (no incremental update)
  double max_particles = 0;  ///< refuse domains beyond this many particles; 0: by memory
};
int run_formfind(const FormFindArgs& args);

/// `hmps picture FRAME.vtu|FORM.stl --out PICTURE.png [--field NAME] [--view V] [--width PX]`.
struct PictureArgs {
  std::string vtu_file;              ///< a VTU written by hmps, or an STL (a shaded view)
  std::string out_file;              ///< PNG file
  std::string field = "von_mises";   ///< VTU point array shown
  std::string view = "iso";          ///< iso, side, plan, front; a VTU also x, y, z (flat)
  int width = 1200;                  ///< image width [px]
};
int run_picture(const PictureArgs& args);

}  // namespace hmps::app
