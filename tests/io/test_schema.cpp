// The published JSON Schema and the loader agree on every bundled domain and on bad inputs.
#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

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
    hmps::io::load_domain(f);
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
