// `hmps voxelize DOMAIN --out DIR`: the particle set of a design domain, as VTU and a summary.
#include "geometry/voxelize.hpp"

#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "formfinding/settings.hpp"
#include "io/json.hpp"
#include "io/output.hpp"

namespace hmps::app {

int run_voxelize(const VoxelizeArgs& a) {
  using namespace hmps::geometry;
  io::Domain d;
  ParticleSet ps;
  VoxelizeStats st;
  try {
    d = io::load_domain(a.domain_file);
    formfinding::read_settings(d);  // validates the form_finding object too
    ps = voxelize(d, &st, a.max_particles);
  } catch (const io::InputError& e) {
    std::fprintf(stderr, "hmps voxelize: %s: %s\n", a.domain_file.c_str(), e.what());
    return 2;
  }
  for (const std::string& note : st.notes)
    std::fprintf(stderr, "hmps voxelize: %s\n", note.c_str());
  const bool existed = std::filesystem::exists(a.out_dir);
  if (const std::string err = io::prepare_output_dir(a.out_dir); !err.empty()) {
    std::fprintf(stderr, "hmps voxelize: %s\n", err.c_str());
    return 2;
  }
  const int n = ps.size();
  Eigen::VectorXd role(n), fixed(n), loaded(n);
  for (int i = 0; i < n; ++i) {
    role[i] = ps.role[i];
    fixed[i] = ps.fixed[i];
    loaded[i] = 0;
    for (const auto& f : ps.loads) loaded[i] += f.col(i).squaredNorm() > 0 ? 1 : 0;
  }
  std::vector<io::VtuField> fields{
      {"role", 1, role.data()}, {"fixed", 1, fixed.data()}, {"loaded_cases", 1, loaded.data()}};
  std::vector<std::string> names;
  for (size_t k = 0; k < ps.loads.size(); ++k) names.push_back("load_" + d.load_cases[k].name);
  for (size_t k = 0; k < ps.loads.size(); ++k) fields.push_back({names[k], 3, ps.loads[k].data()});
  try {
    io::write_file_atomic(std::filesystem::path(a.out_dir) / "particles.vtu",
                          io::vtu_points(ps.x, fields, io::length_unit(d.units)));
    // lengths in the domain's unit
    const double k = 1 / d.unit_scale;
    nlohmann::json s;
    s["domain"] = d.name;
    s["file"] = a.domain_file;
    s["units"] = d.units;
    s["l0"] = d.l0 * k;
    s["particles"] = n;
    s["design"] = st.design;
    s["non_design"] = st.non_design;
    s["void_voxels"] = st.void_voxels;
    s["bbox_min"] = {st.lo[0] * k, st.lo[1] * k, st.lo[2] * k};
    s["bbox_max"] = {st.hi[0] * k, st.hi[1] * k, st.hi[2] * k};
    s["volume"] = st.volume * k * k * k;
    s["volume_unit"] = d.units + "^3";
    s["grid_bytes"] = st.grid_bytes;
    s["particle_bytes"] = double(n) * (3 * 8 + 3 * 4 + 2 + 24 * ps.loads.size());
    s["seconds"] = st.seconds;
    s["notes"] = st.notes;
    io::write_file_atomic(std::filesystem::path(a.out_dir) / "summary.json",
                          io::json_text(s, 2) + "\n");
  } catch (const std::exception& e) {  // writing failed: nothing of this run stays
    std::fprintf(stderr, "hmps voxelize: %s\n", e.what());
    std::error_code ec;
    if (!existed) std::filesystem::remove_all(a.out_dir, ec);
    return 1;
  }
  const double k = 1 / d.unit_scale;
  std::printf("%s: %d particles (%ld design, %ld non-design), volume %.6g %s^3, %.3f s\n",
              d.name.c_str(), n, st.design, st.non_design, st.volume * k * k * k, d.units.c_str(),
              st.seconds);
  std::printf("  results in %s (particles.vtu, summary.json)\n", a.out_dir.c_str());
  return 0;
}

}  // namespace hmps::app
