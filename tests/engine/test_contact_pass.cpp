// The contact pass's fast form (blocks of 64 contacts in one vectorised loop) against its
// reference (one contact at a time) inside whole runs: every law that has a block form, with
// pairs, a plane, a rectangle and a wall removed mid-run, free spheres and clumps, must reach
// the same state hash. contact/test_contact_block.cpp compares single blocks; this checks the
// pass around them (gathering, slots, the order of the sums).
#include <gtest/gtest.h>
#include <omp.h>

#include <string>

#include "contact/contact_block.hpp"
#include "scenario/build.hpp"
#include "scenario/load.hpp"

using namespace talus;

namespace {

std::string pile(const std::string& law, const std::string& friction, bool clumps,
                 const std::string& tangential = "coulomb") {
  std::string s = R"(
[time]
dt_s = 1e-5
end_time_s = 0.03
[domain]
min_m = [-0.3, -0.3, -0.05]
max_m = [0.3, 0.3, 0.6]
[physics]
contact_model = ")" + law + R"("
tangential = ")" + tangential + R"("
[materials.rock]
youngs_modulus_pa = 5e7
poisson_ratio = 0.32
density_kgpm3 = 2700
[[pairs]]
materials = ["rock", "rock"]
restitution = 0.26
friction = )" + friction + R"(
[[walls]]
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
remove_at_s = 0.008
)";
  if (clumps)
    s += R"(
[clumps.rock]
axis_ratios = [1.0, 0.75, 0.55]
sphere_count = 6
[[insert]]
material = "rock"
clump = "rock"
region_min_m = [-0.1, -0.1, 0.005]
region_max_m = [0.1, 0.1, 0.05]
count = 80
class_sizes_m = [0.014, 0.018]
velocity_mps = [0.0, 0.0, -1.5]
seed = 5
)";
  else
    s += R"(
[[insert]]
material = "rock"
region_min_m = [-0.1, -0.1, 0.005]
region_max_m = [0.1, 0.1, 0.05]
count = 450
radius_min_m = 0.003
radius_max_m = 0.007
velocity_mps = [0.0, 0.0, -1.5]
seed = 99
)";
  return s;
}

std::uint64_t run(const std::string& text, bool blocks, int threads) {
  omp_set_num_threads(threads);
  Scenario s = load_scenario_string(text, "pile.toml");
  BuiltRun b = build_simulation(s);
  b.sim->execution().block_contacts = blocks;
  for (std::uint64_t n : {1u, 2999u, 1000u}) b.sim->step(n);
  EXPECT_GT(b.sim->touching_contacts(), 10u);
  EXPECT_FALSE(b.sim->walls()[1].active);
  return b.sim->state_hash();
}

TEST(ContactPass, BlocksGiveTheOneAtATimeBits) {
  if (!block_kernel_pays()) GTEST_SKIP() << "this CPU has no AVX-512: the contact pass never takes blocks here";
  for (const char* law : {"hertz_mindlin", "linear"})
    for (const char* form : {"liggghts", "coulomb"})
      for (bool clumps : {false, true}) {
        const std::string t = pile(law, "0.466", clumps, form);
        const std::uint64_t reference = run(t, false, 2);
        EXPECT_EQ(run(t, true, 2), reference) << law << " " << form << (clumps ? " clumps" : " spheres");
        EXPECT_EQ(run(t, true, 1), reference) << law << " " << form << (clumps ? " clumps" : " spheres");
        // The contacts matter: another friction moves the pile.
        EXPECT_NE(run(pile(law, "0.3", clumps, form), true, 2), reference) << law << " " << form;
      }
}

}  // namespace
