#pragma once
// Shared test scenes. The rock floor: the paper's rock (E = 5e7 Pa, ν = 0.32, 2700 kg/m³, the
// rock-rock pair's restitution 0.26 and friction 0.466) above a horizontal plane at z = 0, in a
// box; the preamble of the scenes that add their own particles (pile.hpp, the clump insertion
// and the scenario error tests).
#include <fmt/format.h>

#include <string>

namespace talus::scenes {

struct RockFloor {
  std::string end_time_s = "0.03";
  std::string domain_min_m = "[-0.3, -0.3, -0.05]", domain_max_m = "[0.3, 0.3, 0.6]";
  std::string physics;             ///< the [physics] table's lines, when given
  std::string friction = "0.466";  ///< the rock pair's
  std::string pair_extra;          ///< more lines of the rock pair, when given
};

inline std::string rock_floor_toml(const RockFloor& r) {
  return fmt::format(R"([time]
dt_s = 1e-5
end_time_s = {}
[domain]
min_m = {}
max_m = {}
{}[materials.rock]
youngs_modulus_pa = 5e7
poisson_ratio = 0.32
density_kgpm3 = 2700
[[pairs]]
materials = ["rock", "rock"]
restitution = 0.26
friction = {}
{}[[walls]]
type = "plane"
material = "rock"
point_m = [0, 0, 0]
normal = [0, 0, 1]
)",
                     r.end_time_s, r.domain_min_m, r.domain_max_m, r.physics.empty() ? "" : "[physics]\n" + r.physics,
                     r.friction, r.pair_extra);
}

}  // namespace talus::scenes
