// The JSON Schemas publish the defaults (docs/design-domain.schema.json, docs/analysis.schema.json,
// keyword "default"): a minimal document, loaded by the program, holds exactly those values, key by
// key; every schema default has its check here; every bundled analysis case validates against the
// analysis schema.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <optional>
#include <set>
#include <string>
#include <utility>
#include <vector>

#include "formfinding/settings.hpp"
#include "io/case_format.hpp"
#include "io/domain_format.hpp"
#include "io/json.hpp"
#include "schema_check.hpp"

using nlohmann::json;
namespace fs = std::filesystem;
namespace geo = hmps::io;
namespace sol = hmps::io;

namespace {

json read_schema(const std::string& name) {
  return sol::read_json_file(std::string(HMPS_DOCS_DIR) + "/" + name);
}

// Every "default" of `s` by key path: "/key" for a member of "properties", "/[]" for the items of
// an array ("/bodies/[]/role"); "$ref"s to "#/$defs/..." are followed and "oneOf" branches walked.
void collect_defaults(const json& s, const json& root, const std::string& path,
                      std::map<std::string, json>& out, int depth = 0) {
  REQUIRE(depth < 64);  // the schemas are not recursive
  if (s.contains("default")) {
    const auto [it, inserted] = out.emplace(path, s.at("default"));
    INFO("two defaults for " << path);
    REQUIRE((inserted || it->second == s.at("default")));
  }
  if (s.contains("$ref")) {
    const std::string ref = s["$ref"];
    collect_defaults(root.at(json::json_pointer(ref.substr(1))), root, path, out, depth + 1);
  }
  if (s.contains("properties"))
    for (auto it = s["properties"].begin(); it != s["properties"].end(); ++it)
      collect_defaults(it.value(), root, path + "/" + it.key(), out, depth + 1);
  if (s.contains("items")) collect_defaults(s["items"], root, path + "/[]", out, depth + 1);
  if (s.contains("oneOf"))
    for (const json& branch : s["oneOf"]) collect_defaults(branch, root, path, out, depth + 1);
}

// Numbers compare by value (a schema's 2 and a program's 2.0 are the same default), the rest
// exactly.
bool same(const json& a, const json& b) {
  if (a.is_number() && b.is_number()) return a.get<double>() == b.get<double>();
  return a == b;
}

// An array's contents as the schema writes an empty default: [] when empty.
template <class V>
json array_value(const V& v) {
  return v.empty() ? json::array() : json("an array of " + std::to_string(v.size()));
}

// Which loaded documents a key is checked on: the bare one (the top-level required keys only),
// the full one (also one minimal item of each optional array, and each optional object empty), or
// both. Top-level arrays are empty only in the bare document, array items exist only in the full.
enum class In { bare, full, both };

template <class Program>
struct KeyCheck {
  using Value = std::function<json(const Program&)>;
  using Meaning = std::function<json(const json&, const Program&)>;
  KeyCheck(std::string k, In i, Value v, Meaning m = nullptr)
      : key(std::move(k)), in(i), value(std::move(v)), meaning(std::move(m)) {}
  std::string key;  ///< path of the default in the schema
  In in;            ///< the documents it is checked on
  Value value;      ///< what the program holds, as JSON
  /// What the program must hold for the schema's default, when not the default itself (special
  /// meanings such as filter_radius 0 = 3 l0); empty: the default itself.
  Meaning meaning;
};

// Set equality of the table's keys and the schema's defaults, then every check on its documents.
template <class Program>
void check_defaults(const json& schema, const std::vector<KeyCheck<Program>>& table,
                    const Program& bare, const Program& full) {
  std::map<std::string, json> defaults;
  collect_defaults(schema, schema, "", defaults);
  std::set<std::string> keys;
  for (const KeyCheck<Program>& c : table) {
    INFO("table key " << c.key);
    CHECK(keys.insert(c.key).second);   // no key twice
    CHECK(defaults.count(c.key) == 1);  // no check for a default that the schema lacks
  }
  for (const auto& d : defaults) {
    INFO("schema default " << d.first << " = " << d.second.dump() << " has no check in the table");
    CHECK(keys.count(d.first) == 1);  // a new schema default needs a check here
  }
  CHECK(keys.size() == defaults.size());

  int checked = 0;
  const std::pair<const char*, const Program*> docs[] = {{"bare", &bare}, {"full", &full}};
  for (const KeyCheck<Program>& c : table) {
    const auto d = defaults.find(c.key);
    if (d == defaults.end()) continue;
    for (const auto& doc : docs) {
      if ((c.in == In::bare && doc.second != &bare) || (c.in == In::full && doc.second != &full))
        continue;
      const json want = c.meaning ? c.meaning(d->second, *doc.second) : d->second;
      const json got = c.value(*doc.second);
      INFO(doc.first << " document, " << c.key << ": schema default " << d->second.dump()
                     << " (the program must hold " << want.dump() << "), program holds "
                     << got.dump());
      CHECK(same(want, got));
      ++checked;
    }
  }
  CHECK(checked >= static_cast<int>(defaults.size()));
}

// The keys of an object, and a schema's "required" list, as sets.
std::set<std::string> keys_of(const json& o) {
  std::set<std::string> k;
  for (auto it = o.begin(); it != o.end(); ++it) k.insert(it.key());
  return k;
}
std::set<std::string> required_of(const json& schema) {
  std::set<std::string> k;
  for (const json& r : schema.value("required", json::array())) k.insert(r.get<std::string>());
  return k;
}

// A folder of its own under the system's temporary folder, removed at the end.
struct TempDir {
  fs::path path;
  TempDir()
      : path(fs::temp_directory_path() / ("hmps-schema-defaults-" + std::to_string(::getpid()))) {
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
};

// The program's enums as the schemas spell them.
std::string role_name(geo::Role r) {
  switch (r) {
    case geo::Role::design:
      return "design";
    case geo::Role::non_design:
      return "non-design";
    case geo::Role::void_:
      return "void";
  }
  return "?";
}
std::string op_name(geo::Op o) { return o == geo::Op::add ? "add" : "subtract"; }
std::string analysis_name(hmps::formfinding::InnerAnalysis a) {
  switch (a) {
    case hmps::formfinding::InnerAnalysis::automatic:
      return "auto";
    case hmps::formfinding::InnerAnalysis::linear:
      return "linear";
    case hmps::formfinding::InnerAnalysis::nonlinear:
      return "nonlinear";
  }
  return "?";
}
std::string buckling_name(int b) {
  return b == 0 ? "off" : b == 1 ? "report" : b == 2 ? "avoid" : "?";
}
std::string strategy_name(hmps::solver::Strategy s) {
  switch (s) {
    case hmps::solver::Strategy::relaxation:
      return "relaxation";
    case hmps::solver::Strategy::load_increment:
      return "load_increment";
    case hmps::solver::Strategy::newton:
      return "newton";
    case hmps::solver::Strategy::fire:
      return "fire";
    case hmps::solver::Strategy::adr:
      return "adr";
  }
  return "?";
}
std::string preconditioner_name(hmps::solver::Preconditioner p) {
  switch (p) {
    case hmps::solver::Preconditioner::multigrid:
      return "multigrid";
    case hmps::solver::Preconditioner::block_jacobi:
      return "block_jacobi";
    case hmps::solver::Preconditioner::none:
      return "none";
  }
  return "?";
}
std::string quantity_name(sol::ProbeSpec::Quantity q) {
  return q == sol::ProbeSpec::Quantity::displacement ? "displacement" : "stress";
}
json optional_value(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

}  // namespace

TEST_CASE("the design-domain schema's defaults are the domain loader's", "[schema][quick]") {
  using geo::Domain;
  const json schema = read_schema("design-domain.schema.json");

  // only the required keys (units "m", so the schema's lengths equal the loaded metres)
  const json bare = json::parse(R"({
    "l0": 0.01,
    "material": {"E": 210e9, "poisson": 0.3, "density": 7850},
    "bodies": [{"box": {"min": [0, 0, 0], "max": [0.1, 0.02, 0.02]}}]
  })");
  // also one item with only its required keys in each optional array, and each optional object
  // empty ({"self_weight": true} is the smallest load case without "loads")
  json full = bare;
  full.update(json::parse(R"({
    "supports": [{"region": {"box": {"min": [-0.001, 0, 0], "max": [0.01, 0.02, 0.02]}},
                  "fix": ["x", "y", "z"]}],
    "load_cases": [{"loads": [{"region": {"point": [0.095, 0.005, 0.005]}, "force": [0, 0, -1]}]},
                   {"self_weight": true}],
    "form_finding": {}
  })"));
  REQUIRE(keys_of(bare) == required_of(schema));
  REQUIRE(hmps::test::schema_violation(schema, schema, bare) == "");
  REQUIRE(hmps::test::schema_violation(schema, schema, full) == "");

  TempDir tmp;
  std::ofstream(tmp.path / "minimal_domain.json") << bare.dump(1);
  std::ofstream(tmp.path / "full_domain.json") << full.dump(1);
  const Domain b = geo::load_domain(tmp.path / "minimal_domain.json");
  const Domain f = geo::load_domain(tmp.path / "full_domain.json");

  using C = KeyCheck<Domain>;
  const std::vector<C> table = {
      {"/units", In::both, [](const Domain& d) { return json(d.units); }},
      {"/bodies/[]/role", In::both,
       [](const Domain& d) { return json(role_name(d.bodies.at(0).role)); }},
      {"/bodies/[]/op", In::both, [](const Domain& d) { return json(op_name(d.bodies.at(0).op)); }},
      {"/supports", In::bare, [](const Domain& d) { return array_value(d.supports); }},
      {"/load_cases", In::bare, [](const Domain& d) { return array_value(d.load_cases); }},
      {"/load_cases/[]/weight", In::full,
       [](const Domain& d) { return json(d.load_cases.at(0).weight); }},
      {"/load_cases/[]/self_weight", In::full,
       [](const Domain& d) { return json(d.load_cases.at(0).self_weight); }},
      {"/load_cases/[]/loads", In::full,
       [](const Domain& d) { return array_value(d.load_cases.at(1).loads); }},
      {"/form_finding/min_member_size", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).min_member_size); }},
      {"/form_finding/keep_out", In::both,
       [](const Domain& d) { return array_value(hmps::formfinding::read_settings(d).keep_out); }},
      {"/form_finding/target_volume_fraction", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).target_volume_fraction);
       }},
      {"/form_finding/evolution_rate", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).evolution_rate); }},
      {"/form_finding/max_addition_ratio", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).max_addition_ratio);
       }},
      // the schema's 0 means 3 l0: a loaded domain holds the radius itself
      {"/form_finding/filter_radius", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).filter_radius); },
       [](const json& dflt, const Domain& d) {
         return dflt.get<double>() == 0 ? json(3 * d.l0) : dflt;
       }},
      {"/form_finding/history_average", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).history_average); }},
      {"/form_finding/convergence_tolerance", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).convergence_tolerance);
       }},
      {"/form_finding/max_iterations", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).max_iterations); }},
      {"/form_finding/inner_tolerance", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).inner_tolerance); }},
      {"/form_finding/decision_tolerance", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).decision_tolerance);
       }},
      {"/form_finding/analysis", In::both,
       [](const Domain& d) {
         return json(analysis_name(hmps::formfinding::read_settings(d).analysis));
       }},
      {"/form_finding/nonlinearity_tolerance", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).nonlinearity_tolerance);
       }},
      {"/form_finding/nonlinearity_interval", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).nonlinearity_interval);
       }},
      {"/form_finding/min_moment_ratio", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).min_moment_ratio); }},
      {"/form_finding/frame_interval", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).frame_interval); }},
      {"/form_finding/fit", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).fit == hmps::solver::Fit::quadratic
                         ? "quadratic"
                         : "linear");
       }},
      {"/form_finding/stabilisation", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).stabilisation); }},
      {"/form_finding/buckling", In::both,
       [](const Domain& d) {
         return json(buckling_name(hmps::formfinding::read_settings(d).buckling));
       }},
      {"/form_finding/buckling_interval", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).buckling_interval); }},
      {"/form_finding/buckling_weight", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).buckling_weight); }},
      {"/form_finding/surface", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).smooth_surface ? "smooth" : "staircase");
       }},
      {"/form_finding/sensitivity", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).removal_energy ? "removal_energy"
                                                                        : "strain_energy");
       }},
      {"/form_finding/freeze_supports", In::both,
       [](const Domain& d) { return json(hmps::formfinding::read_settings(d).freeze_supports); }},
      // the schema's 0 means the rule on the filter radius: a loaded domain holds r itself
      {"/form_finding/analysis_refinement", In::both,
       [](const Domain& d) {
         return json(hmps::formfinding::read_settings(d).analysis_refinement);
       },
       [](const json& dflt, const Domain& d) {
         const auto st = hmps::formfinding::read_settings(d);
         return dflt.get<int>() == 0
                    ? json(hmps::formfinding::auto_refinement(d.l0, st.filter_radius))
                    : dflt;
       }},
  };
  check_defaults(schema, table, b, f);

  // defaults without a fixed value, stated in the schema's descriptions
  CHECK(b.name == "minimal_domain");
  CHECK(f.bodies.at(0).name == "body0");
  CHECK(f.supports.at(0).name == "support0");
  CHECK(f.load_cases.at(0).name == "case0");
  CHECK(f.load_cases.at(1).name == "case1");
}

TEST_CASE("the analysis schema's defaults are the analysis loader's", "[schema][quick]") {
  using sol::AnalysisCase;
  const json schema = read_schema("analysis.schema.json");

  // only the required keys
  const json bare = json::parse(R"({
    "material": {"E": 210e9, "poisson": 0.3, "density": 7850},
    "lattice": {"l0": 0.01, "boxes": [{"min": [0, 0, 0], "max": [0.1, 0.02, 0.02]}]},
    "constraints": [{"region": {"box": {"min": [0, 0, 0], "max": [0.01, 0.02, 0.02]}},
                     "fix": ["x", "y", "z"]}],
    "loads": [{"region": {"point": [0.095, 0.005, 0.005]}, "force": [0, 0, -1]}]
  })");
  // also one item with only its required keys in each optional array, and each optional object
  // empty
  json full = bare;
  full.update(json::parse(R"({
    "solver": {},
    "output": {"probes": [{"component": "z", "region": {"point": [0.095, 0.005, 0.005]}}]}
  })"));
  REQUIRE(keys_of(bare) == required_of(schema));
  REQUIRE(hmps::test::schema_violation(schema, schema, bare) == "");
  REQUIRE(hmps::test::schema_violation(schema, schema, full) == "");

  const AnalysisCase b = sol::parse_case(bare, "minimal_case.json");
  const AnalysisCase f = sol::parse_case(full, "full_case.json");

  using C = KeyCheck<AnalysisCase>;
  const std::vector<C> table = {
      {"/lattice/re_factor", In::both, [](const AnalysisCase& c) { return json(c.re_factor); }},
      {"/lattice/refinement", In::both, [](const AnalysisCase& c) { return json(c.refinement); }},
      {"/lattice/fit", In::both,
       [](const AnalysisCase& c) {
         return json(c.fit == hmps::solver::Fit::quadratic ? "quadratic" : "linear");
       }},
      {"/lattice/stabilisation", In::both,
       [](const AnalysisCase& c) { return json(c.stabilisation); }},
      {"/solver/strategy", In::both,
       [](const AnalysisCase& c) { return json(strategy_name(c.solver.strategy)); }},
      // null: computed from the stability analysis
      {"/solver/alpha", In::both,
       [](const AnalysisCase& c) { return optional_value(c.solver.alpha); }},
      {"/solver/viscosity", In::both,
       [](const AnalysisCase& c) { return optional_value(c.solver.nu); }},
      {"/solver/tolerance", In::both,
       [](const AnalysisCase& c) { return json(c.solver.tolerance); }},
      {"/solver/max_steps", In::both,
       [](const AnalysisCase& c) { return json(c.solver.max_steps); }},
      {"/solver/ramp_time", In::both,
       [](const AnalysisCase& c) { return json(c.solver.ramp_time); }},
      {"/solver/threads", In::both, [](const AnalysisCase& c) { return json(c.solver.threads); }},
      {"/solver/preconditioner", In::both,
       [](const AnalysisCase& c) { return json(preconditioner_name(c.solver.preconditioner)); }},
      {"/solver/multigrid_cycle", In::both,
       [](const AnalysisCase& c) {
         const auto k = c.solver.multigrid_cycle;
         return json(k == hmps::solver::MultigridCycle::v   ? "v"
                     : k == hmps::solver::MultigridCycle::w ? "w"
                                                            : "automatic");
       }},
      {"/output/history_interval", In::both,
       [](const AnalysisCase& c) { return json(c.output.history_interval); }},
      {"/output/vtu_interval", In::both,
       [](const AnalysisCase& c) { return json(c.output.vtu_interval); }},
      {"/output/probes", In::bare,
       [](const AnalysisCase& c) { return array_value(c.output.probes); }},
      {"/output/probes/[]/quantity", In::full,
       [](const AnalysisCase& c) { return json(quantity_name(c.output.probes.at(0).quantity)); }},
  };
  check_defaults(schema, table, b, f);

  // defaults without a fixed value, stated in the schema's descriptions
  CHECK(b.name == "minimal_case");
  CHECK(f.output.probes.at(0).name == "probe0");
}

TEST_CASE("every bundled analysis case validates against the analysis schema", "[schema][quick]") {
  const json schema = read_schema("analysis.schema.json");
  int n = 0;
  for (const auto& e : fs::directory_iterator(HMPS_CASES_DIR)) {
    if (!e.is_regular_file() || e.path().extension() != ".json") continue;
    INFO(e.path().filename().string());
    const json doc = sol::read_json_file(e.path().string());
    CHECK(hmps::test::schema_violation(schema, schema, doc) == "");
    CHECK_NOTHROW(sol::load_case(e.path()));  // and the loader agrees
    ++n;
  }
  REQUIRE(n >= 30);
}
