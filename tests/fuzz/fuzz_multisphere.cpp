// Fuzz target: the LIGGGHTS multisphere template reader and the template built from it.
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "particles/clump_template.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    auto spheres = talus::parse_multisphere(in, "fuzz.multisphere");
    if (spheres.size() <= 64) (void)talus::make_clump_template("fuzz", std::move(spheres));
  } catch (const talus::InputError&) {
  }
  return 0;
}
