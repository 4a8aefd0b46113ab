// One run over many ranks against the same run in one process: run under mpirun with any
// number of ranks (tests/CMakeLists.txt runs 1, 2 and 3), every rank also runs the one-process
// reference, and the state hashes must be equal: the decomposition changes no bit.
#include <gtest/gtest.h>
#include <omp.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <set>
#include <string>

#include "core/comm.hpp"
#include "core/error.hpp"
#include "engine/decomposition.hpp"
#include "io/archive.hpp"
#include "scenario/build.hpp"
#include "scenario/load.hpp"
#include "scenes/pile.hpp"

using namespace talus;

namespace {

struct Outcome {
  std::uint64_t hash = 0;
  std::uint64_t builds = 0;
  std::size_t touching = 0;
};

// The run `steps` steps from `toml`, on this process alone or over every rank.
Outcome run(const std::string& toml, std::uint64_t steps, bool ranks) {
  Scenario s = load_scenario_string(toml, "scene.toml");
  BuiltRun b = build_simulation(s);
  if (ranks) b.sim->decompose(Comm::world());
  b.sim->step(steps);
  Outcome o;
  o.hash = b.sim->state_hash();
  o.builds = b.sim->neighbors().builds;
  o.touching = b.sim->touching_contacts();
  if (ranks) {
    const Decomposition& dd = *b.sim->decomposition();
    EXPECT_EQ(dd.builds, o.builds);
    if (Comm::world().size() > 1) EXPECT_GT(dd.max_ghosts, 0u) << "ranks that share no ghosts test nothing";
  }
  return o;
}

void expect_same_bits(const std::string& toml, std::uint64_t steps) {
  const Outcome one = run(toml, steps, false);
  const Outcome many = run(toml, steps, true);
  EXPECT_GT(one.builds, 3u);
  EXPECT_GT(one.touching, 50u);
  EXPECT_EQ(one.hash, many.hash) << "ranks: " << Comm::world().size();
}

}  // namespace

TEST(Ranks, SpherePileSameBitsAsOneProcess) {
  expect_same_bits(scenes::pile_toml({.count = 1500, .seed = 7, .region_top_m = 0.1}), 4000);
}

TEST(Ranks, RollingSpringsSameBitsAsOneProcess) {
  expect_same_bits(scenes::pile_toml({.count = 1000, .seed = 8, .region_top_m = 0.08, .rolling_friction = 0.1,
                                      .rolling_damping = 0.3, .physics = "contact_model = \"hertz_mindlin\"\nrolling_model = \"epsd\"\n"}),
                   3500);
}

TEST(Ranks, ClumpPileSameBitsAsOneProcess) {
  const std::string toml = scenes::pile_toml({.count = 400, .seed = 9, .region_top_m = 0.1,
                                              .clump_class_sizes_m = std::string("[0.014, 0.02]")});
  expect_same_bits(toml, 3500);
  // Clumps straddle the ranks' boundaries (a body's spheres on both sides of one): their
  // spheres' forces reach the body's rank through the ghosts' pairs.
  Scenario s = load_scenario_string(toml, "scene.toml");
  BuiltRun b = build_simulation(s);
  b.sim->decompose(Comm::world());
  std::uint64_t straddling = 0;
  for (int k = 0; k < 35; ++k) {
    b.sim->step(100);
    const Decomposition& dd = *b.sim->decomposition();
    const Particles& p = b.sim->particles();
    const Bodies& bodies = b.sim->bodies();
    for (std::size_t c = 0; c < bodies.size(); ++c) {
      std::set<std::int64_t> sides;
      for (std::uint32_t q = bodies.sphere_begin[c]; q < bodies.sphere_begin[c + 1]; ++q) {
        const double x = p.x[bodies.sphere_index[q]][dd.axis];
        std::int64_t side = 0;
        for (std::size_t r = 1; r + 1 < dd.split.size(); ++r) side += x >= dd.origin_m + static_cast<double>(dd.split[r]) * dd.cell_m;
        sides.insert(side);
      }
      straddling += sides.size() > 1;
    }
  }
  straddling = Comm::world().sum(straddling);
  if (Comm::world().size() > 1) EXPECT_GT(straddling, 10u);
}

// One sphere flies back and forth between two walls across the boundary of two ranks (two
// resting heaps, one each side, place the boundary between them), with no gravity and no
// loss at the walls: it changes rank at many builds.
TEST(Ranks, SphereCrossingRanksManyTimes) {
  const std::string toml = R"(
[time]
dt_s = 1e-5
end_time_s = 1.0
[physics]
gravity_mps2 = [0.0, 0.0, 0.0]
[domain]
min_m = [-1.0, -1.0, -1.0]
max_m = [1.0, 1.0, 1.0]
[materials.rock]
youngs_modulus_pa = 5.0e7
poisson_ratio = 0.3
density_kgpm3 = 2700.0
[[pairs]]
materials = ["rock", "rock"]
restitution = 0.99
friction = 0.0
[[walls]]
type = "plane"
material = "rock"
point_m = [-0.25, 0.0, 0.0]
normal = [1.0, 0.0, 0.0]
[[walls]]
type = "plane"
material = "rock"
point_m = [0.25, 0.0, 0.0]
normal = [-1.0, 0.0, 0.0]
[[insert]]
material = "rock"
region_min_m = [-0.2, -0.05, 0.1]
region_max_m = [-0.1, 0.05, 0.2]
count = 300
radius_min_m = 0.005
radius_max_m = 0.005
seed = 1
[[insert]]
material = "rock"
region_min_m = [0.1, -0.05, 0.1]
region_max_m = [0.2, 0.05, 0.2]
count = 300
radius_min_m = 0.005
radius_max_m = 0.005
seed = 2
[[insert]]
material = "rock"
region_min_m = [-0.01, -0.01, -0.01]
region_max_m = [0.01, 0.01, 0.01]
count = 1
radius_min_m = 0.006
radius_max_m = 0.006
velocity_mps = [8.0, 0.0, 0.0]
seed = 3
)";
  const Outcome one = run(toml, 60000, false);
  Scenario s = load_scenario_string(toml, "scene.toml");
  BuiltRun b = build_simulation(s);
  const Comm world = Comm::world();
  b.sim->decompose(world);
  const std::uint32_t flyer = 600;  // the third insert's sphere
  int owner = -1, changes = 0;
  for (int k = 0; k < 600; ++k) {
    b.sim->step(100);
    const Particles& p = b.sim->particles();
    std::uint64_t here = 0;
    for (std::size_t i = 0; i < p.size(); ++i) here += p.tag[i] == flyer && p.body[i] != kGhostSphere;
    std::int64_t who = here ? world.rank() : -1;
    world.max(&who, 1);
    if (owner >= 0 && who != owner) ++changes;
    owner = static_cast<int>(who);
  }
  EXPECT_EQ(one.hash, b.sim->state_hash());
  if (world.size() > 1) EXPECT_GE(changes, 8) << "the sphere did not cross between ranks";
}

// Split mid-run: a run of one process for `first` steps, then over the ranks (its contact
// lists and springs handed over, no rebuild), to `steps`.
TEST(Ranks, SplitMidRunSameBitsAsOneProcess) {
  const std::string toml = scenes::pile_toml({.count = 1200, .seed = 11, .region_top_m = 0.1, .rolling_friction = 0.05});
  const Outcome one = run(toml, 3000, false);
  Scenario s = load_scenario_string(toml, "scene.toml");
  BuiltRun b = build_simulation(s);
  b.sim->step(1700);
  ASSERT_GT(b.sim->touching_contacts(), 50u);
  b.sim->decompose(Comm::world());
  b.sim->step(1300);
  EXPECT_EQ(one.hash, b.sim->state_hash());
}

// A checkpoint written by some ranks resumes on any number: here written by the first two
// (or the one) and resumed in one process and over every rank, each to the uninterrupted
// run's bits.
TEST(Ranks, CheckpointResumesOnOtherRankCounts) {
  for (const bool clumps : {false, true}) {
    const std::string toml =
        clumps ? scenes::pile_toml({.count = 300, .seed = 12, .region_top_m = 0.1, .clump_class_sizes_m = std::string("[0.014, 0.02]")})
               : scenes::pile_toml({.count = 1200, .seed = 12, .region_top_m = 0.1});
    const std::uint64_t first = 1500, total = 3000;
    const Outcome one = run(toml, total, false);
    const Comm world = Comm::world();
    const bool writer = world.rank() < 2;
    const Comm writers = world.split(writer ? 0 : 1);
    std::string bytes;
    if (writer) {
      Scenario s = load_scenario_string(toml, "scene.toml");
      BuiltRun b = build_simulation(s);
      b.sim->decompose(writers);
      b.sim->step(first);
      ArchiveOut ar;
      b.sim->save_state(ar);
      bytes = ar.data();
      if (writers.rank() != 0) EXPECT_TRUE(bytes.empty());
    }
    bytes = world.broadcast(bytes);
    ASSERT_FALSE(bytes.empty());
    for (const bool ranks : {false, true}) {
      Scenario s = load_scenario_string(toml, "scene.toml");
      BuiltRun b = build_simulation(s);
      ArchiveIn in(bytes, "checkpoint");
      b.sim->load_state(in);
      if (ranks) b.sim->decompose(world);
      b.sim->step(total - first);
      EXPECT_EQ(one.hash, b.sim->state_hash()) << (clumps ? "clumps, " : "spheres, ")
                                                << (ranks ? "resumed on every rank" : "resumed in one process");
    }
  }
}

// A run that stops: one particle given a non-finite velocity, or thrown into its neighbours
// beyond the overlap limit, on whichever rank owns it. Every rank stops with the message one
// process gives (the same step, particles and numbers).
std::string fault_after_kick(const std::string& toml, bool ranks, Vec3 v) {
  Scenario s = load_scenario_string(toml, "scene.toml");
  BuiltRun b = build_simulation(s);
  if (ranks) b.sim->decompose(Comm::world());
  b.sim->step(400);
  Particles& p = b.sim->particles();
  for (std::size_t k = 0; k < p.size(); ++k)
    if (p.tag[k] == 17 && p.body[k] != kGhostSphere) p.v[k] = v;
  try {
    b.sim->step(3000);
  } catch (const PhysicsFault& f) {
    return f.what();
  }
  return "";
}

TEST(Ranks, FaultOnOneRankStopsAllWithOneProcessMessage) {
  const std::string toml = scenes::pile_toml({.count = 1000, .seed = 13, .region_top_m = 0.08});
  for (const Vec3 v : {Vec3{std::nan(""), 0.0, 0.0}, Vec3{0.0, 0.0, -400.0}}) {
    const std::string one = fault_after_kick(toml, false, v), many = fault_after_kick(toml, true, v);
    ASSERT_FALSE(one.empty()) << "the kick did not stop the run";
    EXPECT_NE(one.find(std::isnan(v.x) ? "non-finite" : "exceeds the limit"), std::string::npos) << one;
    EXPECT_EQ(one, many) << "ranks: " << Comm::world().size();
  }
}

int main(int argc, char** argv) {
  MpiSession mpi;
  ::testing::InitGoogleTest(&argc, argv);
  // One thread per rank unless the test names more (ranks_2x2): the threads change no bit either.
  const char* threads = std::getenv("TALUS_RANK_TEST_THREADS");
  omp_set_num_threads(threads ? std::max(1, std::atoi(threads)) : 1);
  // Only rank 0 prints; every rank runs every test (they are collective).
  if (Comm::world().rank() != 0) {
    auto& listeners = ::testing::UnitTest::GetInstance()->listeners();
    delete listeners.Release(listeners.default_result_printer());
  }
  return RUN_ALL_TESTS();
}
