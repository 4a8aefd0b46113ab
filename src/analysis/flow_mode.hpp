#pragma once
// What the camera's frames say about the flow at the toe (docs/analysis.md, "Dead zone" and
// "Flow mode", has the definitions and the reasons for the defaults).
//
// Dead zone: cells of the velocity field near the toe (s in [s_min_m, s_max_m]) holding
// material slower than speed_mps for hold_s or longer while material upstream still moves: at
// least moving_fraction of the field's mass faster than speed_mps upstream of the cell or over
// it (at smaller s, or in its own column: riding over it). Its onset is the first frame whose
// dead mass reaches onset_fraction of the field's mass.
//
// Flow mode: does the debris keep its order? The rank correlation (Spearman's ρ) between where
// each particle was along the ground at the release (downstream first: released first) and
// where it ends. ρ > 0: the first-released stays ahead, pushed out by what follows
// ("push_out"); ρ < 0: the following debris rides over and beyond a stalled front
// ("override"); |ρ| < mode_threshold: "mixed".
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "analysis/field.hpp"

namespace talus {

struct DeadZoneConfig {
  double speed_mps = 0.05;
  double s_min_m = -0.5, s_max_m = 0.5;
  double hold_s = 0.02;
  double moving_fraction = 0.05;
  double onset_fraction = 0.01;
};

struct DeadZoneFrame {
  double t_s = 0.0;
  bool flowing = false;       ///< moving_fraction of the mass still moves, anywhere
  double mass_kg = 0.0;       ///< in the dead cells
  double area_m2 = 0.0;       ///< their area in the s-h plane
  double s_min_m = 0.0, s_max_m = 0.0;  ///< their extent along the ground (upstream edge, downstream edge)
  std::uint32_t cells = 0;
  double moving_mass_kg = 0.0, field_mass_kg = 0.0;
};

class DeadZoneTracker {
 public:
  DeadZoneTracker(const DeadZoneConfig& cfg, const FieldGrid& grid);
  /// The next frame (times increasing) of a side-view field on the tracker's grid.
  DeadZoneFrame add(double t_s, const VelocityField& f);
  std::optional<double> onset_s() const { return onset_s_; }
  double peak_mass_kg() const { return peak_kg_; }
  /// At the last frame with a dead zone: as it stood when the supply from upstream ended.
  double final_mass_kg() const { return final_kg_; }
  /// What a checkpoint keeps (run/checkpoint.hpp): the cells' clocks and the results so far.
  template <class Ar>
  void transfer(Ar& ar) {
    const std::size_t cells = slow_since_s_.size();
    ar(slow_since_s_), ar(onset_s_), ar(peak_kg_), ar(final_kg_);
    if (slow_since_s_.size() != cells) throw std::runtime_error("checkpoint: a dead-zone grid of another size");
  }

 private:
  DeadZoneConfig cfg_;
  FieldGrid grid_;
  std::vector<double> slow_since_s_;  // per cell: since when it has held slow material, NaN if not
  std::optional<double> onset_s_;
  double peak_kg_ = 0.0, final_kg_ = 0.0;
};

struct FlowModeResult {
  std::size_t particles = 0;  ///< seen at the release and at the end
  double rank_correlation = 0.0;
  /// Mean final s and h of the first-released and the last-released group_fraction.
  double first_final_s_m = 0.0, last_final_s_m = 0.0, first_final_h_m = 0.0, last_final_h_m = 0.0;
  std::string mode;  ///< "push_out", "override", "mixed", or "none" (fewer than 3 particles)
};

/// `at_release` and `at_end`: the particles (by tag) at the release and at the end.
FlowModeResult flow_mode(const std::vector<FieldParticle>& at_release, const std::vector<FieldParticle>& at_end,
                         double slope_angle_deg, double group_fraction = 0.2, double mode_threshold = 0.2);

}  // namespace talus
