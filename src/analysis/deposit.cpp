#include "analysis/deposit.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

namespace talus {

DepositResult analyse_deposit(const std::vector<DepositParticle>& ps, const DepositConfig& cfg) {
  DepositResult r;
  const double th = cfg.slope_angle_deg * std::numbers::pi / 180.0;
  const Vec3 slope_normal{std::sin(th), 0.0, std::cos(th)};
  // Height above the ground under a point: the floor for x >= 0, the slope above the toe.
  auto height = [&](const Vec3& p) { return p.x >= 0.0 ? p.z : dot(p, slope_normal); };
  double m = 0, md = 0;
  for (const DepositParticle& p : ps) {
    m += p.mass_kg;
    md += p.mass_kg * p.equivalent_diameter_m;
    (p.centre_m.x < 0.0 ? r.mass_on_slope_kg : r.mass_on_floor_kg) += p.mass_kg;
  }
  r.particle_size_m = m > 0 ? md / m : 0.0;
  const double d = r.particle_size_m;
  const int nx = std::max(1, static_cast<int>(std::ceil((cfg.x_max_m - cfg.x_min_m) / cfg.bin_m - 1e-9)));
  const int ny = std::max(1, static_cast<int>(std::ceil(cfg.width_m / cfg.bin_m - 1e-9)));
  const double by = cfg.width_m / ny;
  std::vector<std::vector<double>> top(nx, std::vector<double>(ny, 0.0));
  for (const DepositParticle& p : ps) {
    if (p.speed_mps >= cfg.rest_speed_mps) continue;
    ++r.particles_at_rest;
    for (const auto& [c, rad] : p.spheres) {
      const double front = c.x + rad;
      if (!r.max_runout_m || front > *r.max_runout_m) r.max_runout_m = front;
      const int ix = static_cast<int>(std::floor((c.x - cfg.x_min_m) / cfg.bin_m));
      const int iy = static_cast<int>(std::floor((c.y + 0.5 * cfg.width_m) / by));
      if (ix < 0 || ix >= nx) continue;
      const int jy = std::clamp(iy, 0, ny - 1);
      top[ix][jy] = std::max(top[ix][jy], height(c) + rad);
    }
  }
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
    if (r.mean_layers[i] >= cfg.layers_threshold && (thickest < 0 || r.mean_layers[i] > r.mean_layers[thickest]))
      thickest = i;
  }
  if (thickest >= 0) {
    int lo = thickest, hi = thickest;
    while (lo > 0 && r.mean_layers[lo - 1] >= cfg.layers_threshold) --lo;
    while (hi + 1 < nx && r.mean_layers[hi + 1] >= cfg.layers_threshold) ++hi;
    r.runout_m = cfg.x_min_m + (hi + 1) * cfg.bin_m;
    const double x0 = cfg.x_min_m + lo * cfg.bin_m, x1 = *r.runout_m;
    for (const DepositParticle& p : ps)
      if (p.centre_m.x >= x0 && p.centre_m.x < x1) r.deposit_mass_kg += p.mass_kg;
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
