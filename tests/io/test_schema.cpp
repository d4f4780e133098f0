// The published JSON Schema and the loader agree on every bundled domain and on bad inputs.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <functional>

#include "formfinding/settings.hpp"
#include "io/domain_format.hpp"
#include "io/json.hpp"
#include "schema_check.hpp"

using nlohmann::json;
namespace fs = std::filesystem;

namespace {

const json& schema() {
  static const json s = hmps::io::read_json_file(HMPS_DOCS_DIR "/design-domain.schema.json");
  return s;
}

bool loader_accepts(const json& doc, const fs::path& dir) {
  const fs::path f = dir / (".schema-test-" + std::to_string(::getpid()) + ".json");
  std::ofstream(f) << doc.dump();
  bool ok = true;
  try {
    // the program's whole validation: the format, then the form-finding settings
    hmps::formfinding::read_settings(hmps::io::load_domain(f));
  } catch (const hmps::io::InputError&) {
    ok = false;
  }
  fs::remove(f);
  return ok;
}

}  // namespace

TEST_CASE("every bundled domain validates against the schema and loads", "[schema]") {
  int n = 0;
  for (const auto& e : fs::directory_iterator(std::string(HMPS_CASES_DIR) + "/domains")) {
    if (e.path().extension() != ".json") continue;
    const json doc = hmps::io::read_json_file(e.path().string());
    INFO(e.path().filename());
    REQUIRE(hmps::test::schema_violation(schema(), schema(), doc) == "");
    REQUIRE(loader_accepts(doc, e.path().parent_path()));
    ++n;
  }
  REQUIRE(n >= 4);
}

TEST_CASE("schema and loader reject the same bad documents", "[schema]") {
  const fs::path dir = std::string(HMPS_CASES_DIR) + "/domains";
  const json base = hmps::io::read_json_file((dir / "bridge.json").string());
  std::vector<json> bad;
  auto mutate = [&](auto fn) {
    json d = base;
    fn(d);
    bad.push_back(d);
  };
  mutate([](json& d) { d["colour"] = "red"; });
  mutate([](json& d) { d["l0"] = -1; });
  mutate([](json& d) { d["units"] = "ft"; });
  mutate([](json& d) { d["material"]["poisson"] = 0.5; });
  mutate([](json& d) { d["bodies"] = json::array(); });
  mutate([](json& d) { d["bodies"][0]["role"] = "maybe"; });
  mutate([](json& d) { d["bodies"][0]["sphere"] = {{"center", {0, 0, 0}}, {"radius", 1}}; });
  mutate([](json& d) { d["bodies"][0].erase("box"); });
  mutate([](json& d) { d["supports"][0]["fix"] = {"w"}; });
  mutate([](json& d) { d["load_cases"][0]["loads"][0]["force"] = {0, 1}; });
  mutate([](json& d) { d["load_cases"][0]["weight"] = 0; });
  for (const json& d : bad) {
    INFO(d.dump());
    REQUIRE(hmps::test::schema_violation(schema(), schema(), d) != "");
    REQUIRE_FALSE(loader_accepts(d, dir));
  }
}

TEST_CASE("what only the loader can check is named in the schema, and integers agree", "[schema]") {
  const fs::path dir = std::string(HMPS_CASES_DIR) + "/domains";
  const json base = hmps::io::read_json_file((dir / "bridge.json").string());
  // a number with a zero fractional part is an integer for both (JSON Schema 2020-12)
  json d = base;
  d["form_finding"]["max_iterations"] = 5.0;
  REQUIRE(hmps::test::schema_violation(schema(), schema(), d) == "");
  REQUIRE(loader_accepts(d, dir));
  d["form_finding"]["max_iterations"] = 5.5;
  REQUIRE(hmps::test::schema_violation(schema(), schema(), d) != "");
  REQUIRE_FALSE(loader_accepts(d, dir));
  // rules across members, which JSON Schema cannot state: the loader rejects them and the
  // schema's description of the member says so
  struct Rule {
    std::function<void(json&)> edit;
    std::string schema_pointer;  // the member whose description names the rule
  };
  const std::vector<Rule> rules = {
      {[](json& j) { j["form_finding"]["filter_radius"] = 0.5 * j["l0"].get<double>(); },
       "/properties/form_finding/properties/filter_radius"},
      {[](json& j) { std::swap(j["bodies"][0]["box"]["min"], j["bodies"][0]["box"]["max"]); },
       "/properties/bodies/items/properties/box"},
  };
  for (const Rule& r : rules) {
    json bad = base;
    r.edit(bad);
    INFO(bad.dump());
    REQUIRE(hmps::test::schema_violation(schema(), schema(), bad) == "");
    REQUIRE_FALSE(loader_accepts(bad, dir));
    const std::string text =
        schema().at(json::json_pointer(r.schema_pointer)).at("description").get<std::string>();
    REQUIRE(text.find("checked by the loader") != std::string::npos);
  }
}
