// Fuzz target: STL files (ASCII and binary) as a body of a domain: reading, welding, shells,
// orientation and the self-intersection test (CGAL).
#include <stdexcept>

#include "fuzz_input.hpp"
#include "geometry/stl.hpp"
#include "geometry/surface.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  using namespace hmps;
  const auto file = fuzz::input_file(data, size, "input.stl");
  try {
    const geometry::TriangleMesh m = geometry::read_stl(file.string());
    if (m.triangles.size() > 20000) return 0;  // keeps each input fast
    for (const geometry::Shell& s : geometry::prepare_solid(m)) geometry::self_intersects(s.mesh);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
