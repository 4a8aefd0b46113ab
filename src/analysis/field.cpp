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

}  // namespace talus
