#include "calibrate/measurements.hpp"

#include <limits>

#include "calibrate/lab_tests.hpp"
#include "core/input_file.hpp"

namespace talus {
namespace {

Schema make_measurements_schema() {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  const TiltProtocol tp;
  auto num = [](double v) { return fmt::format("{}", v); };
  auto F = [](std::string p, std::string unit, std::string def, double lo, double hi, bool lo_open, std::string doc) {
    return KeyDecl{std::move(p), KeyType::Float, std::move(unit), std::move(def), lo, hi, lo_open, false, false, {}, std::move(doc)};
  };
  auto I = [](std::string p, std::string def, double lo, double hi, std::string doc) {
    return KeyDecl{std::move(p), KeyType::Int, "", std::move(def), lo, hi, false, false, false, {}, std::move(doc)};
  };
  auto T = [&](std::string p, KeyType t, std::string def, std::string doc, std::vector<std::string> choices = {}) {
    return KeyDecl{std::move(p), t, "", std::move(def), -kInf, kInf, false, false, false, std::move(choices), std::move(doc)};
  };
  using K = KeyType;
  return {{
      T("title", K::String, "", "What was measured."),
      T("scenario", K::String, "", "The scenario whose rock, materials and law are tested, relative to this file "
                                   "(default: the paper's base case)."),
      T("rebound", K::TableArray, "", "Drop tests (talus calibrate rebound), one table each."),
      T("rebound[].onto", K::String, "\"board\"", "What the rock is dropped onto.", {"board", "rock"}),
      F("rebound[].drop_height_m", "m", "0.5", 0, 100, true, "Height of the fall (onto the board: to the first touch)."),
      F("rebound[].board_angle_deg", "°", "0", 0, 80, false, "The board's inclination (the paper's slope model: 45); "
                                                             "onto = \"rock\" puts the fixed rock on it."),
      T("rebound[].reading", K::String, "\"centre_of_mass\"", "The rebound searched for the target: the rise of the "
        "centre of mass (vertical), of the rock's lowest point (vertical), or of the centre along the board's normal.",
        {"centre_of_mass", "lowest_point", "normal_to_board"}),
      I("rebound[].postures", "20", 1, 10000, "Drops, one posture each."),
      T("rebound[].posture", K::String, "\"steps\"", "Postures rotated in steps about x then y, or at random.",
        {"steps", "random"}),
      I("rebound[].seed", "1", 0, 9.2e18, "Seed of the random postures."),
      I("rebound[].class", "", 0, 1e6, "The mass class dropped (default: the middle one)."),
      T("rebound[].board_material", K::String, "", "The board's material (default: the flume's)."),
      F("rebound[].target_median_m", "m", "", 0, 100, false, "The measured median rebound: the restitution is searched for it."),
      F("rebound[].tolerance_m", "m", "", 0, 100, false, "How close the median must come (default: 2 % of the target, "
                                                       "at least 0.2 mm)."),
      F("rebound[].restitution", "", "", 0, 1, true, "Without a target: the restitution evaluated (default: the scenario's)."),
      T("tilt", K::Table, "", "A tilt test (talus calibrate tilt)."),
      F("tilt.static_friction", "", "", 0, 10, true, "The measured static friction, tan of the median onset angle."),
      I("tilt.postures", "20", 1, 10000, "Rocks tilted, one posture each."),
      T("tilt.posture", K::String, "\"lying\"", "Lying on a face, in steps, or at random.", {"lying", "steps", "random"}),
      I("tilt.seed", "1", 0, 9.2e18, "Seed of the random postures."),
      I("tilt.class", "", 0, 1e6, "The mass class tilted (default: the middle one)."),
      T("tilt.board_material", K::String, "", "The board's material (default: the flume's)."),
      F("tilt.rate_degps", "°/s", num(tp.rate_degps), 0, 90, true, "How fast the board tilts."),
      F("tilt.max_angle_deg", "°", num(tp.max_angle_deg), 0, 89, true, "Where a test gives up."),
      F("tilt.threshold_m", "m", num(tp.threshold_m), 0, 1, true, "The slide that marks the onset."),
      F("tilt.settle_max_s", "s", num(tp.settle_max_s), 0, 60, false, "Settling on the level board, at most."),
      F("tilt.friction", "", "", 0, 10, true, "Without a target: the friction evaluated (default: the scenario's)."),
      F("tilt.tolerance", "", "0.01", 0, 1, true, "How close the static friction must come."),
      F("tilt.dynamic_ratio", "", "0.52", 0, 1, true, "The particle-wall friction reported beside, as this × static "
                                                      "(the paper's rule)."),
  }, {}};
}

}  // namespace

const Schema& measurements_schema() {
  static const Schema s = make_measurements_schema();
  return s;
}

toml::table parse_measurements(const std::string& path) {
  static constexpr InputFileKind kMeasurements{"a TOML of measurements: docs/calibration.md", kMiB,
                                               "a measurements file is a few lines"};
  const std::string text = read_input_file(path, kMeasurements);
  try {
    return toml::parse(text, path);
  } catch (const toml::parse_error& e) {
    throw InputError(fmt::format("error: {}:{}: {}", path, e.source().begin.line, e.description()));
  }
}

std::string measurements_schema_markdown() {
  return schema_markdown(measurements_schema(), "Calibration measurement keys",
                         "Generated by `talus keys --calibration` from the declaration `talus calibrate rebound` and "
                         "`tilt` check their file against (src/calibrate/measurements.cpp); docs/calibration.md explains "
                         "the tests. `[]` is any element of an array of tables.");
}

}  // namespace talus
