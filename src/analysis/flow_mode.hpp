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
// Flow mode, as the paper saw it at the toe (ToeCrossings): does the following debris cross the
// toe over a base that has stopped or nearly so (override), or does it cross with the base
// moving along, pushing the preceding debris ahead (push-out)? The base's speed when each
// particle crosses the toe, over that particle's speed, mass-weighted, seen through the side
// wall as the paper filmed it; beside it the share crossing over a stalled base.
//
// Flow order: does the debris keep its order? The rank correlation (Spearman's ρ) between where
// each particle was along the ground at the release (downstream first: released first) and
// where it ends. ρ > 0: the first-released stays ahead ("kept"); ρ < 0: later debris ends
// beyond earlier ("reversed"); |ρ| < mode_threshold: "mixed".
#include <cstdint>
#include <limits>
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
  std::string mode;  ///< the order: "kept", "reversed", "mixed", or "none" (fewer than 3 particles)
};

/// The toe's base: the particles within ± base_half_width_m of the toe along the ground and
/// below base_height_m above it. It is stalled in a frame when it holds at least
/// min_base_particles and their mass-weighted mean speed is below stall_speed_mps.
/// The view: the slab y in [view_y_min_m, view_y_max_m] (the camera's, through the side wall);
/// the whole width is measured beside it.
struct ToeCrossingConfig {
  double base_half_width_m = 0.03;
  double base_height_m = 0.03;
  double stall_speed_mps = 0.05;
  std::uint32_t min_base_particles = 2;
  /// "override" when the view's base speed ratio is below this, else "push_out"
  /// (tests/analysis/test_flow_mode.cpp's planted flows fix it).
  double override_ratio = 0.5;
  double view_y_min_m = -std::numeric_limits<double>::infinity();
  double view_y_max_m = std::numeric_limits<double>::infinity();
};

/// Σ m v_base / Σ m v over the crossings that had a base (at least min_base_particles) under
/// them: 1 when the base moves with the debris crossing it, 0 when it has stopped.
struct ToeSpeedRatio {
  double base_momentum = 0.0;      ///< Σ m_i × the base's mean speed when i crossed
  double crossing_momentum = 0.0;  ///< Σ m_i × i's speed when it crossed
  double mass_kg = 0.0;            ///< Σ m_i
  std::optional<double> ratio() const {
    if (crossing_momentum > 0.0) return base_momentum / crossing_momentum;
    return std::nullopt;
  }
};

struct ToeCrossingResult {
  double crossed_mass_kg = 0.0;       ///< every particle's first crossing of the toe (s = 0), downstream
  double over_stalled_mass_kg = 0.0;  ///< of it: above the base while the base was stalled
  double share = 0.0;                 ///< over_stalled / crossed
  ToeSpeedRatio view, whole;          ///< the base speed ratio in the view and across the whole width
  std::optional<double> first_crossing_s, first_stall_s;  ///< frame times (after the release)
  std::uint64_t frames = 0;
  /// From the view's ratio (the whole width's if nothing crossed over a base in the view):
  /// "override", "push_out", or "none" (no crossing had a base under it).
  std::string mode;
};

/// Frames of the particles from the release on; each particle counted once, at the first
/// frame it is downstream of the toe having been upstream at the one before (a particle
/// released beyond the toe never counts).
class ToeCrossings {
 public:
  ToeCrossings(const ToeCrossingConfig& cfg, double slope_angle_deg, const std::vector<FieldParticle>& at_release);
  void add(double t_s, const std::vector<FieldParticle>& ps);
  ToeCrossingResult result() const;
  /// Whether the base was stalled in the last frame.
  bool base_stalled() const { return stalled_; }
  /// What a checkpoint keeps: the settings, every particle's last s and whether it crossed,
  /// the sums so far.
  template <class Ar>
  void transfer(Ar& ar) {
    ar(cfg_.base_half_width_m), ar(cfg_.base_height_m), ar(cfg_.stall_speed_mps), ar(cfg_.min_base_particles);
    ar(cfg_.override_ratio), ar(cfg_.view_y_min_m), ar(cfg_.view_y_max_m), ar(angle_deg_);
    ar(tags_), ar(last_s_), ar(crossed_), ar(r_.crossed_mass_kg), ar(r_.over_stalled_mass_kg), ar(r_.frames);
    for (ToeSpeedRatio* q : {&r_.view, &r_.whole}) ar(q->base_momentum), ar(q->crossing_momentum), ar(q->mass_kg);
    ar(first_crossing_s_), ar(first_stall_s_), ar(stalled_);
    if (last_s_.size() != tags_.size() || crossed_.size() != tags_.size())
      throw std::runtime_error("checkpoint: a toe tracker's arrays of unequal length (damaged)");
  }

 private:
  ToeCrossingConfig cfg_;
  double angle_deg_;
  std::vector<std::uint64_t> tags_;  // sorted
  std::vector<double> last_s_;
  std::vector<std::uint8_t> crossed_;
  ToeCrossingResult r_;
  double first_crossing_s_ = -1.0, first_stall_s_ = -1.0;  // < 0: not yet
  bool stalled_ = false;
};

/// `at_release` and `at_end`: the particles (by tag) at the release and at the end.
FlowModeResult flow_mode(const std::vector<FieldParticle>& at_release, const std::vector<FieldParticle>& at_end,
                         double slope_angle_deg, double group_fraction = 0.2, double mode_threshold = 0.2);

}  // namespace talus
