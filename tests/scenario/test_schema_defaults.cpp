// Defaults are declared once, in the schema (or, for what the engine and the flume generator
// own, in SimulationConfig and FlumeSpec, which the schema prints): every literal default
// parses as its key's type, extract() fills the structs from them, and the engine's own
// defaults are the ones the schema shows.
#include <gtest/gtest.h>
#include <toml++/toml.h>

#include "engine/simulation.hpp"
#include "geometry/flume.hpp"
#include "scenario/load.hpp"
#include "scenario/schema.hpp"

using namespace talus;

TEST(SchemaDefaults, LiteralDefaultsParseAsTheirKeysType) {
  int literal = 0;
  for (const KeyDecl& k : scenario_schema().keys) {
    toml::table t;
    try {
      t = toml::parse("v = " + k.default_text);
    } catch (const toml::parse_error&) {
      continue;  // a description ("the flume's width"), not a literal
    }
    ++literal;
    const toml::node& v = *t.get("v");
    switch (k.type) {
      case KeyType::Float: EXPECT_TRUE(v.is_number()) << k.path << " = " << k.default_text; break;
      case KeyType::Int: EXPECT_TRUE(v.is_integer()) << k.path << " = " << k.default_text; break;
      case KeyType::Bool: EXPECT_TRUE(v.is_boolean()) << k.path << " = " << k.default_text; break;
      case KeyType::String:
        EXPECT_TRUE(v.is_string()) << k.path << " = " << k.default_text;
        if (!k.choices.empty())
          EXPECT_NE(std::find(k.choices.begin(), k.choices.end(), *v.value<std::string>()), k.choices.end()) << k.path;
        break;
      case KeyType::Vec3: EXPECT_TRUE(v.is_array() && v.as_array()->size() == 3) << k.path; break;
      case KeyType::FloatArray: EXPECT_TRUE(v.is_array() && !v.as_array()->empty()) << k.path; break;
      default: break;
    }
    if (v.is_number()) {
      const double d = *v.value<double>();
      EXPECT_TRUE(k.min_open ? d > k.min : d >= k.min) << k.path << " default below its range";
      EXPECT_TRUE(k.max_open ? d < k.max : d <= k.max) << k.path << " default above its range";
    }
  }
  EXPECT_GT(literal, 40);
}

TEST(SchemaDefaults, EngineAndFlumeDefaultsAreTheSchemas) {
  const SimulationConfig sim;
  EXPECT_EQ(default_number("time.dt_s"), sim.dt_s);
  EXPECT_EQ(default_number("limits.max_overlap_ratio"), sim.max_overlap_ratio);
  EXPECT_EQ(default_vec3("physics.gravity_mps2").z, sim.gravity_mps2.z);
  const FlumeSpec f;
  EXPECT_EQ(default_number("flume.slope_angle_deg"), f.slope_angle_deg);
  EXPECT_EQ(default_number("flume.gate_open_duration_s"), f.gate_open_duration_s);
  EXPECT_EQ(default_string("flume.gate"), f.gate);
  EXPECT_THROW(default_number("flume.box_foot_height_m"), std::logic_error);  // a description
}

TEST(SchemaDefaults, AScenarioWithoutOptionalKeysGetsTheSchemasValues) {
  Scenario s = load_scenario_string(R"(
[time]
end_time_s = 0.1
[run]
mode = "flume"
[domain]
min_m = [-1, -1, -1]
max_m = [1, 1, 1]
[materials.rock]
youngs_modulus_pa = 5e7
poisson_ratio = 0.3
density_kgpm3 = 2700
[[pairs]]
materials = ["rock", "rock"]
restitution = 0.5
friction = 0.5
[clumps.rock]
[[insert]]
material = "rock"
clump = "rock"
region_min_m = [-0.5, -0.5, 0.0]
region_max_m = [0.5, 0.5, 0.5]
count = 10
)",
                                    "defaults.toml");
  EXPECT_EQ(s.dt_s, default_number("time.dt_s"));
  EXPECT_EQ(s.max_overlap_ratio, default_number("limits.max_overlap_ratio"));
  EXPECT_EQ(s.run.settle_max_s, default_number("run.settle_max_s"));
  EXPECT_EQ(s.run.rest_duration_s, default_number("run.rest_duration_s"));
  EXPECT_EQ(s.contact_model, default_string("physics.contact_model"));
  EXPECT_EQ(s.pairs.at(0).rolling_friction, default_number("pairs[].rolling_friction"));
  ASSERT_EQ(s.clumps.size(), 1u);
  EXPECT_EQ(s.clumps[0].sphere_count, default_number("clumps.*.sphere_count"));
  EXPECT_EQ(s.clumps[0].axis_ratios.y, default_vec3("clumps.*.axis_ratios").y);
  EXPECT_EQ(s.write_vtk, default_bool("output.vtk"));
  ASSERT_EQ(s.inserts.size(), 1u);
  EXPECT_EQ(s.inserts[0].class_sizes_m, default_numbers("insert[].class_sizes_m"));
  EXPECT_EQ(s.inserts[0].class_sizes_m.size(), 5u);
  EXPECT_EQ(s.inserts[0].seed, static_cast<std::uint64_t>(default_number("insert[].seed")));
}
