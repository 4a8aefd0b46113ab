#include "analysis/profile_compare.hpp"

#include <algorithm>
#include <cmath>

namespace talus {

double profile_height_at(const std::vector<double>& x_m, const std::vector<double>& h_m, double x) {
  if (x_m.empty() || x < x_m.front() || x > x_m.back()) return 0.0;
  const auto hi = std::upper_bound(x_m.begin(), x_m.end(), x);
  if (hi == x_m.end()) return h_m.back();
  const std::size_t j = static_cast<std::size_t>(hi - x_m.begin());
  if (j == 0) return h_m.front();
  const double t = (x - x_m[j - 1]) / (x_m[j] - x_m[j - 1]);
  return h_m[j - 1] + t * (h_m[j] - h_m[j - 1]);
}

ProfileAgreement compare_profiles(const std::vector<double>& sim_x_m, const std::vector<double>& sim_h_m,
                                  const std::vector<double>& meas_x_m, const std::vector<double>& meas_h_m) {
  ProfileAgreement a;
  if (meas_x_m.empty()) return a;
  double sq = 0.0;
  for (std::size_t i = 0; i < meas_x_m.size(); ++i) {
    const double d = profile_height_at(sim_x_m, sim_h_m, meas_x_m[i]) - meas_h_m[i];
    sq += d * d;
  }
  a.rmse_m = std::sqrt(sq / static_cast<double>(meas_x_m.size()));
  // Breakpoints of both (a step to zero at either end is a breakpoint on each side of it).
  std::vector<double> xs(sim_x_m);
  xs.insert(xs.end(), meas_x_m.begin(), meas_x_m.end());
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  // Just inside an interval both heights are linear; a profile's end makes its height jump to
  // zero, so each interval takes the heights at its ends from inside it.
  auto inside = [](const std::vector<double>& x, const std::vector<double>& h, double lo, double hi, double at) {
    if (x.empty() || hi <= x.front() || lo >= x.back()) return 0.0;
    return profile_height_at(x, h, at);
  };
  double lo_sum = 0.0, hi_sum = 0.0;
  for (std::size_t k = 0; k + 1 < xs.size(); ++k) {
    const double x0 = xs[k], x1 = xs[k + 1], w = x1 - x0;
    const double s0 = inside(sim_x_m, sim_h_m, x0, x1, x0), s1 = inside(sim_x_m, sim_h_m, x0, x1, x1);
    const double m0 = inside(meas_x_m, meas_h_m, x0, x1, x0), m1 = inside(meas_x_m, meas_h_m, x0, x1, x1);
    const double d0 = s0 - m0, d1 = s1 - m1;
    if (d0 * d1 < 0.0) {  // they cross inside: split there, each part has one order
      const double t = d0 / (d0 - d1);
      const double sc = s0 + t * (s1 - s0);
      const double wa = t * w, wb = (1.0 - t) * w;
      lo_sum += 0.5 * wa * (std::min(s0, m0) + sc) + 0.5 * wb * (sc + std::min(s1, m1));
      hi_sum += 0.5 * wa * (std::max(s0, m0) + sc) + 0.5 * wb * (sc + std::max(s1, m1));
    } else {
      lo_sum += 0.5 * w * (std::min(s0, m0) + std::min(s1, m1));
      hi_sum += 0.5 * w * (std::max(s0, m0) + std::max(s1, m1));
    }
  }
  a.overlap = hi_sum > 0.0 ? lo_sum / hi_sum : 1.0;
  return a;
}

}  // namespace talus
