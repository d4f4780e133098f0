#include <cmath>
#include <cstdint>
#include <unordered_map>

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
  if (!ex.ok() || file.empty()) return ex;
  if (file.has_parent_path()) fs::create_directories(file.parent_path());
  const std::string title = "hmps form, units " + o.unit;
  io::write_file_atomic(
      file, o.ascii ? stl_ascii(mesh, "hmps_form_units_" + o.unit) : stl_binary(mesh, title));
  ex.written = true;
  return ex;
}

std::vector<double> nearest_particle_values(const std::vector<Eigen::Vector3d>& V,
                                            const Eigen::Matrix3Xd& x, const Eigen::VectorXd& value,
                                            double l0) {
  // lattice index → particle
  auto key = [](long i, long j, long k) {
    return (std::uint64_t(i + (1 << 20)) << 42) | (std::uint64_t(j + (1 << 20)) << 21) |
           std::uint64_t(k + (1 << 20));
  };
  std::unordered_map<std::uint64_t, int> at;
  at.reserve(size_t(x.cols()));
  for (int p = 0; p < x.cols(); ++p)
    at[key(std::lround(x(0, p) / l0 - 0.5), std::lround(x(1, p) / l0 - 0.5),
           std::lround(x(2, p) / l0 - 0.5))] = p;
  std::vector<double> out(V.size(), std::nan(""));
  for (size_t v = 0; v < V.size(); ++v) {
    const long i0 = std::lround(V[v][0] / l0 - 0.5), j0 = std::lround(V[v][1] / l0 - 0.5),
               k0 = std::lround(V[v][2] / l0 - 0.5);
    double best = INFINITY;
    for (long di = -2; di <= 2; ++di)
      for (long dj = -2; dj <= 2; ++dj)
        for (long dk = -2; dk <= 2; ++dk) {
          const auto it = at.find(key(i0 + di, j0 + dj, k0 + dk));
          if (it == at.end()) continue;
          const double d = (x.col(it->second) - V[v]).squaredNorm();
          if (d < best) best = d, out[v] = value[it->second];
        }
  }
  return out;
}

nlohmann::json mesh_report_json(const SurfaceExport& ex, double l0, const SurfaceOptions& o,
                                const io::LengthUnit& unit) {
  const MeshReport& rep = ex.report;
  const double k = unit.per_metre;
  nlohmann::json r;
  r["particles"] = std::lround(ex.particle_volume / (l0 * l0 * l0));
  r["length_unit"] = unit.name;
  r["l0"] = l0 * k;
  r["vertices"] = rep.vertices;
  r["triangles"] = rep.triangles;
  r["closed"] = rep.closed;
  r["manifold"] = rep.manifold;
  r["outward"] = rep.outward;
  r["self_intersecting"] = rep.self_intersecting;
  r["shells"] = rep.shells;
  r["genus"] = rep.genus;
  r["mesh_volume"] = rep.volume * k * k * k;
  r["particle_volume"] = ex.particle_volume * k * k * k;
  r["area"] = rep.area * k * k;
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
