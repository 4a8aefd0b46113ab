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
#include "scenes/pile.hpp"

using namespace talus;

namespace {

// The pile (tests/scenes/pile.hpp) with the law and the tangential form under test, the ledge
// removed at 0.008 s; 80 clumps of two classes or 450 spheres.
std::string pile(const std::string& law, const std::string& friction, bool clumps,
                 const std::string& tangential = "coulomb") {
  scenes::Pile p{.count = clumps ? 80 : 450, .seed = clumps ? 5 : 99, .region_top_m = 0.05, .region_half_m = 0.1,
                 .radius_min_m = 0.003, .radius_max_m = 0.007, .ledge_removed_at_s = 0.008,
                 .physics = fmt::format("contact_model = \"{}\"\ntangential = \"{}\"\n", law, tangential),
                 .friction = friction};
  if (clumps) p.clump_class_sizes_m = "[0.014, 0.018]";
  return scenes::pile_toml(p);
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
