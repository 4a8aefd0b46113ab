// A study's run folders made by another scenario or another talus are told apart from its own
// (study/results.hpp foreign_run): a restarted study must not take them as its results, nor
// loop on a checkpoint it cannot resume.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "io/archive.hpp"
#include "run/checkpoint.hpp"
#include "study/results.hpp"
#include "talus/version.hpp"

namespace talus {
namespace {
namespace fs = std::filesystem;

// The checksum the run's scenario has once built (a checkpoint records that one).
std::function<std::uint64_t()> built(std::uint64_t h) {
  return [h] { return h; };
}

struct RunFolder : ::testing::Test {
  fs::path dir = fs::temp_directory_path() / ("talus_foreign_" + std::to_string(getpid()));
  void SetUp() override { fs::create_directories(dir); }
  void TearDown() override { fs::remove_all(dir); }
  void summary(const std::string& end_reason, const std::string& hash_line) {
    std::ofstream(dir / "summary.json") << "{\n  \"talus_version\": \"" << kVersion << "\",\n" << hash_line
                                        << "  \"end_reason\": \"" << end_reason << "\"\n}\n";
  }
  void checkpoint(const std::string& version, std::uint64_t hash) {
    CheckpointMeta m{version, hash, "/nowhere/scenario.toml", {"insert[0].seed=3"}, 100, 0.001, 1.0};
    ArchiveOut ar;
    ar(m);
    write_checkpoint_file((dir / checkpoint_file_name(100)).string(), ar.data());
  }
};

TEST_F(RunFolder, EmptyOrOwnIsTheStudys) {
  EXPECT_FALSE(foreign_run(dir, 0xab, built(0xab)));
  summary("at_rest", "  \"scenario_hash\": \"00000000000000ab\",\n");
  EXPECT_FALSE(foreign_run(dir, 0xab, built(0xab)));
  // Written before summaries carried the checksum: taken as it is.
  summary("at_rest", "");
  EXPECT_FALSE(foreign_run(dir, 0xac, built(0xac)));
}

TEST_F(RunFolder, SummaryOfAnotherScenario) {
  summary("at_rest", "  \"scenario_hash\": \"00000000000000ab\",\n");
  const auto why = foreign_run(dir, 0xac, built(0xac));
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("another scenario (checksum 00000000000000ab, this study's 00000000000000ac)"), std::string::npos)
      << *why;
}

TEST_F(RunFolder, CheckpointOfAnotherVersionOrScenario) {
  summary("interrupted", "  \"scenario_hash\": \"00000000000000ab\",\n");
  checkpoint("0.0.1", 0xab);
  ASSERT_EQ(run_state(dir), RunState::kResume);
  auto why = foreign_run(dir, 0xab, built(0xab));
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("written by talus 0.0.1"), std::string::npos) << *why;

  fs::remove(dir / "summary.json");  // killed before any summary: the checkpoint alone says
  checkpoint(kVersion, 0xab);
  EXPECT_FALSE(foreign_run(dir, 0xab, built(0xab)));
  why = foreign_run(dir, 0xab, built(0xcd));
  ASSERT_TRUE(why);
  EXPECT_NE(why->find("checkpoint_000000000100.tcp is of another scenario (checksum 00000000000000ab as built, this study's 00000000000000cd)"), std::string::npos) << *why;
}

TEST_F(RunFolder, DamagedCheckpointsAreSetAsideAndTheRunStartsAfresh) {
  std::ofstream(dir / checkpoint_file_name(100)) << "not a checkpoint";
  ASSERT_EQ(run_state(dir), RunState::kResume);
  EXPECT_FALSE(foreign_run(dir, 0xab, built(0xab)));  // none intact: nothing to tell it by
  const auto moved = set_aside_damaged_checkpoints(dir);
  ASSERT_EQ(moved.size(), 1u);
  EXPECT_EQ(run_state(dir), RunState::kTodo);
  EXPECT_TRUE(fs::exists(dir / (checkpoint_file_name(100) + ".damaged")));
  // One intact beside a damaged newer one: the run resumes from the intact one, nothing moved.
  checkpoint(kVersion, 0xab);
  std::ofstream(dir / checkpoint_file_name(200)) << "not a checkpoint";
  EXPECT_TRUE(set_aside_damaged_checkpoints(dir).empty());
  EXPECT_EQ(run_state(dir), RunState::kResume);
}

}  // namespace
}  // namespace talus
