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
