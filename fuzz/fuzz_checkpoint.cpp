// Fuzz target: the form-finding checkpoint that `hmps formfind --resume` reads.
#include "formfinding/checkpoint.hpp"
#include "fuzz_input.hpp"
#include "io/json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hmps;
  const auto file = fuzz::input_file(data, size, "checkpoint.bin");
  try {
    formfinding::load_checkpoint(file);
  } catch (const io::InputError&) {
  }
  return 0;
}
