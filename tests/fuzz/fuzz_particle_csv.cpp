// Fuzz target: the particle CSV reader (particles.csv).
#include <cstddef>
#include <cstdint>
#include <sstream>
#include <string>

#include "core/error.hpp"
#include "io/particle_csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    std::istringstream in(std::string(reinterpret_cast<const char*>(data), size));
    (void)talus::parse_particle_csv(in, "fuzz.csv");
  } catch (const talus::InputError&) {
  }
  return 0;
}
