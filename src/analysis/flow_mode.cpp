#include "analysis/flow_mode.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numeric>
#include <unordered_map>

namespace talus {

DeadZoneTracker::DeadZoneTracker(const DeadZoneConfig& cfg, const FieldGrid& grid)
    : cfg_(cfg), grid_(grid),
      slow_since_s_(static_cast<std::size_t>(grid.n_s()) * static_cast<std::size_t>(grid.n_b()),
                    std::numeric_limits<double>::quiet_NaN()) {}

DeadZoneFrame DeadZoneTracker::add(double t_s, const VelocityField& f) {
  DeadZoneFrame d;
  d.t_s = t_s;
  // Moving mass upstream of and over each cell: its column and those before it (s increases
  // downstream); upstream[is + 1] is columns 0..is.
  std::vector<double> upstream(static_cast<std::size_t>(f.n_s) + 1, 0.0);
  for (int is = 0; is < f.n_s; ++is) {
    double moving = 0.0;
    for (int ih = 0; ih < f.n_h; ++ih) {
      const std::size_t k = static_cast<std::size_t>(is) * static_cast<std::size_t>(f.n_h) + static_cast<std::size_t>(ih);
      d.field_mass_kg += f.mass_kg[k];
      if (f.speed_mps[k] >= cfg_.speed_mps) moving += f.mass_kg[k];
    }
    d.moving_mass_kg += moving;
    upstream[static_cast<std::size_t>(is) + 1] = upstream[static_cast<std::size_t>(is)] + moving;
  }
  const double supply = cfg_.moving_fraction * d.field_mass_kg;
  d.flowing = d.field_mass_kg > 0.0 && d.moving_mass_kg >= supply;
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (int is = 0; is < f.n_s; ++is) {
    const double s0 = grid_.s_min_m + is * grid_.cell_m, s1 = s0 + grid_.cell_m;
    const bool near_toe = s1 > cfg_.s_min_m && s0 < cfg_.s_max_m;
    const bool fed = d.field_mass_kg > 0.0 && upstream[static_cast<std::size_t>(is) + 1] >= supply;
    for (int ih = 0; ih < f.n_h; ++ih) {
      const std::size_t k = static_cast<std::size_t>(is) * static_cast<std::size_t>(f.n_h) + static_cast<std::size_t>(ih);
      const bool slow = near_toe && f.count[k] > 0 && f.speed_mps[k] < cfg_.speed_mps;
      if (!slow) {
        slow_since_s_[k] = std::numeric_limits<double>::quiet_NaN();
        continue;
      }
      if (std::isnan(slow_since_s_[k])) slow_since_s_[k] = t_s;
      if (!fed || t_s - slow_since_s_[k] < cfg_.hold_s - 1e-12) continue;
      ++d.cells;
      d.mass_kg += f.mass_kg[k];
      lo = std::min(lo, s0), hi = std::max(hi, s1);
    }
  }
  d.area_m2 = d.cells * grid_.cell_m * grid_.cell_m;
  if (d.cells) {
    d.s_min_m = lo, d.s_max_m = hi;
    final_kg_ = d.mass_kg;
    peak_kg_ = std::max(peak_kg_, d.mass_kg);
    if (!onset_s_ && d.mass_kg >= cfg_.onset_fraction * d.field_mass_kg) onset_s_ = t_s;
  }
  return d;
}

namespace {

// Ranks 1..n with ties given their mean rank.
std::vector<double> ranks(const std::vector<double>& v) {
  std::vector<std::size_t> o(v.size());
  std::iota(o.begin(), o.end(), std::size_t{0});
  std::stable_sort(o.begin(), o.end(), [&](std::size_t a, std::size_t b) { return v[a] < v[b]; });
  std::vector<double> r(v.size());
  for (std::size_t a = 0; a < o.size();) {
    std::size_t b = a;
    while (b + 1 < o.size() && v[o[b + 1]] == v[o[a]]) ++b;
    for (std::size_t q = a; q <= b; ++q) r[o[q]] = 0.5 * static_cast<double>(a + b) + 1.0;
    a = b + 1;
  }
  return r;
}

double pearson(const std::vector<double>& a, const std::vector<double>& b) {
  const double n = static_cast<double>(a.size());
  const double ma = std::accumulate(a.begin(), a.end(), 0.0) / n, mb = std::accumulate(b.begin(), b.end(), 0.0) / n;
  double sab = 0, saa = 0, sbb = 0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    sab += (a[k] - ma) * (b[k] - mb);
    saa += (a[k] - ma) * (a[k] - ma);
    sbb += (b[k] - mb) * (b[k] - mb);
  }
  return saa > 0 && sbb > 0 ? sab / std::sqrt(saa * sbb) : 0.0;
}

}  // namespace

FlowModeResult flow_mode(const std::vector<FieldParticle>& at_release, const std::vector<FieldParticle>& at_end,
                         double angle_deg, double group_fraction, double threshold) {
  FlowModeResult r;
  std::unordered_map<std::uint64_t, const FieldParticle*> end;
  for (const FieldParticle& p : at_end) end[p.tag] = &p;
  struct Pair {
    double s0, s1, h1;
  };
  std::vector<Pair> both;
  for (const FieldParticle& p : at_release) {
    auto it = end.find(p.tag);
    if (it == end.end()) continue;  // lost on the way
    const GroundCoordinates c1 = ground_coordinates(it->second->centre_m, angle_deg);
    both.push_back({ground_coordinates(p.centre_m, angle_deg).s_m, c1.s_m, c1.h_m});
  }
  r.particles = both.size();
  if (both.size() < 3) {
    r.mode = "none";
    return r;
  }
  std::vector<double> s0, s1;
  for (const Pair& p : both) s0.push_back(p.s0), s1.push_back(p.s1);
  r.rank_correlation = pearson(ranks(s0), ranks(s1));
  // Released first: downstream at the release (largest s first).
  std::stable_sort(both.begin(), both.end(), [](const Pair& a, const Pair& b) { return a.s0 > b.s0; });
  const std::size_t g = std::max<std::size_t>(1, static_cast<std::size_t>(group_fraction * static_cast<double>(both.size())));
  for (std::size_t k = 0; k < g; ++k) {
    r.first_final_s_m += both[k].s1 / static_cast<double>(g), r.first_final_h_m += both[k].h1 / static_cast<double>(g);
    const Pair& l = both[both.size() - 1 - k];
    r.last_final_s_m += l.s1 / static_cast<double>(g), r.last_final_h_m += l.h1 / static_cast<double>(g);
  }
  r.mode = r.rank_correlation >= threshold ? "kept" : r.rank_correlation <= -threshold ? "reversed" : "mixed";
  return r;
}

ToeCrossings::ToeCrossings(const ToeCrossingConfig& cfg, double slope_angle_deg,
                           const std::vector<FieldParticle>& at_release)
    : cfg_(cfg), angle_deg_(slope_angle_deg) {
  std::vector<std::pair<std::uint64_t, double>> v;
  for (const FieldParticle& p : at_release) v.push_back({p.tag, ground_coordinates(p.centre_m, angle_deg_).s_m});
  std::sort(v.begin(), v.end());
  for (const auto& [tag, s] : v) tags_.push_back(tag), last_s_.push_back(s);
  crossed_.assign(tags_.size(), 0);
}

namespace {

// The toe's base in one frame, as one view sees it: the count, mass and Σ m |v| of the
// particles near the toe along the ground and low above it.
struct Base {
  double mass = 0.0, momentum = 0.0;
  std::uint32_t count = 0;
  void add(const FieldParticle& p) { mass += p.mass_kg, momentum += p.mass_kg * norm(p.velocity_mps), ++count; }
};

}  // namespace

void ToeCrossings::add(double t_s, const std::vector<FieldParticle>& ps) {
  ++r_.frames;
  // The base first: crossings in this frame are judged by the base as this frame sees it.
  Base whole, view;
  std::vector<GroundCoordinates> at(ps.size());
  std::vector<std::uint8_t> seen(ps.size());  // in the view
  for (std::size_t k = 0; k < ps.size(); ++k) {
    at[k] = ground_coordinates(ps[k].centre_m, angle_deg_);
    const double y = ps[k].centre_m.y;
    seen[k] = y >= cfg_.view_y_min_m && y <= cfg_.view_y_max_m;
    if (std::fabs(at[k].s_m) <= cfg_.base_half_width_m && at[k].h_m <= cfg_.base_height_m) {
      whole.add(ps[k]);
      if (seen[k]) view.add(ps[k]);
    }
  }
  stalled_ = whole.count >= cfg_.min_base_particles && whole.momentum < cfg_.stall_speed_mps * whole.mass;
  if (stalled_ && first_stall_s_ < 0.0) first_stall_s_ = t_s;
  // A crossing over a base: the base's mean speed against the crossing particle's (the particle
  // itself may be part of the base: a base moving with the flow counts as moving).
  const auto count = [&](ToeSpeedRatio& q, const Base& b, const FieldParticle& p) {
    if (b.count < cfg_.min_base_particles) return;
    q.base_momentum += p.mass_kg * b.momentum / b.mass;
    q.crossing_momentum += p.mass_kg * norm(p.velocity_mps);
    q.mass_kg += p.mass_kg;
  };
  for (std::size_t k = 0; k < ps.size(); ++k) {
    const auto it = std::lower_bound(tags_.begin(), tags_.end(), ps[k].tag);
    if (it == tags_.end() || *it != ps[k].tag) continue;  // not there at the release
    const std::size_t q = static_cast<std::size_t>(it - tags_.begin());
    const double s_now = at[k].s_m;
    if (!crossed_[q] && last_s_[q] < 0.0 && s_now >= 0.0) {
      crossed_[q] = 1;
      r_.crossed_mass_kg += ps[k].mass_kg;
      if (stalled_ && at[k].h_m > cfg_.base_height_m) r_.over_stalled_mass_kg += ps[k].mass_kg;
      if (first_crossing_s_ < 0.0) first_crossing_s_ = t_s;
      count(r_.whole, whole, ps[k]);
      if (seen[k]) count(r_.view, view, ps[k]);
    }
    last_s_[q] = s_now;
  }
}

ToeCrossingResult ToeCrossings::result() const {
  ToeCrossingResult r = r_;
  if (first_crossing_s_ >= 0.0) r.first_crossing_s = first_crossing_s_;
  if (first_stall_s_ >= 0.0) r.first_stall_s = first_stall_s_;
  r.share = r.crossed_mass_kg > 0.0 ? r.over_stalled_mass_kg / r.crossed_mass_kg : 0.0;
  const std::optional<double> ratio = r.view.ratio() ? r.view.ratio() : r.whole.ratio();
  r.mode = !ratio ? "none" : *ratio < cfg_.override_ratio ? "override" : "push_out";
  return r;
}

}  // namespace talus
