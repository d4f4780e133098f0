// `hmps mesh RESULT --out form.stl`: the watertight surface of a particle set, checked, as STL.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "geometry/surface.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "io/picture.hpp"

namespace hmps::app {

namespace {

namespace fs = std::filesystem;

// the particle VTU of a result: the file itself, a folder's particles.vtu, or the last frame of
// its particles.pvd (an analysis) or form.pvd (a form-finding run)
fs::path particle_file(const fs::path& p) {
  if (!fs::is_directory(p)) return p;
  if (fs::exists(p / "particles.vtu")) return p / "particles.vtu";
  for (const char* series : {"particles.pvd", "form.pvd"}) {
    std::ifstream pvd(p / series);
    std::string line, last;
    while (std::getline(pvd, line))
      if (line.find("file=\"") != std::string::npos)
        last = line.substr(line.find("file=\"") + 6, line.rfind('"') - line.find("file=\"") - 6);
    if (!last.empty()) return p / last;
  }
  throw std::runtime_error("no particles.vtu, particles.pvd or form.pvd in " + p.string());
}

}  // namespace

int run_mesh(const MeshArgs& a) {
  using namespace hmps::geometry;
  io::VtuPoints vp;
  try {
    vp = io::read_vtu_points(particle_file(a.result), "displacement");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps mesh: %s\n", e.what());
    return 2;
  }
  // an analysis frame holds deformed positions: mesh the reference configuration
  Eigen::Matrix3Xd x = vp.points;
  if (vp.array.rows() == 3) x -= vp.array;
  if (x.cols() == 0) {
    std::fprintf(stderr, "hmps mesh: %s has no particles\n", a.result.c_str());
    return 2;
  }
  // the file's length unit: its field data, else (files before units) metres; --l0 and
  // --remesh are in that unit
  const double mpu = vp.metres_per_unit > 0 ? vp.metres_per_unit : 1.0;
  const std::string file_unit = std::abs(mpu - 1e-3) < 1e-12 ? "mm" : "m";
  x *= mpu;
  const double l0 = a.l0 > 0 ? a.l0 * mpu : io::lattice_spacing(x);
  if (!(l0 > 0) || !(x.cwiseAbs().maxCoeff() / l0 < 1e9)) {
    std::fprintf(stderr,
                 "hmps mesh: %s: the particles do not lie on a lattice of a usable spacing "
                 "(l0 %g m, coordinates up to %g m)\n",
                 a.result.c_str(), l0, x.cwiseAbs().maxCoeff());
    return 2;
  }
  // a remeshing edge far below the spacing resolves nothing of the particles' shape, and its
  // triangle count grows as (l0 / edge)²: an edge in the wrong unit would exhaust the memory
  if (a.remesh > 0 && a.remesh * mpu < 0.1 * l0) {
    std::fprintf(stderr,
                 "hmps mesh: --remesh %g (in the file's unit, %s) is %.3g l0: give at least "
                 "l0 / 10 = %g %s\n",
                 a.remesh, file_unit.c_str(), a.remesh * mpu / l0, 0.1 * l0 / mpu,
                 file_unit.c_str());
    return 2;
  }
  // STL in the file's unit, else the domain's (the result's summary.json), unless given
  std::string units = a.units;
  if (units.empty() && vp.metres_per_unit > 0) units = file_unit;
  if (units.empty() && fs::is_directory(a.result) &&
      fs::exists(fs::path(a.result) / "summary.json")) {
    std::ifstream sj(fs::path(a.result) / "summary.json");
    const nlohmann::json s = nlohmann::json::parse(sj, nullptr, false);
    if (s.is_object() && s.contains("units") && s["units"].is_string()) units = s["units"];
  }
  if (units != "mm") units = "m";
  const io::LengthUnit unit = io::length_unit(units);
  ExportOptions eo;
  eo.surface.smoothing_steps = a.smoothing;
  eo.surface.adaptivity = a.adaptivity;
  if (a.refinement > 0) eo.surface.refinement = a.refinement;
  if (a.max_offset >= 0) eo.surface.max_offset = a.max_offset;
  if (a.staircase) eo.surface.style = SurfaceStyle::staircase;
  eo.remesh_edge = a.remesh * mpu;
  eo.scale = unit.per_metre;
  eo.unit = unit.name;
  eo.ascii = a.ascii;
  SurfaceExport ex;
  try {
    ex = export_surface(x, l0, eo, a.out);
  } catch (const std::exception& e) {  // writing failed (a full disk, say): the run failed
    std::fprintf(stderr, "hmps mesh: %s\n", e.what());
    return 1;
  }
  const MeshReport& rep = ex.report;
  std::printf("%s\n", io::json_text(mesh_report_json(ex, l0, eo.surface, unit), 2).c_str());
  if (!ex.written) {
    std::fprintf(stderr, "hmps mesh: the surface fails its checks (see above); no STL written\n");
    return 1;
  }
  std::fprintf(stderr, "hmps mesh: wrote %s (%ld triangles, %s, %s)\n", a.out.c_str(),
               rep.triangles, a.ascii ? "ASCII" : "binary", unit.name.c_str());
  return 0;
}

}  // namespace hmps::app
