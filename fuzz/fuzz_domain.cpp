// Fuzz target: the design-domain JSON (`hmps voxelize`, `hmps formfind`) up to the particle set:
// parsing, validation, the form-finding settings, voxelisation (OpenVDB), supports and loads.
#include "formfinding/settings.hpp"
#include "fuzz_input.hpp"
#include "geometry/voxelize.hpp"
#include "io/domain_format.hpp"
#include "io/json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hmps;
  const auto file = fuzz::input_file(data, size, "domain.json");
  try {
    const io::Domain d = io::load_domain(file);
    formfinding::read_settings(d);
    geometry::voxelize(d, nullptr, 2e4);
  } catch (const io::InputError&) {
  }
  return 0;
}
