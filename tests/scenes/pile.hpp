#pragma once
// Shared test scenes. The pile: spheres or clumps thrown down onto the rock floor
// (rock_floor.hpp) past a ledge (a rectangle wall that a test may remove mid-run), dense enough
// for thousands of touching contacts in a few thousand steps: the scene of the determinism
// tests (tests/determinism), the checkpoint tests (tests/io/test_archive.cpp) and the contact
// pass's fast form against its reference (tests/engine/test_contact_pass.cpp), each with its own
// count, seed and options.
#include <fmt/format.h>

#include <optional>
#include <string>

#include "scenes/rock_floor.hpp"

namespace talus::scenes {

struct Pile {
  int count = 3000;
  int seed = 99;
  double region_top_m = 0.35;   ///< the insertion box's top
  double region_half_m = 0.15;  ///< its half-width in x and y
  double radius_min_m = 0.004, radius_max_m = 0.009;
  std::optional<double> rolling_friction;    ///< the rock pair's, when given
  std::optional<double> rolling_damping;     ///< the rock pair's η_r (epsd, epsd3), when given
  std::optional<double> ledge_removed_at_s;  ///< the ledge's remove_at_s, when given
  std::string physics;                       ///< the [physics] table's lines, when given
  std::string friction = "0.466";
  /// Clumps of 6 spheres (a 1 : 0.75 : 0.55 ellipsoid) in these size classes instead of spheres
  std::optional<std::string> clump_class_sizes_m;
};

inline std::string pile_toml(const Pile& p) {
  RockFloor floor{.physics = p.physics, .friction = p.friction};
  if (p.rolling_friction) floor.pair_extra = fmt::format("rolling_friction = {}\n", *p.rolling_friction);
  if (p.rolling_damping) floor.pair_extra += fmt::format("rolling_damping = {}\n", *p.rolling_damping);
  const std::string sizes =
      p.clump_class_sizes_m ? fmt::format("clump = \"rock\"\nclass_sizes_m = {}\n", *p.clump_class_sizes_m)
                            : fmt::format("radius_min_m = {}\nradius_max_m = {}\n", p.radius_min_m, p.radius_max_m);
  return rock_floor_toml(floor) + fmt::format(R"([[walls]]
type = "rectangle"
material = "rock"
origin_m = [-0.1, -0.1, 0.05]
edge1_m = [0.2, 0, 0.02]
edge2_m = [0, 0.2, 0]
{}{}[[insert]]
material = "rock"
region_min_m = [{}, {}, 0.005]
region_max_m = [{}, {}, {}]
count = {}
{}velocity_mps = [0.0, 0.0, -1.5]
seed = {}
)",
                     p.ledge_removed_at_s ? fmt::format("remove_at_s = {}\n", *p.ledge_removed_at_s) : "",
                     p.clump_class_sizes_m ? "[clumps.rock]\naxis_ratios = [1.0, 0.75, 0.55]\nsphere_count = 6\n" : "",
                     -p.region_half_m, -p.region_half_m, p.region_half_m, p.region_half_m, p.region_top_m, p.count,
                     sizes, p.seed);
}

}  // namespace talus::scenes
