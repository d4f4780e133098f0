// Every class of bad analysis input is rejected with the JSON path of the problem.
#include <catch2/catch.hpp>
#include <string>

#include "analysis/analysis.hpp"

using namespace hmps::solver;
using namespace hmps::analysis;
using namespace hmps::io;
using nlohmann::json;

namespace {

json base() { return read_json_file(HMPS_TEST_DATA "/small_cantilever.json"); }

// the InputError of parsing, building and preparing `doc`, or "" when it is accepted
std::string error_of(const json& doc) {
  try {
    prepare_case(parse_case(doc, "test.json"));
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

}  // namespace

TEST_CASE("the base input is valid", "[input]") { REQUIRE(error_of(base()) == ""); }

TEST_CASE("malformed JSON names the byte", "[input]") {
  REQUIRE_THROWS_WITH(read_json_file(HMPS_TEST_DATA "/malformed.json"),
                      Catch::Contains("malformed JSON") && Catch::Contains("byte"));
}

TEST_CASE("unknown keys are rejected with their path", "[input]") {
  json d = base();
  d["materiel"] = 1;
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/materiel: unknown key"));
  d = base();
  d["solver"]["tolerence"] = 1e-6;
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/solver/tolerence: unknown key"));
}

TEST_CASE("wrong types are rejected", "[input]") {
  json d = base();
  d["lattice"]["l0"] = "0.004";
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/lattice/l0: expected a number"));
  d = base();
  d["loads"][0]["force"] = {0, 1};
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/loads/0/force: expected 3 numbers"));
  d = base();
  d["constraints"][0]["fix"] = {"x", "w"};
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/constraints/0/fix/1: unknown component"));
  d = base();
  d["solver"]["strategy"] = "implicit";
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/solver/strategy: unknown value"));
}

TEST_CASE("missing required fields are named", "[input]") {
  json d = base();
  d["material"].erase("E");
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/material/E: missing required number"));
  d = base();
  d.erase("lattice");
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/lattice: missing"));
}

TEST_CASE("impossible materials are rejected", "[input]") {
  json d = base();
  d["material"]["E"] = 0;
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/material/E: must be > 0"));
  d = base();
  d["material"]["poisson"] = 0.5;
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/material/poisson: must lie in (-1, 0.5)"));
  d["material"]["poisson"] = -1.0;
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/material/poisson"));
  d = base();
  d["material"]["density"] = -7850;
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/material/density: must be > 0"));
}

TEST_CASE("bad lattices are rejected", "[input]") {
  json d = base();
  d["lattice"]["l0"] = 0;
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/lattice/l0: must be > 0"));
  d = base();
  d["lattice"]["boxes"][0]["max"] = {-0.015, 0.001, 0.001};  // thinner than one cell
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/lattice/boxes: the boxes contain no particle"));
}

TEST_CASE("regions that select no particle are errors", "[input]") {
  json d = base();
  d["loads"][0]["region"]["box"]["min"] = {1, 1, 1};
  d["loads"][0]["region"]["box"]["max"] = {2, 2, 2};
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/loads/0/region: selects no particle"));
  d = base();
  d["constraints"][0]["region"] = {{"point", {5, 5, 5}}};
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/constraints/0/region: selects no particle"));
}

TEST_CASE("missing or insufficient supports are errors", "[input]") {
  json d = base();
  d.erase("constraints");
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/constraints: no particle is constrained"));
  d = base();
  d["constraints"][0]["fix"] = {"x"};  // y, z and rotation about x stay free
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/constraints: the constraints leave a rigid-body"));
}

TEST_CASE("a time step above the stability limit is refused", "[input]") {
  json d = base();
  d["solver"]["alpha"] = 1.5;
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/solver/alpha: alpha = 1.5 exceeds the stability"));
  d["solver"]["alpha"] = 0.5;
  REQUIRE(error_of(d) == "");
}

TEST_CASE("a static analysis without a strategy is solved by Newton", "[input]") {
  json d = base();
  d["solver"].erase("strategy");
  REQUIRE(parse_case(d, "test.json").solver.strategy == Strategy::newton);
}

TEST_CASE("the multigrid cycle is chosen per case, automatic by default", "[input]") {
  json d = base();
  REQUIRE(parse_case(d, "test.json").solver.multigrid_cycle == MultigridCycle::automatic);
  d["solver"]["multigrid_cycle"] = "w";
  REQUIRE(parse_case(d, "test.json").solver.multigrid_cycle == MultigridCycle::w);
  d["solver"]["multigrid_cycle"] = "v";
  REQUIRE(parse_case(d, "test.json").solver.multigrid_cycle == MultigridCycle::v);
  d["solver"]["multigrid_cycle"] = "f";
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/solver/multigrid_cycle: unknown value"));
}

TEST_CASE("the quadratic fit is chosen per case, with its own default penalty", "[input]") {
  json d = base();
  d["lattice"].erase("stabilisation");
  d["lattice"]["fit"] = "quadratic";
  const PreparedCase pc = prepare_case(parse_case(d, "test.json"));
  REQUIRE(pc.cm.model.quadratic());
  REQUIRE(pc.cm.model.stabilisation == kQuadraticStabilisation);
  d["lattice"]["stabilisation"] = 7;  // a given c is kept
  REQUIRE(prepare_case(parse_case(d, "test.json")).cm.model.stabilisation == 7);
  d["lattice"]["fit"] = "cubic";
  REQUIRE_THAT(error_of(d), Catch::StartsWith("/lattice/fit"));
  d["lattice"].erase("fit");
  REQUIRE_FALSE(prepare_case(parse_case(d, "test.json")).cm.model.quadratic());
}
