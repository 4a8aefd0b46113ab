#pragma once
// `talus calibrate`: from laboratory measurements to a material (docs/calibration.md).
//   shape   ROCKS.csv       axis ratios, the clump fitted to them, mass classes
//   rebound MEASURED.toml   restitution from drop tests (the median rebound height)
//   tilt    MEASURED.toml   particle-wall friction from tilt tests (the static friction)
// Each writes a report (text, and CSV of every trial) and a TOML block into the output folder,
// and returns the process exit code (0, or kExitInputError with every problem named).
#include <string>

namespace talus {

struct CalibrateOptions {
  std::string input;     ///< the CSV (shape) or TOML (rebound, tilt) of measurements
  std::string out_dir = "out/calibrate";
  // shape
  int classes = 5;
  double density_kgpm3 = 2700.0;
  int sphere_count = 8;
  std::string rock = "ellipsoid";  ///< the clump emitted: "ellipsoid" or "rounded_box" (the angular rock)
  double edge_radius_ratio = 0.5;  ///< rounded_box: clumps.*.edge_radius_ratio
  bool quiet = false;
};

/// Every key a measurements TOML may hold (io/toml_schema.hpp), and its Markdown table
/// (docs/calibration_keys.md).
struct Schema;
const Schema& measurements_schema();
std::string measurements_schema_markdown();

int calibrate_shape(const CalibrateOptions& o);
int calibrate_rebound(const CalibrateOptions& o);
int calibrate_tilt(const CalibrateOptions& o);

}  // namespace talus
