// `hmps verify --suite`: the reference suite as a designer states it (each shape clamped on a
// face, loaded on a face), solved at 5, 10 and 20 particles across its thinnest dimension with
// the default linear model and the quadratic fit, against the continuum FE of the stated problem
// on the finest grid (cases/reference/stated_suite_fe.json, made by scripts/stated_suite.py's
// FE with the same definitions), with the observed order of the error.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "analysis/analysis.hpp"
#include "io/json.hpp"
#include "io/output.hpp"
#include "studies/studies.hpp"

namespace hmps::studies {

using nlohmann::json;

namespace {

json box(double x0, double y0, double z0, double x1, double y1, double z1) {
  return {{"min", {x0, y0, z0}}, {"max", {x1, y1, z1}}};
}

json face_load(const json& region_box, double fx, double fy, double fz, const char* face) {
  return {{"region", {{"box", region_box}}}, {"force", {fx, fy, fz}}, {"face", face}};
}

// one shape of the suite: its thinnest dimension [m] and its case at spacing l0 [m]
struct Shape {
  const char* name;
  const char* label;
  double thin;
  std::vector<int> across;  // particles across the thinnest dimension, coarse to fine
  json (*lattice)(double l0);
  json (*clamp)(double l0);  // the layer held by the face clamp, with its face
  json (*loads)(double l0);
};

json held(const json& layer, const char* face) {
  return json::array({{{"region", {{"box", layer}}}, {"fix", {"x", "y", "z"}}, {"face", face}}});
}

// the definitions of scripts/stated_suite.py (lengths in m, forces in N: a linear response)
const std::vector<Shape>& shapes() {
  static const std::vector<Shape> s = {
      {"l_bracket",
       "L-bracket (arms 0.4 m, sections 0.1 m; clamp on the top face, load on the "
       "arm's end face)",
       0.1,
       {5, 10, 20},
       [](double) {
         return json::array({box(0, 0, 0, 0.4, 0.1, 0.1), box(0, 0, 0.1, 0.1, 0.1, 0.4)});
       },
       [](double l0) { return held(box(0, 0, 0.4 - l0, 0.1, 0.1, 0.4), "+z"); },
       [](double l0) {
         return json::array({face_load(box(0.4 - l0, 0, 0, 0.4, 0.1, 0.1), 0, 0, -1000, "+x")});
       }},
      {"plate_hole",
       "plate 0.4 × 0.2 × 0.04 m, 0.08 m square hole, tension",
       0.04,
       {5, 10},
       [](double) {
         const double t = 0.04;
         return json::array({box(0, 0, 0, 0.16, 0.2, t), box(0.24, 0, 0, 0.4, 0.2, t),
                             box(0.16, 0, 0, 0.24, 0.06, t), box(0.16, 0.14, 0, 0.24, 0.2, t)});
       },
       [](double l0) { return held(box(0, 0, 0, l0, 0.2, 0.04), "-x"); },
       [](double l0) {
         return json::array({face_load(box(0.4 - l0, 0, 0, 0.4, 0.2, 0.04), 1e4, 0, 0, "+x")});
       }},
      {"torsion_bar",
       "torsion bar 0.5 × 0.1 × 0.1 m (opposite forces on the outer fifths of the "
       "end face)",
       0.1,
       {5, 10, 20},
       [](double) { return json::array({box(0, 0, 0, 0.5, 0.1, 0.1)}); },
       [](double l0) { return held(box(0, 0, 0, l0, 0.1, 0.1), "-x"); },
       [](double l0) {
         return json::array({face_load(box(0.5 - l0, 0, 0, 0.5, 0.02, 0.1), 0, 0, -1000, "+x"),
                             face_load(box(0.5 - l0, 0.08, 0, 0.5, 0.1, 0.1), 0, 0, 1000, "+x")});
       }},
      {"deep_beam",
       "deep cantilever 0.4 × 0.1 × 0.2 m (L / h = 2), end shear",
       0.1,
       {5, 10, 20},
       [](double) { return json::array({box(0, 0, 0, 0.4, 0.1, 0.2)}); },
       [](double l0) { return held(box(0, 0, 0, l0, 0.1, 0.2), "-x"); },
       [](double l0) {
         return json::array({face_load(box(0.4 - l0, 0, 0, 0.4, 0.1, 0.2), 0, 0, -1000, "+x")});
       }},
      {"slender_beam",
       "slender cantilever 0.8 × 0.1 × 0.1 m (L / h = 8), end shear",
       0.1,
       {5, 10, 20},
       [](double) { return json::array({box(0, 0, 0, 0.8, 0.1, 0.1)}); },
       [](double l0) { return held(box(0, 0, 0, l0, 0.1, 0.1), "-x"); },
       [](double l0) {
         return json::array({face_load(box(0.8 - l0, 0, 0, 0.8, 0.1, 0.1), 0, 0, -100, "+x")});
       }},
  };
  return s;
}

}  // namespace

json stated_suite_case(const std::string& name, int across, bool quadratic) {
  for (const Shape& s : shapes()) {
    if (name != s.name) continue;
    const double l0 = s.thin / across;
    json d = {{"name", s.name},
              {"description", std::string(s.label) + ", as stated (face clamp, face loads)"},
              {"material", {{"E", 210e9}, {"poisson", 0.3}, {"density", 7850}}},
              {"lattice", {{"l0", l0}, {"boxes", s.lattice(l0)}}},
              {"constraints", s.clamp(l0)},
              {"loads", s.loads(l0)},
              {"solver", {{"strategy", "newton"}, {"tolerance", 1e-9}}}};
    if (quadratic) d["lattice"]["fit"] = "quadratic";
    return d;
  }
  throw std::invalid_argument("no suite case named " + name);
}

int run_stated_suite(const VerifyOptions& a) {
  const std::string ref_file = a.cases_dir + "/reference/stated_suite_fe.json";
  json ref;
  try {
    ref = io::read_json_file(ref_file).at("compliance_J");
  } catch (const std::exception& e) {
    std::fprintf(stderr, "hmps verify --suite: %s: %s\n", ref_file.c_str(), e.what());
    return 2;
  }
  std::ostringstream md;
  md << "The suite as stated (each shape clamped on a face by a face constraint and loaded on a "
        "face), hmps / FE − 1 against CalculiX C3D8I of the stated problem on the finest grid ("
     << ref_file
     << "); order: log₂ of successive |errors| (left out where the error changes sign or does "
        "not fall). Goal of the accuracy issue: within 3 % at 5 across, 1 % at 10.\n\n"
        "| case | across | l0 [m] | particles | linear fit, c = 3.5 (default) / FE − 1 | order | "
        "quadratic fit, c = 20 / FE − 1 | order |\n|---|---|---|---|---|---|---|---|\n";
  json rows = json::array();
  int failures = 0;
  const auto t0 = std::chrono::steady_clock::now();
  for (const Shape& s : shapes()) {
    if (!a.only.empty() && std::string(s.name).find(a.only) == std::string::npos) continue;
    std::vector<int> across = s.across;
    if (a.coarse && across.size() > 2) across.resize(2);
    const std::string finest = std::to_string(s.across.back());
    if (!ref.contains(s.name) || !ref[s.name].contains(finest)) {
      std::fprintf(stderr, "hmps verify --suite: %s has no FE reference for %s at %s across\n",
                   ref_file.c_str(), s.name, finest.c_str());
      return 2;
    }
    const double fe = ref[s.name][finest].get<double>();
    double last[2] = {NAN, NAN};
    for (int k : across) {
      json row = {{"case", s.name}, {"across", k}, {"l0", s.thin / k}, {"fe_C", fe}};
      std::string cells;
      long particles = 0;
      for (int q = 0; q < 2; ++q) {
        const char* fit = q ? "quadratic" : "linear";
        double e = NAN;
        try {
          const analysis::PreparedCase pc =
              analysis::prepare_case(io::parse_case(stated_suite_case(s.name, k, q), "suite"));
          const analysis::AnalysisResult r = analysis::run_analysis(pc, analysis::RunOptions{});
          particles = pc.cm.model.n - pc.cm.clamp_points;
          if (r.solve.stop == solver::Stop::converged) e = r.compliance / fe - 1;
        } catch (const std::exception& ex) {
          std::fprintf(stderr, "hmps verify --suite: %s at %d across: %s\n", s.name, k, ex.what());
        }
        char cell[64];
        if (!std::isfinite(e)) {
          ++failures;
          cells += " failed | |";
        } else {
          const double order = std::isfinite(last[q]) && std::abs(e) > 0 && last[q] / e > 0 &&
                                       std::abs(last[q]) > std::abs(e)
                                   ? std::log2(last[q] / e)
                                   : NAN;
          std::snprintf(cell, sizeof cell, " %+.2f %% |", 100 * e);
          cells += cell;
          if (std::isfinite(order))
            std::snprintf(cell, sizeof cell, " %.2f |", order), cells += cell;
          else
            cells += " |";
          row[std::string("error_") + fit] = e;
        }
        last[q] = e;
        const double el =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        std::fprintf(stderr, "hmps verify --suite: %s, %d across, %s fit done (%.0f s)\n", s.name,
                     k, fit, el);
      }
      row["particles"] = particles;
      rows.push_back(row);
      char head[160];
      std::snprintf(head, sizeof head, "| %s | %d | %g | %ld |", s.name, k, s.thin / k, particles);
      md << head << cells << "\n";
    }
  }
  std::printf("%s", md.str().c_str());
  if (!a.json_file.empty()) io::write_file_atomic(a.json_file, io::json_text(rows, 2) + "\n");
  return failures == 0 ? 0 : 1;
}

}  // namespace hmps::studies
