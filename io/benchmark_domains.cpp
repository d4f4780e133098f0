#include "benchmark_domains.hpp"

#include <string>

namespace hmps::io {

nlohmann::json cantilever_domain(int nx, const nlohmann::json& form_finding) {
  const double l0 = 2.0 / nx;
  return {{"name", "cantilever_" + std::to_string(nx)},
          {"units", "m"},
          {"l0", l0},
          {"material", {{"E", 210e9}, {"poisson", 0.3}, {"density", 7850}}},
          {"bodies", {{{"name", "domain"}, {"box", {{"min", {0, 0, 0}}, {"max", {2, 1, 1}}}}}}},
          {"supports",
           {{{"name", "wall"},
             {"region", {{"box", {{"min", {0, 0, 0}}, {"max", {l0, 1, 1}}}}}},
             {"fix", {"x", "y", "z"}}}}},
          {"load_cases",
           {{{"name", "edge"},
             {"loads",
              {{{"region", {{"box", {{"min", {2 - l0, 0, 0}}, {"max", {2, 1, l0}}}}}},
                {"force", {0, 0, -1e6}}}}}}}},
          {"form_finding", form_finding}};
}

}  // namespace hmps::io
