// `hmps voxelize DOMAIN --out DIR`: the particle set of a design domain, as VTU and a summary.
#include "geometry/voxelize.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "app/commands.hpp"
#include "formfinding/settings.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "io/render.hpp"

namespace hmps::app {

namespace {

// what a form finding of this particle set selects, holds and costs, before running it
void print_preview(const io::Domain& d, const geometry::ParticleSet& ps,
                   const geometry::VoxelizeStats& st, const formfinding::Settings& s) {
  const double k = 1 / d.unit_scale;
  const char* u = d.units.c_str();
  const Eigen::Vector3d ext = (st.hi - st.lo) * k;
  std::printf("  l0 %.6g %s; particles span %.6g x %.6g x %.6g %s (%.0f x %.0f x %.0f l0)\n",
              d.l0 * k, u, ext[0], ext[1], ext[2], u, ext[0] / (d.l0 * k), ext[1] / (d.l0 * k),
              ext[2] / (d.l0 * k));
  for (size_t i = 0; i < st.supports.size() && i < d.supports.size(); ++i) {
    std::string fix;
    for (int a = 0; a < 3; ++a)
      if (d.supports[i].fix >> a & 1) fix += std::string(fix.empty() ? "" : " ") + "xyz"[a];
    std::printf("  support %s (%s): %ld particles, fixed %s\n", d.supports[i].name.c_str(),
                st.supports[i].path.c_str(), st.supports[i].particles, fix.c_str());
  }
  for (const auto& l : st.loads) {
    const Eigen::Vector3d f = l.force_per_particle;
    std::printf("  load %s: %ld particles, (%.4g, %.4g, %.4g) N each\n", l.path.c_str(),
                l.particles, f[0], f[1], f[2]);
  }
  for (const auto& lc : d.load_cases)
    if (lc.self_weight)
      std::printf("  load case %s: self-weight %.4g N per particle\n", lc.name.c_str(),
                  io::particle_self_weight(d));
  // the cost model of the bundled cantilevers (2 cores): about 11 µs per solid particle and
  // iteration with the symmetric half solved; the solid design shrinks geometrically by the
  // evolution rate to the target, then about 15 iterations settle the objective
  const double design = double(st.design), fixed = double(st.non_design);
  const double vf = s.target_volume_fraction, er = s.evolution_rate;
  const double iterations =
      std::min(double(s.max_iterations), std::log(vf) / std::log(1 - er) + 15);
  const double work = design * (1 - vf) / er + design * vf * 15 + fixed * iterations;
  // a refined inner analysis (form_finding.analysis_refinement) solves r³ particles per
  // particle: its time scales so, its memory by about 1.5 kB per analysis particle (the 32 and
  // 64 grids' cantilevers refined twice: 0.7 and 1.2 kB measured)
  const double r3 = std::pow(s.analysis_refinement, 3);
  const double seconds = 11e-6 * work * r3;
  const double bytes =
      solver::kFormFindBytesPerParticle * ps.size() + (r3 > 1 ? 1.5e3 * r3 * ps.size() : 0.0);
  const std::string per = r3 > 1 ? " and 1.5 kB per analysis particle" : "";
  const std::string refined =
      r3 > 1 ? ", the analysis refined " + std::to_string(s.analysis_refinement) + " times" : "";
  std::printf(
      "  formfind estimate: about %.0f iterations, %.3g GB (%.0f kB per particle%s), "
      "%.2g s on 2 cores if the domain is symmetric (half solved), %.2g s if not%s\n",
      iterations, bytes / 1e9, solver::kFormFindBytesPerParticle / 1e3, per.c_str(), seconds,
      2 * seconds, refined.c_str());
}

// the domain from above the front right as cubes: design light grey, non-design green,
// supported blue, loaded red (a load other than self-weight in any load case), in that order of
// precedence from last to first
io::Image domain_picture(const io::Domain& d, const geometry::ParticleSet& ps) {
  const int n = ps.size();
  std::vector<std::array<double, 3>> colour(n);
  for (int i = 0; i < n; ++i) {
    bool loaded = false;
    for (size_t c = 0; c < ps.loads.size(); ++c) {
      Eigen::Vector3d f = ps.loads[c].col(i);
      if (d.load_cases[c].self_weight) f.z() += io::particle_self_weight(d);
      loaded = loaded || f.norm() > 1e-9 * (1 + ps.loads[c].col(i).norm());
    }
    colour[i] = loaded        ? std::array<double, 3>{0.90, 0.25, 0.20}
                : ps.fixed[i] ? std::array<double, 3>{0.20, 0.40, 0.90}
                : ps.role[i]  ? std::array<double, 3>{0.30, 0.65, 0.45}
                              : std::array<double, 3>{0.82, 0.80, 0.76};
  }
  io::RenderOptions ro;
  ro.width = 1200;
  return io::coloured_cubes_picture(ps.x / d.unit_scale, colour, d.l0 / d.unit_scale, ro);
}

}  // namespace

int run_voxelize(const VoxelizeArgs& a) {
  using namespace hmps::geometry;
  io::Domain d;
  formfinding::Settings settings;
  ParticleSet ps;
  VoxelizeStats st;
  try {
    d = io::load_domain(a.domain_file);
    settings = formfinding::read_settings(d);  // validates the form_finding object too
    if (a.particles > 0) {
      // l0 for about that many particles: from the bounding-box estimate, then once more from
      // the count of a first voxelisation (n ∝ l0⁻³)
      const double l0_given = d.l0;
      d.l0 *= std::cbrt(estimate_particles(d) / a.particles);
      for (int pass = 0; pass < 2; ++pass) {
        ps = voxelize(d, &st, a.max_particles);
        if (pass == 0) d.l0 *= std::cbrt(double(ps.size()) / a.particles);
      }
      std::printf("l0 %.6g %s gives %d particles (the domain's l0 is %.6g %s)\n",
                  d.l0 / d.unit_scale, d.units.c_str(), ps.size(), l0_given / d.unit_scale,
                  d.units.c_str());
    } else {
      ps = voxelize(d, &st, a.max_particles);
    }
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
    io::write_vtu_points(std::filesystem::path(a.out_dir) / "particles.vtu", ps.x, fields,
                         io::length_unit(d.units));
    io::write_file_atomic(std::filesystem::path(a.out_dir) / "domain.png",
                          io::encode_png(domain_picture(d, ps)));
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
  print_preview(d, ps, st, settings);
  std::printf(
      "  results in %s (particles.vtu, summary.json, domain.png: design light grey, "
      "non-design green, supported blue, loaded red)\n",
      a.out_dir.c_str());
  return 0;
}

}  // namespace hmps::app
