// `hmps bench quality`: final forms judged by continuum FE of their own voxels (CalculiX
// C3D8I; skipped with a message when CalculiX is absent): FE compliance as the problem is stated
// (supports and loads on the faces) and with hmps's own placement, C / C_solid and C / C_thinning
// by FE, hmps C / FE C, connected pieces, symmetry defects, iterations and wall time, for the
// cantilever of the SIMP benchmark at two (three with --full) resolutions with the same filter
// radius in metres, and the bundled domains at their own spacing and at half of it (the same
// filter radius); each with the optimiser variants side by side, and per domain the overlap of
// its default forms at two spacings (mesh independence).
#include <omp.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "bench/bench.hpp"
#include "formfinding/formfind.hpp"
#include "formfinding/settings.hpp"
#include "formfinding/simp.hpp"
#include "formfinding/update.hpp"
#include "geometry/voxel_topology.hpp"
#include "geometry/voxelize.hpp"
#include "io/benchmark_domains.hpp"
#include "io/domain_format.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "studies/fe_reference.hpp"

namespace hmps::bench {

namespace {

namespace fs = std::filesystem;
using namespace hmps::formfinding;
using nlohmann::json;

// the 2 × 1 × 1 m cantilever of the PETSc SIMP benchmark at nx particles along x: clamped on the
// first particle layer at x = 0, a line load of 1 MN on the bottom particle row at x = 2, volume
// fraction 0.12, filter radius 0.09375 m (3 l0 at 64 along x) at every spacing
// the SIMP benchmark's cantilever with the bench's filter radius (the same in metres at every
// resolution) and iteration cap
json cantilever_domain(int nx) {
  return io::cantilever_domain(
      nx, {{"target_volume_fraction", 0.12}, {"filter_radius", 0.09375}, {"max_iterations", 150}});
}

// face-connected pieces of the solid set
int pieces(const Sites& s, const std::vector<std::uint8_t>& solid) {
  std::vector<std::uint8_t> seen(s.n, 0);
  int count = 0;
  for (int i = 0; i < s.n; ++i) {
    if (!solid[i] || seen[i]) continue;
    ++count;
    std::vector<int> q{i};
    seen[i] = 1;
    for (size_t k = 0; k < q.size(); ++k)
      for (int j : s.face[q[k]])
        if (j >= 0 && solid[j] && !seen[j]) seen[j] = 1, q.push_back(j);
  }
  return count;
}

// solid sites whose mirror image about a plane of the problem's own symmetry (detected from
// the sites, whether or not the run used it) is void, summed over the planes
long symmetry_defects(const Sites& s, const std::vector<std::uint8_t>& solid) {
  long defects = 0;
  for (const io::SymmetryPlane& p : detect_symmetry(s)) {
    const std::vector<int> image = mirror_sites(s, p.axis, p.at);
    for (int i = 0; i < s.n; ++i) defects += solid[i] && (image[i] < 0 || !solid[image[i]]);
  }
  return defects;
}

// the FE objective of a form with the placement asked for
studies::FeResult fe_objective(const io::Domain& d, const Sites& s,
                               const std::vector<std::uint8_t>& solid,
                               studies::FePlacement placement,
                               studies::FeElement element = studies::FeElement::c3d8i) {
  studies::FeOptions o;
  o.placement = placement;
  o.element = element;
  o.threads = omp_get_max_threads();
  return studies::form_fe_objective(d, s, solid, o);
}

// a bundled domain at half its spacing with the same filter radius in its length unit (the
// default 3 l0 written out first): the second resolution of each bundled domain
json halved(json j) {
  const double l0 = j.at("l0").get<double>();
  json& ff = j["form_finding"];
  if (!ff.contains("filter_radius") || ff["filter_radius"].get<double>() == 0)
    ff["filter_radius"] = 3 * l0;
  j["l0"] = l0 / 2;
  return j;
}

// whether a run's name is selected by --only: empty selects every run; otherwise a
// comma-separated list, a name being selected when it contains an item (one ending in `$`:
// when it ends with the rest)
bool selected(const std::string& only, const std::string& name) {
  if (only.empty()) return true;
  std::stringstream list(only);
  for (std::string item; std::getline(list, item, ',');) {
    if (item.empty()) continue;
    if (item.back() == '$') {
      item.pop_back();
      if (name.size() >= item.size() &&
          name.compare(name.size() - item.size(), item.size(), item) == 0)
        return true;
    } else if (name.find(item) != std::string::npos) {
      return true;
    }
  }
  return false;
}

struct Variant {
  std::string name;
  json form_finding;  // keys merged into the domain's form_finding
};

}  // namespace

int run_quality(const BenchOptions& a) {
  const fs::path out = a.out_dir.empty() ? "results/bench/quality" : a.out_dir;
  fs::create_directories(out);
  const bool fe = studies::fe_available();
  if (!fe)
    std::fprintf(stderr,
                 "bench quality: CalculiX (ccx) not found: the FE columns are skipped "
                 "(apt-get install calculix-ccx)\n");
  // (label, domain JSON): the cantilever at 32 and 64 (and 128) along x, the bundled domains
  std::vector<std::pair<std::string, json>> domains;
  for (int nx : {32, 64})
    domains.emplace_back("cantilever_" + std::to_string(nx), cantilever_domain(nx));
  if (a.full) domains.emplace_back("cantilever_128", cantilever_domain(128));
  // (coarse, fine) labels of the same domain at two spacings
  std::vector<std::pair<std::string, std::string>> pairs = {{"cantilever_32", "cantilever_64"}};
  if (a.full) pairs.emplace_back("cantilever_64", "cantilever_128");
  for (const char* stem : {"bridge", "canopy", "arch_stl", "torsion_bar", "mbb_beam"}) {
    std::ifstream f(fs::path(HMPS_CASES_DIR) / "domains" / (std::string(stem) + ".json"));
    json j = json::parse(f);
    domains.emplace_back(stem, j);
    domains.emplace_back(std::string(stem) + "_fine", halved(j));
    pairs.emplace_back(stem, std::string(stem) + "_fine");
  }
  const std::vector<Variant> variants = {{"beso", json::object()},
                                         {"simp_reference", json::object()},
                                         {"beso_frozen_supports", {{"freeze_supports", true}}},
                                         {"beso_quadratic_fit", {{"fit", "quadratic"}}},
                                         {"beso_design_lattice", {{"analysis_refinement", 1}}}};
  const int threads = omp_get_max_threads();
  std::ostringstream md;
  md << "Final forms judged by continuum FE of their own voxels (CalculiX C3D8I, one hexahedron "
        "per particle), "
     << threads
     << " threads. FE faces: supports and loads as the problem is stated (a support or load box "
        "one layer thick on the form's bounding-box face acts on that face's nodes: the clamp on "
        "the x = 0 face and the line load on the edge nodes of the SIMP benchmark); FE particles: "
        "hmps's placement (the supported voxels' nodes fixed, each particle's force over its "
        "voxel's nodes). C solid / C thinning by FE: the full design domain's FE (faces), "
        "thinning = C_solid × sites / particles (E scaled by the volume ratio, linear). Pieces: "
        "face-connected components. Tunnels, cavities: β1 and β2 of the voxels' union (a ring has "
        "one tunnel; geometry::voxel_topology). Defects: solid particles whose mirror image about "
        "a plane "
        "of the problem's symmetry is void. Wall: the form finding alone. simp_reference: "
        "the SIMP reference (formfinding/simp.hpp: p = 3, density filter of the same radius, OC, "
        "every site in the inner model) thresholded to the volume (hmps C: the thresholded "
        "form's; grey C: the last grey design's). C3D20R: FE particles again with one 20-node "
        "hexahedron per voxel (the check of C3D8I on members two or three voxels thick, which "
        "one C3D8I per voxel makes too stiff; forms of at most 20,000 particles, all with "
        "--full).\n\n"
        "| domain | variant | l0 [m] | analysis r | filter [m] | particles | volume fraction | "
        "iterations | status | wall [s] | hmps C [J] | grey C [J] | FE C faces [J] | "
        "FE C particles [J] | hmps C / FE C particles | FE C particles C3D20R [J] | "
        "hmps C / FE C3D20R | C / C solid (FE) | C / C thinning (FE) | "
        "pieces | tunnels | cavities | defects |\n"
        "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
        "---|\n";
  json rows = json::array();
  int failures = 0;
  // the default optimiser's form per domain label, for the resolution pairs
  struct Form {
    std::shared_ptr<const Sites> sites;
    std::vector<std::uint8_t> solid;
    json fe_faces;  // FE C faces [J] or null
    double hmps_c = 0;
    long tunnels = 0;
  };
  std::map<std::string, Form> forms;
  // one row: the form judged by FE with both placements (the full domain's FE once per domain)
  auto emit = [&](const std::string& label, const std::string& variant, const io::Domain& d,
                  const Sites& s, double filter, const std::vector<std::uint8_t>& solid,
                  double volume_fraction, int iterations, const char* status, double wall,
                  double hmps_c, double grey_c, double& solid_fe) {
    const std::string name = label + "_" + variant;
    long n = 0;
    for (auto b : solid) n += b;
    studies::FeResult faces, parts, parts20;
    if (fe) {
      faces = fe_objective(d, s, solid, studies::FePlacement::faces);
      parts = fe_objective(d, s, solid, studies::FePlacement::particles);
      if (n <= 20000 || a.full) {
        parts20 =
            fe_objective(d, s, solid, studies::FePlacement::particles, studies::FeElement::c3d20r);
        if (!parts20.ok)
          std::fprintf(stderr, "bench quality: %s: FE particles C3D20R: %s\n", name.c_str(),
                       parts20.message.c_str());
      }
      const bool box_small = s.n <= 40000 || a.full;
      if (std::isnan(solid_fe) && box_small) {
        const studies::FeResult full =
            fe_objective(d, s, std::vector<std::uint8_t>(s.n, 1), studies::FePlacement::faces);
        if (full.ok) solid_fe = full.compliance;
      }
      if (!faces.ok)
        std::fprintf(stderr, "bench quality: %s: FE faces: %s\n", name.c_str(),
                     faces.message.c_str());
      if (!parts.ok)
        std::fprintf(stderr, "bench quality: %s: FE particles: %s\n", name.c_str(),
                     parts.message.c_str());
    }
    const double fe_faces = faces.ok ? faces.compliance : NAN;
    const double fe_parts = parts.ok ? parts.compliance : NAN;
    const double fe_parts20 = parts20.ok ? parts20.compliance : NAN;
    const double over_solid = fe_faces / solid_fe;
    const double over_thin = over_solid * double(n) / double(s.n);
    const int pc = pieces(s, solid);
    const long defects = symmetry_defects(s, solid);
    std::vector<Eigen::Vector3i> voxels;
    for (int i = 0; i < s.n; ++i)
      if (solid[i]) voxels.push_back(s.ijk[i]);
    const geometry::VoxelTopology topo = geometry::voxel_topology(voxels);
    char line[700];
    std::snprintf(
        line, sizeof line,
        "| %s | %s | %.5g | %d | %.5g | %ld | %.4f | %d | %s | %.1f | %.5g | %.5g | %.5g | "
        "%.5g | %.4f | %.5g | %.4f | %.4f | %.4f | %d | %ld | %ld | %ld |\n",
        label.c_str(), variant.c_str(), s.l0, s.refinement, filter, n, volume_fraction, iterations,
        status, wall, hmps_c, grey_c, fe_faces, fe_parts, hmps_c / fe_parts, fe_parts20,
        hmps_c / fe_parts20, over_solid, over_thin, pc, topo.tunnels, topo.cavities, defects);
    md << line;
    auto num = [](double x) { return std::isfinite(x) ? json(x) : json(nullptr); };
    rows.push_back({{"domain", label},
                    {"variant", variant},
                    {"l0", s.l0},
                    {"analysis_refinement", s.refinement},
                    {"filter_radius", filter},
                    {"particles", n},
                    {"volume_fraction", volume_fraction},
                    {"iterations", iterations},
                    {"status", status},
                    {"wall_s", wall},
                    {"hmps_compliance", hmps_c},
                    {"hmps_compliance_grey", num(grey_c)},
                    {"fe_compliance_faces", num(fe_faces)},
                    {"fe_compliance_particles", num(fe_parts)},
                    {"hmps_over_fe_particles", num(hmps_c / fe_parts)},
                    {"fe_compliance_particles_c3d20r", num(fe_parts20)},
                    {"hmps_over_fe_particles_c3d20r", num(hmps_c / fe_parts20)},
                    {"fe_compliance_over_solid", num(over_solid)},
                    {"fe_compliance_over_thinning", num(over_thin)},
                    {"pieces", pc},
                    {"tunnels", topo.tunnels},
                    {"cavities", topo.cavities},
                    {"symmetry_defects", defects}});
  };
  for (const auto& [label, dj] : domains) {
    double solid_fe = NAN;  // per domain, the full design domain by FE (faces)
    for (const Variant& v : variants) {
      // the quadratic fit (five times the linear model's time) on the cantilevers; every
      // domain with --full
      const bool cantilever = label.rfind("cantilever", 0) == 0;
      if (v.name == "beso_quadratic_fit" && !cantilever && !a.full) continue;
      // the SIMP reference (every site in every solve, 250 iterations) likewise
      if (v.name == "simp_reference" && !cantilever && !a.full) continue;
      // the inner analysis on the design lattice where the default refines it (the 32 grid)
      if (v.name == "beso_design_lattice" && label != "cantilever_32") continue;
      // the bundled domains' second resolution: the default optimiser only
      const bool fine = label.size() > 5 && label.compare(label.size() - 5, 5, "_fine") == 0;
      if (fine && v.name != "beso") continue;
      const std::string name = label + "_" + v.name;
      if (!selected(a.only, name)) continue;
      std::fprintf(stderr, "bench quality: %s\n", name.c_str());
      json j = dj;
      for (auto& [k, val] : v.form_finding.items()) j["form_finding"][k] = val;
      const fs::path dir = out / name;
      fs::create_directories(dir);
      // STL bodies resolve relative to the domain file: keep bundled domains where they are
      fs::path file = dir / "domain.json";
      if (label.rfind("arch_stl", 0) == 0)
        for (auto& b : j["bodies"])
          if (b.contains("stl"))
            b["stl"] =
                (fs::path(HMPS_CASES_DIR) / "domains" / b["stl"].get<std::string>()).string();
      io::write_file_atomic(file, io::json_text(j, 1) + "\n");
      io::Domain d;
      FormFindResult r;
      try {
        d = io::load_domain(file);
        if (v.name == "simp_reference") {
          // the SIMP reference on the sites, settings and inner model of the BESO run
          const Settings st = read_settings(d);
          const Sites s = make_sites(d, st, geometry::voxelize(d), FormFindOptions{}.re_factor);
          SimpOptions so;
          so.progress = a.progress;
          const SimpResult sr = simp_reference(s, st, d.material, so);
          if (!sr.ok) {
            std::fprintf(stderr, "bench quality: %s: %s\n", name.c_str(), sr.message.c_str());
            ++failures;
            continue;
          }
          emit(label, v.name, d, s, st.filter_radius, sr.solid,
               double(solid_design(s, sr.solid)) / double(s.design_sites), sr.iterations,
               sr.converged ? "converged" : "max_iterations", sr.wall_s, sr.thresholded_objective,
               sr.grey_objective, solid_fe);
          continue;
        }
        FormFindOptions o;
        r = form_find(d, read_settings(d), o);
      } catch (const std::exception& e) {
        std::fprintf(stderr, "bench quality: %s: %s\n", name.c_str(), e.what());
        ++failures;
        continue;
      }
      if (r.status == Status::failed) {
        std::fprintf(stderr, "bench quality: %s: %s\n", name.c_str(), r.message.c_str());
        ++failures;
        continue;
      }
      const IterationRecord& last = r.history.back();
      emit(label, v.name, d, *r.sites, r.settings.filter_radius, r.solid, last.volume_fraction,
           int(r.history.size()) - 1, status_name(r.status), r.wall_s, r.final_objective, NAN,
           solid_fe);
      if (v.name == "beso")
        forms[label] = {r.sites, r.solid, rows.back()["fe_compliance_faces"], r.final_objective,
                        rows.back()["tunnels"].get<long>()};
    }
  }
  // mesh independence: each domain's default forms at its two spacings
  md << "\nThe same domain at two spacings with the same filter radius (default optimiser): "
        "overlap = volume of the two forms' intersection / volume of their union.\n\n"
        "| domain | l0 coarse / fine [m] | overlap | tunnels coarse / fine | "
        "hmps C coarse / fine [J] | FE C faces coarse / fine [J] |\n|---|---|---|---|---|---|\n";
  for (const auto& [c, f] : pairs) {
    if (!forms.count(c) || !forms.count(f)) continue;
    const Form &fc = forms[c], &ff = forms[f];
    const double iou = form_overlap(*fc.sites, fc.solid, *ff.sites, ff.solid);
    auto num = [](const json& x) { return x.is_number() ? x.get<double>() : NAN; };
    char line[300];
    std::snprintf(line, sizeof line,
                  "| %s | %.5g / %.5g | %.3f | %ld / %ld | %.5g / %.5g | %.5g / %.5g |\n",
                  c.c_str(), fc.sites->l0, ff.sites->l0, iou, fc.tunnels, ff.tunnels, fc.hmps_c,
                  ff.hmps_c, num(fc.fe_faces), num(ff.fe_faces));
    md << line;
    rows.push_back({{"kind", "resolution_pair"},
                    {"domain", c},
                    {"fine", f},
                    {"l0_coarse", fc.sites->l0},
                    {"l0_fine", ff.sites->l0},
                    {"overlap", iou},
                    {"tunnels_coarse", fc.tunnels},
                    {"tunnels_fine", ff.tunnels},
                    {"hmps_compliance_coarse", fc.hmps_c},
                    {"hmps_compliance_fine", ff.hmps_c},
                    {"fe_compliance_faces_coarse", fc.fe_faces},
                    {"fe_compliance_faces_fine", ff.fe_faces}});
  }
  std::printf("%s", md.str().c_str());
  io::write_file_atomic(out / "quality.md", md.str());
  write_rows(a.json_file, rows);
  return failures == 0 ? 0 : 1;
}

}  // namespace hmps::bench
