// Fuzz target: the analysis-case JSON (`hmps analyze`, `hmps buckle`) up to the model that
// would be solved: parsing, validation, the lattice, constraints, loads and the time step.
#include "analysis/analysis.hpp"
#include "fuzz_input.hpp"
#include "io/case_format.hpp"
#include "io/json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hmps;
  const auto file = fuzz::input_file(data, size, "case.json");
  try {
    // a small particle limit keeps each input fast; the limit itself is what is checked
    analysis::prepare_case(io::load_case(file), 2e4);
  } catch (const io::InputError&) {
  }
  return 0;
}
