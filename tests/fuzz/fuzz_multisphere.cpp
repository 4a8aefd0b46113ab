// Fuzz target: the LIGGGHTS multisphere template reader.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "particles/clump_template.hpp"  // parse_multisphere

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    auto spheres = talus::parse_multisphere(in, "fuzz.multisphere");
    (void)spheres;  // the template's mass properties are computation, not reading (about 1 s per
                    // input under the sanitizers: an octree and 20,000 surface samples per sphere)
  } catch (const talus::InputError&) {
  }
  return 0;
}
