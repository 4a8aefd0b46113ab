// The study file's and the calibration measurements' schemas (io/toml_schema.hpp): their
// literal defaults parse as their keys' types and lie in their ranges, the defaults the
// code's structs hold are the declared ones, and a file's mistakes come out all at once,
// cited by line, in the same words as a scenario's.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "calibrate/calibrate.hpp"
#include "calibrate/lab_tests.hpp"
#include "core/error.hpp"
#include "io/toml_schema.hpp"
#include "study/plan.hpp"

using namespace talus;

namespace {
void expect_defaults_valid(const Schema& s) {
  for (const KeyDecl& k : s.keys) {
    if (k.default_text.empty()) continue;
    toml::table t;
    ASSERT_NO_THROW(t = toml::parse("v = " + k.default_text)) << k.path << " = " << k.default_text;
    const toml::node& v = *t.get("v");
    if (k.type == KeyType::Float || k.type == KeyType::Int) {
      ASSERT_TRUE(v.is_number()) << k.path;
      const double d = *v.value<double>();
      EXPECT_TRUE((k.min_open ? d > k.min : d >= k.min) && (k.max_open ? d < k.max : d <= k.max)) << k.path << " = " << d;
    }
    if (k.type == KeyType::String) {
      ASSERT_TRUE(v.is_string()) << k.path;
      if (!k.choices.empty())
        EXPECT_NE(std::find(k.choices.begin(), k.choices.end(), *v.value<std::string>()), k.choices.end()) << k.path;
    }
  }
}

std::string errors_of_study(const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / "talus_schema_study.toml").string();
  std::ofstream(path) << text;
  try {
    (void)plan_study(path);
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(InputSchemas, LiteralDefaultsParseAndLieInTheirRanges) {
  expect_defaults_valid(study_schema());
  expect_defaults_valid(measurements_schema());
}

TEST(InputSchemas, TheStructsDefaultsAreTheDeclaredOnes) {
  EXPECT_EQ(MeasuredCase{}.profile_max, default_string(study_schema(), "measured[].profile_height") == "max");
  const TiltProtocol tp;
  EXPECT_EQ(tp.rate_degps, default_number(measurements_schema(), "tilt.rate_degps"));
  EXPECT_EQ(tp.max_angle_deg, default_number(measurements_schema(), "tilt.max_angle_deg"));
  EXPECT_EQ(tp.threshold_m, default_number(measurements_schema(), "tilt.threshold_m"));
  EXPECT_EQ(tp.settle_max_s, default_number(measurements_schema(), "tilt.settle_max_s"));
}

TEST(InputSchemas, AStudyFilesMistakesComeOutTogetherByLine) {
  const std::string m = errors_of_study(
      "seeds = 0\nbogus = 1\nset = 3\n[matrix]\n\"pairs[0].friction\" = 5\n[[sweep]]\nkey = \"pairs[0].friction\"\n"
      "valuez = [1]\n[[measured]]\nrunout_m = \"far\"\nprofile_height = \"top\"\n");
  for (const char* want : {"talus_schema_study.toml:1: seeds = 0 — must be in [1, 1000]",
                           "talus_schema_study.toml:2: unknown key 'bogus'",
                           "talus_schema_study.toml:3: set = 3 has the wrong type — must be array of strings",
                           "has the wrong type — must be non-empty array of numbers, strings or booleans",
                           "talus_schema_study.toml:8: unknown key 'sweep[0].valuez'; did you mean 'values'?",
                           "measured[0].runout_m = \"far\" has the wrong type — must be number",
                           "measured[0].profile_height = \"top\" — must be one of \"max\", \"mean\"",
                           "a [[measured]] needs runout_m, max_runout_m or profile"})
    EXPECT_NE(m.find(want), std::string::npos) << want << "\nin:\n" << m;
}

namespace {
StudyPlan plan_of(const std::string& text) {
  const std::string path = (std::filesystem::temp_directory_path() / "talus_cases_study.toml").string();
  std::ofstream(path) << text;
  return plan_study(path);
}
}  // namespace

TEST(StudyCases, EachCaseIsAPointWithItsOwnSetsAfterTheStudysAndItsLabelIsTheValue) {
  const StudyPlan p = plan_of(
      "seeds = 2\nset = [\"pairs[0].restitution=0.3\"]\n"
      "[[case]]\nlabel = \"table 1\"\nset = []\n"
      "[[case]]\nlabel = \"own\"\nset = [\"pairs[0].restitution=0.329\", \"pairs[1].restitution=0.194\"]\n"
      "[[measured]]\nlabel = \"lab\"\nwhere = { case = \"own\" }\nrunout_m = 1.2\n");
  ASSERT_EQ(p.points(), 2u);
  ASSERT_EQ(p.runs.size(), 4u);
  ASSERT_EQ(p.groups.size(), 1u);
  EXPECT_EQ(p.groups[0].name, "case");
  EXPECT_EQ(p.varied_keys, std::vector<std::string>{"case"});
  const StudyRun& own = p.runs[2];
  EXPECT_EQ(own.point, 1u);
  EXPECT_EQ(own.name, "p001_case=own_seed=1");
  EXPECT_EQ(p.runs[0].name, "p000_case=table_1_seed=1");
  // The study's set first, then the case's (the case's value wins), then the seed.
  EXPECT_EQ(own.overrides, (std::vector<std::string>{"pairs[0].restitution=0.3", "pairs[0].restitution=0.329",
                                                     "pairs[1].restitution=0.194", "insert[0].seed=1"}));
  EXPECT_EQ(own.values.front(), (std::pair<std::string, std::string>{"case", "own"}));
  EXPECT_NE(own.scenario_hash, p.runs[0].scenario_hash);
  EXPECT_EQ(p.point_measured[1], 0u);
  EXPECT_EQ(p.point_measured[0], StudyRun::kNone);
  // A case whose sets leave the base as it is shares the base's run (here: the same restitution).
  const StudyPlan q = plan_of("[[case]]\nlabel = \"a\"\nset = []\n[[case]]\nlabel = \"b\"\nset = [\"pairs[0].restitution=0.26\"]\n");
  ASSERT_EQ(q.runs.size(), 2u);
  EXPECT_EQ(q.runs[1].same_as, 0u);
  EXPECT_EQ(q.distinct_runs(), 1u);
}

TEST(StudyCases, MistakesAreNamedByLineAndCase) {
  const std::string m = errors_of_study(
      "[[case]]\nlabel = \"a\"\nset = [\"pairs[0].friction\"]\n"
      "[[case]]\nlabel = \"a\"\nset = []\n"
      "[[case]]\nset = []\n");
  for (const char* want : {"talus_schema_study.toml:3: [[case]] 'a': 'pairs[0].friction' is not key=value",
                           "talus_schema_study.toml:5: [[case]] label 'a' is used twice",
                           "talus_schema_study.toml:7: a [[case]] needs label"})
    EXPECT_NE(m.find(want), std::string::npos) << want << "\nin:\n" << m;
  // A key the scenario does not have: named with the case's run, before anything runs.
  const std::string k = errors_of_study("[[case]]\nlabel = \"c\"\nset = [\"pairs[0].frictio=0.3\"]\n");
  EXPECT_NE(k.find("frictio"), std::string::npos) << k;
  EXPECT_NE(k.find("(run p000_case=c)"), std::string::npos) << k;
}
