#pragma once
// The paper's laboratory tests, simulated (docs/calibration.md): one rock dropped onto a board
// or onto a rock fixed on it (the rebound test), and one rock on a board that tilts slowly (the
// sliding test). Each trial is its own small Simulation, run serially, so trials run in
// parallel over the cores (one per thread) and every result is the same on any machine and
// thread count.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <optional>
#include <vector>

#include "contact/registry.hpp"
#include "core/quat.hpp"
#include "particles/clump_template.hpp"

namespace talus {

/// One rock and what it touches.
struct LabRock {
  ClumpTemplate shape;  ///< template units; the rock is shape × scale
  double scale = 1.0;
  double mass_kg = 0.0;
  std::uint16_t material = 0;
};

struct LabSetup {
  LabRock rock;
  MaterialTable materials;  ///< finalized; the caller sets the pair under test
  ContactModel model;
  std::uint16_t board_material = 0;
  double dt_s = 1e-5;
  double gravity_mps2 = 9.81;
  bool rotation_locked = false;  ///< lock the rock's spin (a one-sphere rock only: a free sphere)
};

/// Posture k of n: rotated 18° k about x, then 18° k about y (the paper's 20 postures), or
/// uniformly random (seeded) when `random`.
std::vector<Quat> lab_postures(int n, bool random, std::uint64_t seed);
/// Tilt-test postures: lying flat (the shortest axis vertical, as a rock is put down on a
/// board), turned 18° k about the vertical, odd k upside down.
std::vector<Quat> lab_lying_postures(int n);

/// Rebound test: the rock falls height_m onto a board inclined at board_angle_deg (about y,
/// descending towards +x; 0: level) or onto a second, fixed rock of the same size lying flat on
/// it (onto_rock), centred under it. Onto the board, the rock's first touch comes after a
/// vertical fall of height_m; onto the rock, its lowest point starts height_m above the fixed
/// rock's highest point. From the first touch to the peak before it touches again, three
/// readings of the rebound (docs/calibration.md, "Reading a rebound"): the rise of the centre
/// of mass above its height at first touch (vertical; what the calibration has always read),
/// the rise of the rock's lowest point above its height at first touch (vertical), and the
/// rise of the centre of mass along the board's normal. On a level board the first and last
/// are the same.
struct DropResult {
  double rebound_m = 0.0;  ///< centre of mass, vertical
  double lowest_point_rise_m = 0.0;
  double normal_rise_m = 0.0;
  double fall_m = 0.0;
  bool bounced = false;  ///< the contact ended (false: it stuck or slid, every reading 0)
};
/// The rebound readings a calibration can search on.
enum class ReboundReading { CentreOfMass, LowestPoint, NormalToBoard };
inline double reading_of(const DropResult& d, ReboundReading r) {
  return r == ReboundReading::LowestPoint ? d.lowest_point_rise_m
         : r == ReboundReading::NormalToBoard ? d.normal_rise_m
                                              : d.rebound_m;
}
/// The board's unit normal at board_angle_deg: (sin θ, 0, cos θ).
Vec3 board_normal(double board_angle_deg);
/// One drop's path, for figures (bench/drop_trace.cpp): the rock at every check of drop_once.
struct DropSample {
  double t_s;
  Vec3 x_m;           ///< centre of mass
  double lowest_z_m;  ///< the rock's lowest point
  bool touching;
};
DropResult drop_once(const LabSetup& s, const Quat& posture, double height_m, bool onto_rock,
                     double board_angle_deg = 0.0, std::vector<DropSample>* trace = nullptr);
std::vector<DropResult> drop_all(const LabSetup& s, const std::vector<Quat>& postures, double height_m,
                                 bool onto_rock, double board_angle_deg = 0.0);

/// Sliding test: the rock settles on a flat board until it lies still (every sphere slower than
/// 1 mm/s for 50 ms) or settle_max_s, then the board tilts about a horizontal axis through
/// where the rock was put down at rate_degps up to max_angle_deg. The rock has
/// slid once its centre has moved threshold_m relative to the board (1 mm: beyond the wobble of
/// a settled clump) and then 8 times that; the onset is the board's angle at the time these two
/// extrapolate to by the cubic law of sliding from rest under a force growing as the board turns
/// (x ∝ (t − t0)³). (Moving 1 mm from rest takes 1.5° at 10°/s: reporting the angle at 1 mm
/// would overestimate the friction angle by that much.)
struct TiltResult {
  std::optional<double> onset_deg;
  /// How far the rock had turned relative to the board when it had moved 8 × threshold_m: a
  /// sliding rock moves with the board's orientation (a few degrees at most), a rolling or
  /// tipping one turns by its travel over its size (tens of degrees).
  double turned_deg = 0.0;
  /// The onset was a roll or a tip over an edge, not a slide (turned_deg above kRolledDeg).
  bool rolled = false;
  static constexpr double kRolledDeg = 5.0;
};
struct TiltProtocol {
  double rate_degps = 5.0, max_angle_deg = 60.0, settle_max_s = 2.0, threshold_m = 0.001;
};
TiltResult tilt_once(const LabSetup& s, const Quat& posture, const TiltProtocol& p);
std::vector<TiltResult> tilt_all(const LabSetup& s, const std::vector<Quat>& postures, const TiltProtocol& p);

double median(std::vector<double> v);

// Bracketing then the Illinois form of regula falsi on f(x) = value(x) − target over [lo, hi],
// f increasing; stops within tol of the target or when the bracket is below 1e-4 wide.
struct SearchStep {
  double x, value;
};
struct SearchResult {
  std::vector<SearchStep> steps;
  std::optional<double> x;
  std::string why_not;
};
template <class F>
SearchResult search_increasing(F&& value, double lo, double hi, double target, double tol, int max_steps) {
  SearchResult r;
  auto eval = [&](double x) {
    const double v = value(x);
    r.steps.push_back({x, v});
    return v - target;
  };
  double flo = eval(lo), fhi = eval(hi);
  if (std::fabs(flo) <= tol) return r.x = lo, r;
  if (std::fabs(fhi) <= tol) return r.x = hi, r;
  if (flo > 0.0) {
    r.why_not = fmt::format("even at the lowest value tried, {:.4g}, the result is {:.4g}, above the target {:.4g}", lo,
                            flo + target, target);
    return r;
  }
  if (fhi < 0.0) {
    r.why_not = fmt::format("even at the highest value allowed, {:.4g}, the result is {:.4g}, below the target {:.4g}", hi,
                            fhi + target, target);
    return r;
  }
  int side = 0;
  for (int k = 0; k < max_steps && hi - lo > 1e-4; ++k) {
    double x = (lo * fhi - hi * flo) / (fhi - flo);
    x = std::clamp(x, lo + 0.02 * (hi - lo), hi - 0.02 * (hi - lo));  // never stall at an end
    const double fx = eval(x);
    if (std::fabs(fx) <= tol) return r.x = x, r;
    if (fx < 0.0) {
      lo = x, flo = fx;
      if (side == -1) fhi *= 0.5;
      side = -1;
    } else {
      hi = x, fhi = fx;
      if (side == 1) flo *= 0.5;
      side = 1;
    }
  }
  // The median of a few postures is a step function of the input: the bracket closes on a step.
  const SearchStep best = *std::min_element(r.steps.begin(), r.steps.end(), [&](const SearchStep& a, const SearchStep& b) {
    return std::fabs(a.value - target) < std::fabs(b.value - target);
  });
  r.x = best.x;
  r.why_not = fmt::format("no value within the tolerance {:.3g} (the median is a step function of it); the closest, "
                          "{:.4g}, gives {:.4g}", tol, best.x, best.value);
  return r;
}


}  // namespace talus
