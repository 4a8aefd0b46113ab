#include "analysis/field.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace talus {

namespace {

// Downstream tangent and outward normal of the slope, in the x-z plane.
struct SlopeAxes {
  Vec3 t, n;
};
SlopeAxes slope_axes(double angle_deg) {
  const double th = angle_deg * std::numbers::pi / 180.0;
  return {{std::cos(th), 0.0, -std::sin(th)}, {std::sin(th), 0.0, std::cos(th)}};
}

}  // namespace

GroundCoordinates ground_coordinates(const Vec3& x, double angle_deg) {
  if (x.x >= 0.0) return {x.x, x.z};
  const SlopeAxes a = slope_axes(angle_deg);
  return {dot(x, a.t), dot(x, a.n)};
}

GroundVelocity ground_components(const Vec3& x, const Vec3& v, double angle_deg) {
  if (x.x >= 0.0) return {v.x, v.z};
  const SlopeAxes a = slope_axes(angle_deg);
  return {dot(v, a.t), dot(v, a.n)};
}

VelocityField bin_velocity_field(const std::vector<FieldParticle>& ps, const FieldGrid& g) {
  VelocityField f;
  f.n_s = std::max(1, static_cast<int>(std::ceil((g.s_max_m - g.s_min_m) / g.cell_m - 1e-9)));
  f.n_h = std::max(1, static_cast<int>(std::ceil(g.h_max_m / g.cell_m - 1e-9)));
  const std::size_t n = static_cast<std::size_t>(f.n_s) * static_cast<std::size_t>(f.n_h);
  f.count.assign(n, 0);
  f.mass_kg.assign(n, 0.0);
  f.v_s_mps.assign(n, 0.0);
  f.v_h_mps.assign(n, 0.0);
  f.speed_mps.assign(n, 0.0);
  f.solid_fraction.assign(n, 0.0);
  std::vector<double> volume(n, 0.0);
  for (const FieldParticle& p : ps) {
    if (!(p.centre_m.y >= g.y_min_m && p.centre_m.y < g.y_max_m)) continue;
    const GroundCoordinates c = ground_coordinates(p.centre_m, g.slope_angle_deg);
    const double fs = std::floor((c.s_m - g.s_min_m) / g.cell_m), fh = std::floor(c.h_m / g.cell_m);
    if (!(fs >= 0.0 && fs < f.n_s && fh >= 0.0 && fh < f.n_h)) {
      ++f.outside;
      continue;
    }
    const std::size_t k = static_cast<std::size_t>(fs) * static_cast<std::size_t>(f.n_h) + static_cast<std::size_t>(fh);
    const GroundVelocity v = ground_components(p.centre_m, p.velocity_mps, g.slope_angle_deg);
    ++f.count[k];
    f.mass_kg[k] += p.mass_kg;
    f.v_s_mps[k] += p.mass_kg * v.s_mps;
    f.v_h_mps[k] += p.mass_kg * v.h_mps;
    f.speed_mps[k] += p.mass_kg * norm(p.velocity_mps);
    volume[k] += p.volume_m3;
  }
  const double depth = g.y_max_m - g.y_min_m;
  for (std::size_t k = 0; k < n; ++k) {
    if (f.mass_kg[k] > 0.0) {
      f.v_s_mps[k] /= f.mass_kg[k];
      f.v_h_mps[k] /= f.mass_kg[k];
      f.speed_mps[k] /= f.mass_kg[k];
    }
    f.solid_fraction[k] = std::isfinite(depth) && depth > 0.0 ? volume[k] / (g.cell_m * g.cell_m * depth) : 0.0;
  }
  return f;
}

FlowFront measure_front(const std::vector<FieldParticle>& ps, double angle_deg, double gap_m,
                        const std::vector<double>& stations_s_m, double bin_m) {
  FlowFront f;
  f.thickness_m.assign(stations_s_m.size(), 0.0);
  if (ps.empty()) return f;
  struct At {
    double s, h, m;
  };
  std::vector<At> at;
  at.reserve(ps.size());
  double mass = 0.0;
  for (const FieldParticle& p : ps) {
    const GroundCoordinates c = ground_coordinates(p.centre_m, angle_deg);
    at.push_back({c.s_m, c.h_m, p.mass_kg});
    mass += p.mass_kg;
  }
  std::stable_sort(at.begin(), at.end(), [](const At& a, const At& b) { return a.s < b.s; });
  f.farthest_s_m = at.back().s;
  std::size_t k = 0;  // the particle at the median of the mass along s
  double below = at[0].m;
  while (k + 1 < at.size() && below < 0.5 * mass) below += at[++k].m;
  while (k + 1 < at.size() && at[k + 1].s - at[k].s <= gap_m) ++k;
  f.mass_front_s_m = at[k].s;
  for (std::size_t q = 0; q < stations_s_m.size(); ++q) {  // the particles within half a bin, by s
    auto it = std::lower_bound(at.begin(), at.end(), stations_s_m[q] - 0.5 * bin_m,
                               [](const At& a, double v) { return a.s < v; });
    for (; it != at.end() && it->s <= stations_s_m[q] + 0.5 * bin_m; ++it)
      f.thickness_m[q] = std::max(f.thickness_m[q], it->h);
  }
  return f;
}

}  // namespace talus
