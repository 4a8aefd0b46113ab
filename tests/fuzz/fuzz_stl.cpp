// Fuzz target: the STL reader (binary and ASCII) and the mesh checks after it.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "geometry/mesh.hpp"
#include "io/stl.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const talus::TriangleMesh m = talus::parse_stl(std::string(reinterpret_cast<const char*>(data), size), "fuzz.stl");
    (void)talus::mesh_problems(m);
  } catch (const talus::InputError&) {
  }
  return 0;
}
