// Fuzz target: the particle VTU that `hmps picture` and `hmps mesh` read.
#include <stdexcept>

#include "fuzz_input.hpp"
#include "io/output.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hmps;
  const auto file = fuzz::input_file(data, size, "input.vtu");
  try {
    io::read_vtu_points(file, "von_mises");
    io::read_vtu_points(file, "role");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
