#include <cmath>

#include "io/output.hpp"
#include "surface.hpp"

namespace hmps::geometry {

SurfaceExport export_surface(const Eigen::Matrix3Xd& x, double l0, const ExportOptions& o,
                             const std::filesystem::path& file) {
  namespace fs = std::filesystem;
  SurfaceExport ex;
  ExtractedSurface surface = extract_surface(x, l0, o.surface);
  TriangleMesh& mesh = surface.mesh;
  ex.report = check_and_orient(mesh);
  if (o.remesh_edge > 0 && ex.report.ok()) {
    isotropic_remesh(mesh, o.remesh_edge);
    ex.report = check_and_orient(mesh);  // the exported mesh is the one checked
  }
  ex.particle_volume = double(x.cols()) * l0 * l0 * l0;
  ex.volume_error = ex.particle_volume > 0 ? ex.report.volume / ex.particle_volume - 1 : 0;
  ex.mean_offset_l0 = ex.report.area > 0
                          ? std::abs(ex.report.volume - ex.particle_volume) / (ex.report.area * l0)
                          : 0;
  ex.max_offset_l0 = surface.max_offset / l0;
  ex.particles_outside = surface.particles_outside;
  ex.volume_ok = ex.mean_offset_l0 <= o.surface.offset_tolerance &&
                 ex.max_offset_l0 <= o.surface.max_offset_tolerance;
  for (auto& v : mesh.vertices) v *= o.scale;
  ex.mesh = mesh;
  if (!ex.ok()) return ex;
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  io::write_file_atomic(file, o.ascii ? stl_ascii(mesh) : stl_binary(mesh));
  ex.written = true;
  return ex;
}

nlohmann::json mesh_report_json(const SurfaceExport& ex, double l0, const SurfaceOptions& o) {
  const MeshReport& rep = ex.report;
  nlohmann::json r;
  r["particles"] = std::lround(ex.particle_volume / (l0 * l0 * l0));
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
  r["particle_volume"] = ex.particle_volume;
  r["area"] = rep.area;
  r["volume_error"] = ex.volume_error;
  r["mean_offset_l0"] = ex.mean_offset_l0;
  r["offset_tolerance_l0"] = o.offset_tolerance;
  r["style"] = o.style == SurfaceStyle::smooth ? "smooth" : "staircase";
  if (o.style == SurfaceStyle::smooth) {
    r["smoothing_steps"] = o.smoothing_steps;
    r["adaptivity"] = o.adaptivity;
    r["max_offset_l0"] = ex.max_offset_l0;
    r["max_offset_tolerance_l0"] = o.max_offset_tolerance;
    r["particles_outside"] = ex.particles_outside;
  }
  r["written"] = ex.written;
  return r;
}

}  // namespace hmps::geometry
