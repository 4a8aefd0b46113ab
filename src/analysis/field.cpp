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

int FieldGrid::n_s() const { return std::max(1, static_cast<int>(std::ceil((s_max_m - s_min_m) / cell_m - 1e-9))); }
int FieldGrid::n_b() const { return std::max(1, static_cast<int>(std::ceil((b_max_m - b_min_m) / cell_m - 1e-9))); }

namespace {

// The cell of a point (s, second coordinate) on the grid, or -1 when off it.
std::ptrdiff_t cell_of(const FieldGrid& g, double s, double b) {
  const double fs = std::floor((s - g.s_min_m) / g.cell_m), fb = std::floor((b - g.b_min_m) / g.cell_m);
  if (!(fs >= 0.0 && fs < g.n_s() && fb >= 0.0 && fb < g.n_b())) return -1;
  return static_cast<std::ptrdiff_t>(fs) * g.n_b() + static_cast<std::ptrdiff_t>(fb);
}

bool top(const FieldGrid& g) { return g.view == FieldGrid::View::kTop; }

}  // namespace

VelocityField bin_velocity_field(const std::vector<FieldParticle>& ps, const FieldGrid& g) {
  VelocityField f;
  f.n_s = g.n_s();
  f.n_h = g.n_b();
  const std::size_t n = static_cast<std::size_t>(f.n_s) * static_cast<std::size_t>(f.n_h);
  f.count.assign(n, 0);
  f.mass_kg.assign(n, 0.0);
  f.v_s_mps.assign(n, 0.0);
  f.v_h_mps.assign(n, 0.0);
  f.speed_mps.assign(n, 0.0);
  f.solid_fraction.assign(n, 0.0);
  std::vector<double> volume(n, 0.0);
  for (const FieldParticle& p : ps) {
    if (!top(g) && !(p.centre_m.y >= g.y_min_m && p.centre_m.y < g.y_max_m)) continue;
    const GroundCoordinates c = ground_coordinates(p.centre_m, g.slope_angle_deg);
    const std::ptrdiff_t kk = cell_of(g, c.s_m, top(g) ? p.centre_m.y : c.h_m);
    if (kk < 0) {
      ++f.outside;
      continue;
    }
    const auto k = static_cast<std::size_t>(kk);
    const GroundVelocity v = ground_components(p.centre_m, p.velocity_mps, g.slope_angle_deg);
    ++f.count[k];
    f.mass_kg[k] += p.mass_kg;
    f.v_s_mps[k] += p.mass_kg * v.s_mps;
    f.v_h_mps[k] += p.mass_kg * (top(g) ? p.velocity_mps.y : v.h_mps);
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
    if (top(g)) f.solid_fraction[k] = volume[k] / (g.cell_m * g.cell_m);
    else f.solid_fraction[k] = std::isfinite(depth) && depth > 0.0 ? volume[k] / (g.cell_m * g.cell_m * depth) : 0.0;
  }
  return f;
}

ForceField bin_contact_forces(const std::vector<FieldContact>& cs, const FieldGrid& g) {
  ForceField f;
  f.n_s = g.n_s();
  f.n_h = g.n_b();
  const std::size_t n = static_cast<std::size_t>(f.n_s) * static_cast<std::size_t>(f.n_h);
  f.count.assign(n, 0);
  f.fn_mean_n.assign(n, 0.0);
  f.fn_max_n.assign(n, 0.0);
  for (int k = 1; k < f.n_s; ++k) f.section_s_m.push_back(g.s_min_m + k * g.cell_m);
  f.thrust_npm.assign(f.section_s_m.size(), 0.0);
  const double depth = g.y_max_m - g.y_min_m;
  const bool per_width = !top(g) && std::isfinite(depth) && depth > 0.0;
  for (const FieldContact& c : cs) {
    if (!top(g) && !(c.point_m.y >= g.y_min_m && c.point_m.y < g.y_max_m)) continue;
    const GroundCoordinates at = ground_coordinates(c.point_m, g.slope_angle_deg);
    const double fn = dot(c.force_n, c.normal);
    const std::ptrdiff_t k = cell_of(g, at.s_m, top(g) ? c.point_m.y : at.h_m);
    if (k >= 0) {
      ++f.count[static_cast<std::size_t>(k)];
      f.fn_mean_n[static_cast<std::size_t>(k)] += fn;
      f.fn_max_n[static_cast<std::size_t>(k)] = std::max(f.fn_max_n[static_cast<std::size_t>(k)], fn);
    }
    if (c.wall || !per_width) continue;
    const double si = ground_coordinates(c.centre_i_m, g.slope_angle_deg).s_m;
    const double sj = ground_coordinates(c.centre_j_m, g.slope_angle_deg).s_m;
    if (si == sj) continue;
    // Upstream partner u pushes downstream partner d with the force on d: −force if i is upstream.
    const Vec3 on_down = si < sj ? -1.0 * c.force_n : c.force_n;
    const double lo = std::min(si, sj), hi = std::max(si, sj);
    const int k0 = std::max(1, static_cast<int>(std::floor((lo - g.s_min_m) / g.cell_m)) + 1);
    const int k1 = std::min(f.n_s - 1, static_cast<int>(std::floor((hi - g.s_min_m) / g.cell_m)));
    for (int q = k0; q <= k1; ++q) {
      const double sq = f.section_s_m[static_cast<std::size_t>(q - 1)];
      if (!(lo < sq && sq <= hi)) continue;
      // The ground's direction at the section: along the slope upstream of the toe, x beyond.
      const GroundVelocity along = ground_components({sq < 0.0 ? -1.0 : 1.0, 0.0, 0.0}, on_down, g.slope_angle_deg);
      f.thrust_npm[static_cast<std::size_t>(q - 1)] += along.s_mps / depth;
    }
  }
  for (std::size_t k = 0; k < n; ++k)
    if (f.count[k]) f.fn_mean_n[k] /= f.count[k];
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
