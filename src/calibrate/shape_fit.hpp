#pragma once
// The paper's shape and mass measurements (its section 4.1: the three axes of 50 rocks, the
// masses of 50 rocks) turned into the clump's axis ratios and mass classes (docs/calibration.md).
#include <optional>
#include <string>
#include <vector>

namespace talus {

struct RockMeasurement {
  double a_m = 0, b_m = 0, c_m = 0;  ///< axis lengths: longest, intermediate, shortest (sorted on reading)
  std::optional<double> mass_kg;
  int line = 0;  ///< in the CSV
};

/// A CSV with a header naming columns a, b, c (mm; also a_mm, b_mm, c_mm) and optionally mass
/// (g; also mass_g). Throws InputError naming the file, line and column of every bad value.
std::vector<RockMeasurement> read_rocks_csv(const std::string& path);

struct ShapeFit {
  std::size_t rocks = 0;
  double b_over_a = 0, b_over_a_sd = 0, c_over_a = 0, c_over_a_sd = 0;  ///< means and standard deviations
  /// Classes: the rocks sorted by mass (by 2b without masses) in equal-count groups.
  std::vector<double> class_mass_kg;     ///< mean mass of each class (empty without masses)
  std::vector<double> class_fraction;    ///< its share of the total mass (of the number without masses)
  std::vector<double> class_size_m;      ///< mean intermediate axis (its length, the ellipsoid's 2b) of each class
  std::vector<int> class_of;             ///< per rock, in the order read
  std::optional<double> density_kgpm3;   ///< Σ mass / Σ (π/6) a b c, with masses
};

/// `classes` ≥ 1, at most the number of rocks.
ShapeFit fit_shape(const std::vector<RockMeasurement>& rocks, int classes);

}  // namespace talus
