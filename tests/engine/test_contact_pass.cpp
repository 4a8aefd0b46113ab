// The contact pass's fast form (blocks of 64 contacts in one vectorised loop) against its
// reference (one contact at a time) inside whole runs: every law that has a block form, with
// pairs, a plane, a rectangle and a wall removed mid-run, free spheres and clumps, must reach
// the same state hash. contact/test_contact_block.cpp compares single blocks; this checks the
// pass around them (gathering, slots, the order of the sums).
#include <gtest/gtest.h>
#include <omp.h>

#include <optional>
#include <string>

#include "contact/contact_block.hpp"
#include "scenario/build.hpp"
#include "scenario/load.hpp"
#include "scenes/pile.hpp"

using namespace talus;

namespace {

// The pile (tests/scenes/pile.hpp) with the law, the tangential form and the rolling model
// under test, the ledge removed at 0.008 s; 80 clumps of two classes or 450 spheres.
std::string pile(const std::string& law, const std::string& friction, bool clumps,
                 const std::string& tangential = "coulomb", const std::string& rolling = "cdt",
                 std::optional<double> rolling_friction = {}) {
  const bool dashpot = rolling == "epsd" || rolling == "epsd3";
  scenes::Pile p{.count = clumps ? 80 : 450, .seed = clumps ? 5 : 99, .region_top_m = 0.05, .region_half_m = 0.1,
                 .radius_min_m = 0.003, .radius_max_m = 0.007, .rolling_friction = rolling_friction,
                 .rolling_damping = dashpot && rolling_friction ? std::optional<double>(0.3) : std::nullopt,
                 .ledge_removed_at_s = 0.008,
                 .physics = fmt::format("contact_model = \"{}\"\ntangential = \"{}\"\nrolling_model = \"{}\"\n", law,
                                        tangential, rolling),
                 .friction = friction};
  if (clumps) p.clump_class_sizes_m = "[0.014, 0.018]";
  return scenes::pile_toml(p);
}

// The run's state hash; blocks: the fast form, taken here whether or not this CPU vectorises
// it (the baseline clone gives the same bits as the AVX-512 one: contact/test_contact_block.cpp
// checks whichever this CPU runs).
std::uint64_t run(const std::string& text, bool blocks, int threads) {
  omp_set_num_threads(threads);
  Scenario s = load_scenario_string(text, "pile.toml");
  BuiltRun b = build_simulation(s);
  b.sim->execution().block_contacts = blocks;
  b.sim->execution().block_contacts_unvectorised = blocks;
  for (std::uint64_t n : {1u, 2999u, 1000u}) b.sim->step(n);
  EXPECT_GT(b.sim->touching_contacts(), 10u);
  EXPECT_FALSE(b.sim->walls()[1].active);
  return b.sim->state_hash();
}

TEST(ContactPass, BlocksGiveTheOneAtATimeBits) {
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

// Every rolling model in blocks: its torque in the lanes, its spring gathered, scattered,
// cleared when a contact ends and carried over mesh-free walls and pairs alike.
TEST(ContactPass, RollingModelsInBlocksGiveTheOneAtATimeBits) {
  for (const char* rolling : {"cdt", "epsd", "epsd2", "epsd3"})
    for (const char* form : {"liggghts", "coulomb"})
      for (bool clumps : {false, true}) {
        const std::string t = pile("hertz_mindlin", "0.466", clumps, form, rolling, 0.3);
        const std::uint64_t reference = run(t, false, 2);
        EXPECT_EQ(run(t, true, 2), reference) << rolling << " " << form << (clumps ? " clumps" : " spheres");
        EXPECT_EQ(run(t, true, 1), reference) << rolling << " " << form << (clumps ? " clumps" : " spheres");
        // The rolling resistance matters: without it the pile moves otherwise.
        EXPECT_NE(run(pile("hertz_mindlin", "0.466", clumps, form, rolling, 0.0), true, 2), reference)
            << rolling << " " << form;
      }
}

// Mesh walls in blocks with a rolling spring: the peer's flume built from triangles
// (examples/04_flume_mesh), 3 kg of spheres dropped into its release box, the gate swinging
// open at 0.3 s and the spheres sliding out onto the slope, 0.4 s in all; the patch rule hands
// a triangle's springs on as spheres slide across edges.
TEST(ContactPass, RollingSpringsOnMeshesInBlocksGiveTheOneAtATimeBits) {
  for (const char* form : {"liggghts", "coulomb"}) {
    auto run_flume = [&](bool blocks, double mu_r) {
      Scenario s = load_scenario_file(TALUS_SOURCE_DIR "/examples/04_flume_mesh/scenario.toml",
                                      {"insert[0].mass_kg=3.0", "flume.gate_open_at_s=0.3",
                                       fmt::format("physics.tangential=\"{}\"", form), "physics.rolling_model=\"epsd\"",
                                       fmt::format("pairs[0].rolling_friction={}", mu_r),
                                       fmt::format("pairs[1].rolling_friction={}", mu_r), "pairs[0].rolling_damping=0.3",
                                       "pairs[1].rolling_damping=0.3"});
      BuiltRun b = build_simulation(s);
      b.sim->execution().block_contacts = blocks;
      b.sim->execution().block_contacts_unvectorised = blocks;
      b.sim->step(40000);
      EXPECT_GT(b.sim->touching_contacts(), 20u);
      return b.sim->state_hash();
    };
    const std::uint64_t reference = run_flume(false, 0.3);
    EXPECT_EQ(run_flume(true, 0.3), reference) << form;
    EXPECT_NE(run_flume(true, 0.0), reference) << form;
  }
}

}  // namespace
