// Clump insertion from a scenario: the target mass to within one clump, no overlaps, every
// sphere inside the region, classes in their fractions, the resolved scenario records defaults.
#include <gtest/gtest.h>

#include <numbers>

#include "scenario/build.hpp"
#include "scenario/load.hpp"
#include "scenes/rock_floor.hpp"

using namespace talus;

namespace {

const std::string kClumps = scenes::rock_floor_toml({.end_time_s = "0.01"}) + R"([clumps.rock]
sphere_count = 6
[[insert]]
material = "rock"
clump = "rock"
region_min_m = [-0.2, -0.2, 0.0]
region_max_m = [0.2, 0.2, 0.3]
mass_kg = 6.0
seed = 5
)";

TEST(ClumpInsert, ReachesTargetMassWithoutOverlaps) {
  Scenario s = load_scenario_string(kClumps, "c.toml");
  BuiltRun b = build_simulation(s);
  const Simulation& sim = *b.sim;
  const Bodies& bd = sim.bodies();
  const Particles& p = sim.particles();
  ASSERT_GT(bd.size(), 50u);
  EXPECT_EQ(p.size(), 6 * bd.size());
  double max_mass = 0;
  for (double m : bd.mass) max_mass = std::max(max_mass, m);
  EXPECT_GE(sim.total_mass_kg(), 6.0);
  EXPECT_LT(sim.total_mass_kg(), 6.0 + max_mass);  // within one particle
  // Defaults (the paper's grading) are echoed.
  EXPECT_TRUE(s.resolved.at_path("insert[0].class_sizes_m").is_array());
  EXPECT_EQ(b.classes.size(), 5u);
  // The paper's rule: mass = ellipsoid volume × density; class 0 has 2b = 19 mm.
  const double a = 0.019 / 1.5;  // semi-major axis for b = 0.75 a = 9.5 mm
  EXPECT_NEAR(b.classes[0].mass_kg, 2700 * 4.0 / 3.0 * std::numbers::pi * a * 0.75 * a * 0.55 * a, 1e-12);
  std::vector<int> per_class(5, 0);
  for (auto c : bd.shape) ++per_class[c];
  // Equal mass fractions: the number of small clumps exceeds that of large ones.
  EXPECT_GT(per_class[0], per_class[4]);
  // No two spheres of different clumps overlap; every sphere inside the region; spheres of a
  // clump sit where the body puts them.
  for (std::size_t i = 0; i < p.size(); ++i) {
    EXPECT_GE(p.x[i].z - p.radius[i], -1e-12);
    EXPECT_LE(std::fabs(p.x[i].x) + p.radius[i], 0.2 + 1e-9);
    for (std::size_t j = i + 1; j < p.size(); ++j) {
      if (p.body[i] == p.body[j]) continue;
      const double d = norm(p.x[i] - p.x[j]);
      ASSERT_GE(d, p.radius[i] + p.radius[j]) << i << " " << j;
    }
    const std::uint32_t k = p.body[i];
    EXPECT_NEAR(norm(p.x[i] - (bd.x[k] + rotate(bd.q[k], p.offset[i]))), 0.0, 1e-12);
  }
  // Orientations are random: the body x axes point every which way.
  Vec3 mean{};
  for (const Quat& q : bd.q) mean += rotate(q, {1, 0, 0});
  EXPECT_LT(norm(mean) / static_cast<double>(bd.size()), 0.2);
}

TEST(ClumpInsert, UnionMassRuleAndClassMasses) {
  std::string t = kClumps;
  t.replace(t.find("sphere_count = 6"), 16, "sphere_count = 6\nmass_rule = \"union\"");
  t.replace(t.find("mass_kg = 6.0"), 13, "mass_kg = 2.0\nclass_masses_kg = [0.01, 0.05]\nfraction_basis = \"number\"");
  Scenario s = load_scenario_string(t, "c.toml");
  BuiltRun b = build_simulation(s);
  ASSERT_EQ(b.classes.size(), 2u);
  EXPECT_NEAR(b.classes[1].mass_kg, 0.05, 1e-12);
  int big = 0;
  for (auto c : b.sim->bodies().shape) big += c == 1;
  const double n = static_cast<double>(b.sim->bodies().size());
  EXPECT_NEAR(big / n, 0.5, 4.0 / std::sqrt(n));  // by number
}

}  // namespace
