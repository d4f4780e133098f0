#include "report.hpp"

#include <cmath>
#include <fstream>
#include <iterator>
#include <map>

#include "analysis/analysis.hpp"
#include "geometry/surface.hpp"
#include "io/json.hpp"
#include "io/mesh_formats.hpp"
#include "io/output.hpp"
#include "io/render.hpp"
#include "report_html.hpp"

namespace hmps::formfinding {

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

// the fields of an analysis on the refined lattice, gathered to the form's particles (centres
// X [m], 3×n, spacing l0 [m]): each one's children (the refined particles in its voxel) give
// the mean displacement and the largest von Mises stress
void gather_fields(const Eigen::Matrix3Xd& X, double l0, analysis::AnalysisResult& ar) {
  std::map<std::array<long, 3>, int> voxel;
  auto key = [&](const Eigen::Vector3d& p) {
    return std::array<long, 3>{std::lround(std::floor(p[0] / l0)),
                               std::lround(std::floor(p[1] / l0)),
                               std::lround(std::floor(p[2] / l0))};
  };
  for (Eigen::Index i = 0; i < X.cols(); ++i) voxel[key(X.col(i))] = static_cast<int>(i);
  Eigen::Matrix3Xd u = Eigen::Matrix3Xd::Zero(3, X.cols());
  Eigen::VectorXd vm = Eigen::VectorXd::Zero(X.cols()), count = vm;
  for (Eigen::Index k = 0; k < ar.positions.cols(); ++k) {
    const auto it = voxel.find(key(ar.positions.col(k)));
    if (it == voxel.end()) continue;
    u.col(it->second) += ar.displacement.col(k);
    vm[it->second] = std::max(vm[it->second], ar.von_mises[k]);
    count[it->second] += 1;
  }
  for (Eigen::Index i = 0; i < X.cols(); ++i)
    if (count[i] > 0) u.col(i) /= count[i];
  ar.positions = X;
  ar.displacement = std::move(u);
  ar.von_mises = std::move(vm);
  ar.stress.resize(9, 0);
  ar.det_F.resize(0);
}

// boxes covering the given sites exactly: runs of consecutive k at equal (i, j)
json run_boxes(const Sites& s, const std::vector<int>& sites) {
  json boxes = json::array();
  const double l0 = s.l0;
  size_t a = 0;
  while (a < sites.size()) {
    size_t b = a;
    const Eigen::Vector3i k0 = s.ijk[sites[a]];
    while (b + 1 < sites.size()) {
      const Eigen::Vector3i kn = s.ijk[sites[b + 1]];
      if (kn[0] != k0[0] || kn[1] != k0[1] || kn[2] != s.ijk[sites[b]][2] + 1) break;
      ++b;
    }
    const Eigen::Vector3i k1 = s.ijk[sites[b]];
    boxes.push_back({{"min", {k0[0] * l0, k0[1] * l0, k0[2] * l0}},
                     {"max", {(k1[0] + 1) * l0, (k1[1] + 1) * l0, (k1[2] + 1) * l0}}});
    a = b + 1;
  }
  return boxes;
}

json fix_names(std::uint8_t f) {
  json a = json::array();
  const char* names[3] = {"x", "y", "z"};
  for (int c = 0; c < 3; ++c)
    if (f >> c & 1) a.push_back(names[c]);
  return a;
}

}  // namespace

json form_analysis_json(const io::Domain& d, const FormFindResult& r, int c) {
  const Sites& s = *r.sites;
  std::vector<int> solid;
  for (int i = 0; i < s.n; ++i)
    if (r.solid[i]) solid.push_back(i);
  json doc;
  doc["name"] = d.name + "_form_" + d.load_cases[c].name;
  doc["description"] = "The final form of hmps formfind on " + d.file.filename().string() +
                       ", load case " + d.load_cases[c].name + ", for re-analysis.";
  doc["material"] = {{"E", d.material.youngs_modulus},
                     {"poisson", d.material.poisson_ratio},
                     {"density", d.material.density}};
  doc["lattice"] = {{"l0", s.l0},
                    {"re_factor", s.re / s.l0},
                    {"refinement", s.refinement},
                    {"stabilisation", r.settings.stabilisation},
                    {"fit", r.settings.fit == solver::Fit::quadratic ? "quadratic" : "linear"},
                    {"boxes", run_boxes(s, solid)}};
  // constraints: one entry per fixed-bit pattern
  std::map<int, std::vector<int>> by_fix;
  for (int i : solid)
    if (s.fixed[i]) by_fix[s.fixed[i]].push_back(i);
  json cons = json::array();
  for (const auto& [f, list] : by_fix)
    for (const json& b : run_boxes(s, list))
      cons.push_back({{"region", {{"box", b}}}, {"fix", fix_names(std::uint8_t(f))}});
  doc["constraints"] = cons;
  // loads: particles with equal force vectors share boxes; each box carries its particles' sum
  std::map<std::array<double, 3>, std::vector<int>> by_force;
  for (int i : solid) {
    const Eigen::Vector3d f = s.loads[c].col(i);
    if (f.squaredNorm() > 0) by_force[{f[0], f[1], f[2]}].push_back(i);
  }
  json loads = json::array();
  for (const auto& [f, list] : by_force) {
    const json boxes = run_boxes(s, list);
    for (const json& b : boxes) {
      const double cnt = std::round((b["max"][2].get<double>() - b["min"][2].get<double>()) / s.l0);
      loads.push_back({{"region", {{"box", b}}}, {"force", {f[0] * cnt, f[1] * cnt, f[2] * cnt}}});
    }
  }
  doc["loads"] = loads;
  doc["solver"] = {{"strategy", "newton"}, {"tolerance", 1e-6}};
  doc["output"] = {{"history_interval", 1}};
  return doc;
}

namespace {

// the surface beside form.stl (OBJ, PLY with von Mises per vertex, GLB coloured by it), the
// particle cloud as CSV with load case 0's re-analysed fields, and shaded pictures; returns
// the files written, the von Mises per vertex and the pictures (view, PNG bytes)
json write_exports(const io::Domain& d, const geometry::SurfaceExport& ex,
                   const analysis::AnalysisResult* case0, double l0, const fs::path& out,
                   std::vector<double>& vertex_vm,
                   std::vector<std::pair<std::string, std::string>>& pictures) {
  const io::LengthUnit unit = io::length_unit(d.units);
  const std::vector<Eigen::Vector3d>& V = ex.mesh.vertices;  // in the domain's unit
  const std::vector<std::array<int, 3>>& T = ex.mesh.triangles;
  io::VertexScalar vm{"von_mises", "Pa", {}};
  if (case0 && case0->von_mises.size() > 0) {
    std::vector<Eigen::Vector3d> vm_metres(V.size());
    for (size_t i = 0; i < V.size(); ++i) vm_metres[i] = V[i] / unit.per_metre;
    vm.values =
        geometry::nearest_particle_values(vm_metres, case0->positions, case0->von_mises, l0);
  }
  const std::string what = "hmps form of " + d.name + ", units " + unit.name;
  json files = json::array();
  auto write = [&](const std::string& name, const std::string& bytes) {
    io::write_file_atomic(out / name, bytes);
    files.push_back(name);
  };
  write("form.obj", io::obj_text(V, T, what));
  write("form.ply",
        io::ply_binary(
            V, T,
            vm.values.empty() ? std::vector<io::VertexScalar>{} : std::vector<io::VertexScalar>{vm},
            what + (vm.values.empty() ? "" : ", von_mises of load case " + d.load_cases[0].name)));
  write("form.glb", io::glb(V, T, vm, 1 / unit.per_metre, "hmps"));
  if (case0 && case0->von_mises.size() > 0) {
    const auto& X = case0->positions;
    std::vector<io::VertexScalar> cols(4);
    cols[0] = {"u_x", unit.name, {}}, cols[1] = {"u_y", unit.name, {}},
    cols[2] = {"u_z", unit.name, {}}, cols[3] = {"von_mises", "Pa", {}};
    for (Eigen::Index i = 0; i < X.cols(); ++i) {
      for (int a = 0; a < 3; ++a)
        cols[a].values.push_back(case0->displacement(a, i) * unit.per_metre);
      cols[3].values.push_back(case0->von_mises[i]);
    }
    write("particles.csv", io::csv_points(X * unit.per_metre, unit.name, cols));
  }
  // shaded pictures of the form for a first look (and for reports)
  for (const char* v : {"iso", "side", "plan"}) {
    io::RenderOptions ro;
    ro.view = io::view_from_name(v);
    pictures.emplace_back(v, io::encode_png(io::surface_picture(V, T, ro)));
    write(std::string("form_") + v + ".png", pictures.back().second);
  }
  vertex_vm = vm.values;
  return files;
}

// report.html: the form with its supports and loads (the final form's particles), the summary
std::string report_page(const io::Domain& d, const FormFindResult& r,
                        const geometry::SurfaceExport& ex, const std::vector<double>& vertex_vm,
                        std::vector<std::pair<std::string, std::string>> pictures,
                        const json& summary, const fs::path& out) {
  const Sites& s = *r.sites;
  const double k = io::length_unit(d.units).per_metre;
  HtmlReport h;
  h.summary = summary;
  h.vertices = ex.mesh.vertices;
  h.triangles = ex.mesh.triangles;
  h.von_mises = vertex_vm;
  auto centres = [&](auto&& keep) {
    std::vector<int> at;
    for (int i = 0; i < s.n; ++i)
      if (r.solid[i] && keep(i)) at.push_back(i);
    Eigen::Matrix3Xd p(3, at.size());
    for (size_t j = 0; j < at.size(); ++j) p.col(j) = s.x.col(at[j]) * k;
    return p;
  };
  h.supported = centres([&](int i) { return s.fixed[i] != 0; });
  for (size_t c = 0; c < s.loads.size(); ++c) {
    HtmlReport::Load L;
    L.name = d.load_cases[c].name;
    L.points = centres([&](int i) { return s.loads[c].col(i).squaredNorm() > 0; });
    for (int i = 0; i < s.n; ++i)
      if (r.solid[i]) L.force += s.loads[c].col(i);
    h.loads.push_back(std::move(L));
  }
  h.pictures = std::move(pictures);
  std::ifstream svg(out / "history.svg");
  h.history_svg.assign(std::istreambuf_iterator<char>(svg), std::istreambuf_iterator<char>());
  return report_html(h);
}

}  // namespace

ReportResult write_report(const io::Domain& d, const FormFindResult& r, const fs::path& out) {
  ReportResult rr;
  json& sm = rr.summary;
  sm["name"] = d.name;
  sm["domain"] = fs::absolute(d.file).lexically_normal().string();
  // lengths, areas and volumes in the domain's unit; compliances (the loads' work) in J = N m,
  // stresses in Pa, forces in N
  const io::LengthUnit unit = io::length_unit(d.units);
  sm["units"] = d.units;
  sm["compliance_unit"] = "J";
  sm["status"] = status_name(r.status);
  sm["message"] = r.message;
  sm["iterations"] = r.history.size();
  sm["wall_s"] = r.wall_s;
  if (r.ranks > 1) sm["ranks"] = r.ranks;
  const Sites* s = r.sites.get();
  if (s) {
    sm["l0"] = s->l0 * unit.per_metre;
    sm["sites"] = s->n;
    sm["design_sites"] = s->design_sites;
  }
  sm["target_volume_fraction"] = r.settings.target_volume_fraction;
  if (s) {
    nlohmann::json planes = nlohmann::json::array();
    for (const auto& p : s->planes)
      planes.push_back({{"axis", std::string(1, "xyz"[p.axis])}, {"at", p.at * unit.per_metre}});
    sm["symmetry"] = {{"planes", planes}, {"detected", s->planes_detected}};
  }
  if (!r.history.empty()) {
    const RunTotals t = run_totals(r.history);
    json nl = json::array();
    for (const IterationRecord& h : r.history) {
      if (std::isinf(h.nonlinearity))
        nl.push_back({{"iteration", h.iteration}, {"no_equilibrium", h.nonlinear_message}});
      else if (h.nonlinearity >= 0)
        nl.push_back({{"iteration", h.iteration}, {"value", h.nonlinearity}});
    }
    sm["time_split_s"] = {{"model_build", t.build_s},
                          {"inner_solves", t.solve_s},
                          {"sensitivity_update", t.update_s},
                          {"output", t.io_s}};
    sm["inner_iterations"] = {{"newton", t.newton}, {"cg", t.cg}, {"solves", t.solves}};
    sm["update_check"] = {{"decision_tolerance", r.settings.decision_tolerance},
                          {"re_solves", t.rechecks}};
    sm["linear_iterations"] = t.linear;
    sm["nonlinearity_checks"] = nl;
    sm["volume_fraction"] = r.history.back().volume_fraction;
  }
  const bool finished = r.status == Status::converged || r.status == Status::stationary ||
                        r.status == Status::max_iterations;
  if (!finished) {
    rr.message = r.message;
    io::write_file_atomic(out / "summary.json", io::json_text(sm, 2) + "\n");
    return rr;
  }
  sm["particles"] = r.particles.cols();
  sm["objective"] = {{"full_domain", r.solid_objective},
                     {"uniform_thinning", r.baseline_objective},
                     {"form", r.final_objective},
                     {"form_over_full_domain", r.final_objective / r.solid_objective},
                     {"form_over_uniform_thinning", r.final_objective / r.baseline_objective},
                     {"inner_analysis", r.linear ? "linear" : "nonlinear"}};
  // the last inner analysis: the symmetric part only (mirror images), or the whole form
  sm["inner_model"] = {{"symmetric_part_only", r.mirrored},
                       {"particles_solved", r.solved_particles},
                       {"refinement", s->refinement},
                       {"l0", s->l0 / s->refinement * unit.per_metre}};
  if (r.final_buckling_factor >= 0) sm["buckling_load_factor"] = r.final_buckling_factor;
  rr.ok = true;

  // the STL for architects, in the domain's units
  geometry::ExportOptions eo;
  eo.scale = unit.per_metre;
  eo.unit = unit.name;
  if (!r.settings.smooth_surface) eo.surface.style = geometry::SurfaceStyle::staircase;
  const geometry::SurfaceExport ex =
      geometry::export_surface(r.particles, s->l0, eo, out / "form.stl");
  sm["mesh"] = geometry::mesh_report_json(ex, s->l0, eo.surface, unit);
  rr.surface = ex.mesh;
  if (!ex.written) {
    rr.ok = false;
    rr.message = "the surface of the form fails its checks (see summary.json/mesh); no form.stl";
  }

  // re-analysis of the form through the analysis JSON, per load case (nonlinear, Newton)
  analysis::AnalysisResult case0;
  bool have_case0 = false;
  json re = json::array();
  for (int c = 0; c < static_cast<int>(d.load_cases.size()); ++c) {
    const std::string file = "form_" + d.load_cases[c].name + ".json";
    io::write_file_atomic(out / file, io::json_text(form_analysis_json(d, r, c), 1) + "\n");
    json row = {{"load_case", d.load_cases[c].name},
                {"file", file},
                {"optimiser_compliance", r.history.back().compliance[c]}};
    try {
      // on the run's analysis lattice (the file's refinement), the fields gathered to the
      // form's particles
      const analysis::PreparedCase pc = analysis::prepare_case(io::load_case(out / file));
      analysis::RunOptions ro;
      ro.keep_fields = c == 0;  // the exports' fields: load case 0's re-analysis
      analysis::AnalysisResult ar = analysis::run_analysis(pc, ro);
      if (s->refinement > 1 && ro.keep_fields) gather_fields(r.particles, s->l0, ar);
      row["stop"] = analysis::stop_name(ar.solve.stop);
      row["reanalysed_compliance"] = ar.solve.last.external_work;
      row["relative_difference"] = ar.solve.last.external_work / r.history.back().compliance[c] - 1;
      if (ar.solve.stop != solver::Stop::converged) {
        rr.ok = false;
        rr.message = "the re-analysis of " + file + " did not converge: " + ar.solve.message;
      }
      if (c == 0) case0 = std::move(ar), have_case0 = true;
    } catch (const std::exception& e) {
      rr.ok = false;
      rr.message = "the re-analysis of " + file + " failed: " + e.what();
      row["error"] = e.what();
    }
    re.push_back(row);
  }
  sm["reanalysis"] = re;
  if (ex.written) {
    std::vector<double> vertex_vm;
    std::vector<std::pair<std::string, std::string>> pictures;
    sm["exports"] =
        write_exports(d, ex, have_case0 ? &case0 : nullptr, s->l0, out, vertex_vm, pictures);
    sm["exports"].push_back("report.html");
    io::write_file_atomic(out / "report.html",
                          report_page(d, r, ex, vertex_vm, std::move(pictures), sm, out));
  }
  io::write_file_atomic(out / "summary.json", io::json_text(sm, 2) + "\n");
  return rr;
}

}  // namespace hmps::formfinding
