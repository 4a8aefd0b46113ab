#include "analysis/deposit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>

namespace talus {

TerrainHeight::TerrainHeight(const TriangleMesh& m, double cell) : m_(m), cell_(cell) {
  Vec3 lo{1e300, 1e300, 0}, hi{-1e300, -1e300, 0};
  for (const Vec3& v : m.vertices) lo = cmin(lo, v), hi = cmax(hi, v);
  x0_ = lo.x, y0_ = lo.y;
  nx_ = std::max(1, static_cast<int>((hi.x - lo.x) / cell) + 1);
  ny_ = std::max(1, static_cast<int>((hi.y - lo.y) / cell) + 1);
  bins_.assign(static_cast<std::size_t>(nx_) * ny_, {});
  for (std::uint32_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    double a0 = 1e300, a1 = -1e300, b0 = 1e300, b1 = -1e300;
    for (auto v : tri) {
      a0 = std::min(a0, m.vertices[v].x), a1 = std::max(a1, m.vertices[v].x);
      b0 = std::min(b0, m.vertices[v].y), b1 = std::max(b1, m.vertices[v].y);
    }
    for (int i = static_cast<int>((a0 - x0_) / cell); i <= std::min(nx_ - 1, static_cast<int>((a1 - x0_) / cell)); ++i)
      for (int j = static_cast<int>((b0 - y0_) / cell); j <= std::min(ny_ - 1, static_cast<int>((b1 - y0_) / cell)); ++j)
        bins_[static_cast<std::size_t>(i) * ny_ + j].push_back(t);
  }
}

double TerrainHeight::at(double x, double y) const {
  const int i = static_cast<int>(std::floor((x - x0_) / cell_)), j = static_cast<int>(std::floor((y - y0_) / cell_));
  double best = -std::numeric_limits<double>::infinity();
  if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return best;
  for (std::uint32_t t : bins_[static_cast<std::size_t>(i) * ny_ + j]) {
    const Vec3 &a = m_.vertices[m_.triangles[t][0]], &b = m_.vertices[m_.triangles[t][1]],
               &c = m_.vertices[m_.triangles[t][2]];
    // Barycentric coordinates in plan view.
    const double det = (b.y - c.y) * (a.x - c.x) + (c.x - b.x) * (a.y - c.y);
    if (std::fabs(det) < 1e-300) continue;  // vertical triangle
    const double l1 = ((b.y - c.y) * (x - c.x) + (c.x - b.x) * (y - c.y)) / det;
    const double l2 = ((c.y - a.y) * (x - c.x) + (a.x - c.x) * (y - c.y)) / det;
    const double l3 = 1.0 - l1 - l2;
    const double eps = -1e-12;
    if (l1 < eps || l2 < eps || l3 < eps) continue;
    best = std::max(best, l1 * a.z + l2 * b.z + l3 * c.z);
  }
  return best;
}

namespace {
// Plan-view position along a polyline: arc length at the closest point and the signed offset.
struct LineCoords {
  double s, lateral;
};
LineCoords along(const std::vector<Vec3>& line, double x, double y) {
  LineCoords best{0, 0};
  double best_d2 = std::numeric_limits<double>::infinity(), s0 = 0;
  for (std::size_t k = 0; k + 1 < line.size(); ++k) {
    const double ax = line[k].x, ay = line[k].y, ex = line[k + 1].x - ax, ey = line[k + 1].y - ay;
    const double len2 = ex * ex + ey * ey, len = std::sqrt(len2);
    const double t = len2 > 0 ? std::clamp(((x - ax) * ex + (y - ay) * ey) / len2, 0.0, 1.0) : 0.0;
    const double px = ax + t * ex - x, py = ay + t * ey - y;
    const double d2 = px * px + py * py;
    if (d2 < best_d2) {
      best_d2 = d2;
      const double cr = len > 0 ? (ex * (y - ay) - ey * (x - ax)) / len : 0.0;  // > 0: left of the flow
      best = {s0 + t * len, cr};
    }
    s0 += len;
  }
  return best;
}
}  // namespace

DepositResult analyse_deposit(const std::vector<DepositParticle>& ps, const DepositConfig& cfg) {
  DepositResult r;
  const double th = cfg.slope_angle_deg * std::numbers::pi / 180.0;
  const Vec3 slope_normal{std::sin(th), 0.0, std::cos(th)};
  const bool line = cfg.flow.points_m.size() >= 2;
  std::optional<TerrainHeight> terrain;
  if (line && cfg.flow.terrain) terrain.emplace(*cfg.flow.terrain, std::max(cfg.bin_m, 0.01));
  const double s_toe = line ? along(cfg.flow.points_m, cfg.flow.toe_m.x, cfg.flow.toe_m.y).s : 0.0;
  // (along, across, height above the ground) of a point: the flume's x, y and height above
  // the floor (x >= 0) or normal to the slope; or the flow line's coordinates over the terrain.
  auto frame = [&](const Vec3& p) -> Vec3 {
    if (!line) return {p.x, p.y, p.x >= 0.0 ? p.z : dot(p, slope_normal)};
    const LineCoords c = along(cfg.flow.points_m, p.x, p.y);
    const double g = terrain ? terrain->at(p.x, p.y) : 0.0;
    return {c.s - s_toe, c.lateral, std::isfinite(g) ? p.z - g : 0.0};
  };
  double m = 0, md = 0;
  for (const DepositParticle& p : ps) {
    m += p.mass_kg;
    md += p.mass_kg * p.equivalent_diameter_m;
    (frame(p.centre_m).x < 0.0 ? r.mass_on_slope_kg : r.mass_on_floor_kg) += p.mass_kg;
  }
  r.particle_size_m = m > 0 ? md / m : 0.0;
  const double d = r.particle_size_m;
  const int nx = std::max(1, static_cast<int>(std::ceil((cfg.x_max_m - cfg.x_min_m) / cfg.bin_m - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil(cfg.width_m / cfg.bin_m - 1e-9)));
  const double by = cfg.width_m / ny;
  std::vector<std::vector<double>> top(nx, std::vector<double>(ny, 0.0));
  double floor_m = 0, floor_mx = 0;
  for (const DepositParticle& p : ps) {
    if (p.speed_mps >= cfg.rest_speed_mps) continue;
    ++r.particles_at_rest;
    if (const double x = frame(p.centre_m).x; x >= 0.0) floor_m += p.mass_kg, floor_mx += p.mass_kg * x;
    for (const auto& [c0, rad] : p.spheres) {
      const Vec3 c = frame(c0);
      const double front = c.x + rad;
      if (!r.max_runout_m || front > *r.max_runout_m) r.max_runout_m = front;
      const int ix = static_cast<int>(std::floor((c.x - cfg.x_min_m) / cfg.bin_m));
      const int iy = static_cast<int>(std::floor((c.y + 0.5 * cfg.width_m) / by));
      if (ix < 0 || ix >= nx) continue;
      const int jy = std::clamp(iy, 0, ny - 1);
      top[ix][jy] = std::max(top[ix][jy], c.z + rad);
    }
  }
  if (floor_m > 0) r.floor_centroid_m = floor_mx / floor_m;
  r.x_m.resize(nx);
  r.y_m.resize(ny);
  for (int j = 0; j < ny; ++j) r.y_m[j] = -0.5 * cfg.width_m + (j + 0.5) * by;
  r.map_layers.assign(nx, std::vector<double>(ny, 0.0));
  r.mean_layers.assign(nx, 0.0);
  r.max_layers.assign(nx, 0.0);
  r.mean_height_m.assign(nx, 0.0);
  r.max_height_m.assign(nx, 0.0);
  int thickest = -1;
  for (int i = 0; i < nx; ++i) {
    r.x_m[i] = cfg.x_min_m + (i + 0.5) * cfg.bin_m;
    for (int j = 0; j < ny; ++j) {
      r.map_layers[i][j] = d > 0 ? top[i][j] / d : 0.0;
      r.mean_height_m[i] += top[i][j] / ny;
      r.max_height_m[i] = std::max(r.max_height_m[i], top[i][j]);
    }
    r.mean_layers[i] = d > 0 ? r.mean_height_m[i] / d : 0.0;
    r.max_layers[i] = d > 0 ? r.max_height_m[i] / d : 0.0;
    // Depositional where some cell across reaches the threshold; the thickest by y average.
    if (r.max_layers[i] >= cfg.layers_threshold && (thickest < 0 || r.mean_layers[i] > r.mean_layers[thickest]))
      thickest = i;
  }
  if (thickest >= 0) {
    int lo = thickest, hi = thickest;
    while (lo > 0 && r.max_layers[lo - 1] >= cfg.layers_threshold) --lo;
    while (hi + 1 < nx && r.max_layers[hi + 1] >= cfg.layers_threshold) ++hi;
    r.runout_m = cfg.x_min_m + (hi + 1) * cfg.bin_m;
    const double x0 = cfg.x_min_m + lo * cfg.bin_m, x1 = *r.runout_m;
    for (const DepositParticle& p : ps) {
      const double a = frame(p.centre_m).x;
      if (a >= x0 && a < x1) r.deposit_mass_kg += p.mass_kg;
    }
  }
  return r;
}

std::string deposition_profile_csv(const DepositResult& r) {
  std::string s = fmt::format(
      "# particle size d = {:.6g} m (mass-weighted mean equivalent diameter); layers = height / d\n"
      "x_m,mean_height_m,max_height_m,mean_layers,max_layers\n", r.particle_size_m);
  for (std::size_t i = 0; i < r.x_m.size(); ++i)
    s += fmt::format("{:.6g},{:.6g},{:.6g},{:.4g},{:.4g}\n", r.x_m[i], r.mean_height_m[i], r.max_height_m[i],
                     r.mean_layers[i], r.max_layers[i]);
  return s;
}

std::string deposition_map_csv(const DepositResult& r) {
  std::string s = "x_m,y_m,layers\n";
  for (std::size_t i = 0; i < r.x_m.size(); ++i)
    for (std::size_t j = 0; j < r.y_m.size(); ++j)
      s += fmt::format("{:.6g},{:.6g},{:.4g}\n", r.x_m[i], r.y_m[j], r.map_layers[i][j]);
  return s;
}

}  // namespace talus
