#include "contact/restitution.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <tuple>

namespace talus {

namespace {

struct State {
  double s, v;  // overlap and its rate (> 0 approaching), dimensionless
};

// The contact force continued smoothly to s ≤ 0 (the last step ends exactly at s = 0, where
// the linear law's damping still acts); floored: never pulling.
double force(NormalModel m, double c, bool floored, State x) {
  const double s = std::max(x.s, 0.0);
  const double f = std::pow(s, m.stiffness_exp) + c * std::pow(s, m.damping_exp) * x.v;
  return floored && f < 0.0 ? 0.0 : f;
}

State rk4(NormalModel m, double c, bool floored, State x, double h) {
  auto rate = [&](State y) { return State{y.v, -force(m, c, floored, y)}; };
  const State k1 = rate(x);
  const State k2 = rate({x.s + 0.5 * h * k1.s, x.v + 0.5 * h * k1.v});
  const State k3 = rate({x.s + 0.5 * h * k2.s, x.v + 0.5 * h * k2.v});
  const State k4 = rate({x.s + h * k3.s, x.v + h * k3.v});
  return {x.s + h / 6.0 * (k1.s + 2.0 * k2.s + 2.0 * k3.s + k4.s),
          x.v + h / 6.0 * (k1.v + 2.0 * k2.v + 2.0 * k3.v + k4.v)};
}

}  // namespace

double normal_restitution(NormalModel m, double c, bool floored) {
  // Impact speed 1 at zero overlap. The contact lasts about 3 (Hertz) or π (linear) time
  // units: steps of 1e-3, ramped up from 1e-9 at the start (Tsuji damping, c s^(1/4) v, is
  // not smooth at s = 0), and the last step cut to end where the overlap closes, keep the
  // relative error below 1e-5 (linear: 1e-10 against the closed form;
  // tests/contact/test_restitution.cpp).
  constexpr double kStep = 1e-3;
  State x{0.0, 1.0};
  double h = 1e-9;
  for (int k = 0; k < 1000000; ++k, h = std::min(2.0 * h, kStep)) {
    const State y = rk4(m, c, floored, x, h);
    if (y.s <= 0.0) {
      // The overlap closes within this step: find the step that ends at s = 0.
      double lo = 0.0, hi = h;
      for (int i = 0; i < 60; ++i) {
        const double mid = 0.5 * (lo + hi);
        (rk4(m, c, floored, x, mid).s > 0.0 ? lo : hi) = mid;
      }
      return -rk4(m, c, floored, x, hi).v;
    }
    // Floored: the force vanished while receding; the sphere flies free and keeps its speed.
    if (floored && y.v < 0.0 && force(m, c, false, y) <= 0.0) return -y.v;
    x = y;
  }
  return 0.0;  // still touching after 1000 time units: overdamped, at rest
}

double damping_for_restitution(NormalModel m, double e, bool floored) {
  if (e >= 1.0) return 0.0;
  static std::mutex mutex;
  static std::map<std::tuple<double, double, double, bool>, double> known;
  const auto key = std::make_tuple(m.stiffness_exp, m.damping_exp, e, floored);
  {
    const std::lock_guard<std::mutex> lock(mutex);
    if (auto it = known.find(key); it != known.end()) return it->second;
  }
  // The restitution falls monotonically with c: bracket, then regula falsi (Illinois) to
  // 1e-10 in e, about ten integrations. Below e = 1e-6 (c near 1000; e falls as 1/c²) the
  // rebound is none for any purpose, and stiffer damping than that would need smaller
  // steps: solved at 1e-6.
  const double target = std::max(e, 1e-6);
  auto f = [&](double c) { return normal_restitution(m, c, floored) - target; };
  double lo = 0.0, hi = 1.0, f_lo = 1.0 - target, f_hi = f(hi);
  while (f_hi > 0.0 && hi < 1e4) lo = hi, f_lo = f_hi, hi *= 2.0, f_hi = f(hi);
  double c = hi;
  int side = 0;
  for (int k = 0; k < 100 && std::fabs(f_hi - f_lo) > 0.0; ++k) {
    c = (lo * f_hi - hi * f_lo) / (f_hi - f_lo);
    const double fc = f(c);
    if (std::fabs(fc) < 1e-10) break;
    if (fc > 0.0) {
      lo = c, f_lo = fc;
      if (side == -1) f_hi *= 0.5;
      side = -1;
    } else {
      hi = c, f_hi = fc;
      if (side == 1) f_lo *= 0.5;
      side = 1;
    }
  }
  const std::lock_guard<std::mutex> lock(mutex);
  known.emplace(key, c);
  return c;
}

}  // namespace talus
