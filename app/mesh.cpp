// `hmps mesh RESULT --out form.stl`: the watertight surface of a particle set, checked, as STL.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "geometry/surface.hpp"
#include "solver/output.hpp"

namespace hmps::app {

namespace {

namespace fs = std::filesystem;

// the particle VTU of a result: the file itself, a folder's particles.vtu, or its last frame
fs::path particle_file(const fs::path& p) {
  if (!fs::is_directory(p)) return p;
  if (fs::exists(p / "particles.vtu")) return p / "particles.vtu";
  std::ifstream pvd(p / "particles.pvd");
  std::string line, last;
  while (std::getline(pvd, line))
    if (line.find("file=\"") != std::string::npos)
      last = line.substr(line.find("file=\"") + 6, line.rfind('"') - line.find("file=\"") - 6);
  if (last.empty()) throw std::runtime_error("no particles.vtu or particles.pvd in " + p.string());
  return p / last;
}

// lattice spacing: the smallest positive gap between distinct coordinates along an axis
double infer_spacing(const Eigen::Matrix3Xd& x) {
  double best = 1e300;
  for (int a = 0; a < 3; ++a) {
    std::vector<double> c(x.cols());
    for (int i = 0; i < x.cols(); ++i) c[i] = x(a, i);
    std::sort(c.begin(), c.end());
    for (size_t i = 1; i < c.size(); ++i)
      if (c[i] - c[i - 1] > 1e-9 * std::max(1.0, std::abs(c[i]))) best = std::min(best, c[i] - c[i - 1]);
  }
  return best;
}

}  // namespace

int run_mesh(const MeshArgs& a) {
  using namespace hmps::geometry;
  solver::VtuPoints vp;
  try {
    vp = solver::read_vtu_points(particle_file(a.result), "displacement");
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
  const double l0 = a.l0 > 0 ? a.l0 : infer_spacing(x);
  SurfaceOptions so;
  so.smoothing_steps = a.smoothing;
  TriangleMesh mesh = extract_surface(x, l0, so);
  MeshReport rep = check_and_orient(mesh);
  if (a.remesh > 0 && rep.ok()) {
    isotropic_remesh(mesh, a.remesh);
    rep = check_and_orient(mesh);  // the exported mesh is the one checked
  }
  const double vp_vol = double(x.cols()) * l0 * l0 * l0;
  const double rel = vp_vol > 0 ? rep.volume / vp_vol - 1 : 0;
  const double offset = rep.area > 0 ? std::abs(rep.volume - vp_vol) / (rep.area * l0) : 0;
  const bool volume_ok = offset <= so.offset_tolerance;
  nlohmann::json r;
  r["particles"] = x.cols();
  r["l0"] = l0;
  r["vertices"] = rep.vertices;
  r["triangles"] = rep.triangles;
  r["closed"] = rep.closed;
  r["manifold"] = rep.manifold;
  r["outward"] = rep.outward;
  r["self_intersecting"] = rep.self_intersecting;
  r["shells"] = rep.shells;
  r["genus"] = rep.genus;
  r["mesh_volume"] = rep.volume;
  r["particle_volume"] = vp_vol;
  r["area"] = rep.area;
  r["volume_error"] = rel;
  r["mean_offset_l0"] = offset;
  r["offset_tolerance_l0"] = so.offset_tolerance;
  std::printf("%s\n", r.dump(2).c_str());
  if (!rep.ok() || !volume_ok) {
    std::fprintf(stderr, "hmps mesh: the surface fails its checks (see above); no STL written\n");
    return 1;
  }
  // STL in the domain's units (from the result's summary.json) unless given, written atomically
  std::string units = a.units;
  if (units.empty() && fs::is_directory(a.result) && fs::exists(fs::path(a.result) / "summary.json")) {
    std::ifstream sj(fs::path(a.result) / "summary.json");
    const nlohmann::json s = nlohmann::json::parse(sj, nullptr, false);
    if (s.is_object() && s.contains("units") && s["units"].is_string()) units = s["units"];
  }
  const double scale = units == "mm" ? 1e3 : 1.0;
  for (auto& v : mesh.vertices) v *= scale;
  const fs::path out(a.out);
  if (out.has_parent_path()) fs::create_directories(out.parent_path());
  const fs::path tmp = out.parent_path() / ("." + out.filename().string() + ".tmp");
  try {
    if (a.ascii) {
      solver::write_file_atomic(out, stl_ascii(mesh));
    } else {
      write_stl_binary(tmp.string(), mesh);
      fs::rename(tmp, out);
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps mesh: %s\n", e.what());
    return 2;
  }
  std::fprintf(stderr, "hmps mesh: wrote %s (%ld triangles, %s, %s)\n", a.out.c_str(),
               rep.triangles, a.ascii ? "ASCII" : "binary", units == "mm" ? "mm" : "m");
  return 0;
}

}  // namespace hmps::app
