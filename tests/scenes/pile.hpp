#pragma once
// Shared test scenes. The pile: spheres thrown down onto a floor past a ledge (a rectangle
// wall that a test may remove mid-run), dense enough for thousands of touching contacts in a
// few thousand steps: the scene of the determinism tests (tests/determinism) and of the
// checkpoint tests (tests/io/test_archive.cpp), each with its own count, seed and options.
#include <fmt/format.h>

#include <optional>
#include <string>

namespace talus::scenes {

struct Pile {
  int count = 3000;
  int seed = 99;
  double region_top_m = 0.35;  ///< the insertion box's top
  double radius_min_m = 0.004, radius_max_m = 0.009;
  std::optional<double> rolling_friction;   ///< the rock pair's, when given
  std::optional<double> ledge_removed_at_s;  ///< the ledge's remove_at_s, when given
};

inline std::string pile_toml(const Pile& p) {
  return fmt::format(R"(
[time]
dt_s = 1e-5
end_time_s = 0.03
[domain]
min_m = [-0.3, -0.3, -0.05]
max_m = [0.3, 0.3, 0.6]
[materials.rock]
youngs_modulus_pa = 5e7
poisson_ratio = 0.32
density_kgpm3 = 2700
[[pairs]]
materials = ["rock", "rock"]
restitution = 0.26
friction = 0.466
{}[[walls]]
type = "plane"
material = "rock"
point_m = [0, 0, 0]
normal = [0, 0, 1]
[[walls]]
type = "rectangle"
material = "rock"
origin_m = [-0.1, -0.1, 0.05]
edge1_m = [0.2, 0, 0.02]
edge2_m = [0, 0.2, 0]
{}[[insert]]
material = "rock"
region_min_m = [-0.15, -0.15, 0.005]
region_max_m = [0.15, 0.15, {}]
count = {}
radius_min_m = {}
radius_max_m = {}
velocity_mps = [0.0, 0.0, -1.5]
seed = {}
)",
                     p.rolling_friction ? fmt::format("rolling_friction = {}\n", *p.rolling_friction) : "",
                     p.ledge_removed_at_s ? fmt::format("remove_at_s = {}\n", *p.ledge_removed_at_s) : "",
                     p.region_top_m, p.count, p.radius_min_m, p.radius_max_m, p.seed);
}

}  // namespace talus::scenes
