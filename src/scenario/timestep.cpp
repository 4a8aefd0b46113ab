#include "scenario/timestep.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "contact/hertz_theory.hpp"

namespace talus {

double rayleigh_time_s(double r, const Material& m) {
  return std::numbers::pi * r * std::sqrt(m.density_kgpm3 / m.shear_modulus_pa()) /
         (0.1631 * m.poisson_ratio + 0.8766);
}

TimestepReport check_timestep(double dt, double speed, const Particles& p, const MaterialTable& mt,
                              const std::string& speed_source) {
  TimestepReport r;
  r.speed_source = speed_source;
  r.dt_s = dt;
  r.speed_mps = speed;
  r.rayleigh_s = r.hertz_s = std::numeric_limits<double>::infinity();
  for (std::size_t k = 0; k < p.size(); ++k) {
    const Material& m = mt.material(p.material[k]);
    const double tr = rayleigh_time_s(p.radius[k], m);
    if (tr < r.rayleigh_s) {
      r.rayleigh_s = tr;
      r.radius_m = p.radius[k];
    }
  }
  // Hertz time: the lightest particle of each material against its stiffest partner, as a pair
  // of equals (R*/2, m*/2) and against a wall (R*, m*) — the shorter counts.
  for (std::uint16_t a = 0; a < mt.size(); ++a) {
    double rmin = 0, mmin = 0;
    bool any = false;
    for (std::size_t k = 0; k < p.size(); ++k)
      if (p.material[k] == a && (!any || p.mass[k] < mmin)) {
        rmin = p.radius[k];
        mmin = p.mass[k];
        any = true;
      }
    if (!any) continue;
    for (std::uint16_t b = 0; b < mt.size(); ++b) {
      if (!mt.has_pair(a, b)) continue;
      const double e = mt.pair(a, b).e_eff_pa;
      r.hertz_s = std::min({r.hertz_s, hertz_contact_time_s(mmin / 2, rmin / 2, e, speed),
                            hertz_contact_time_s(mmin, rmin, e, speed)});
    }
  }
  if (!std::isfinite(r.rayleigh_s)) return r;  // no particles
  r.largest_accepted_dt_s = std::min(r.rayleigh_s, r.hertz_s / 10.0);
  r.recommended_dt_s = std::min(0.2 * r.rayleigh_s, r.hertz_s / 50.0);
  r.refuse = dt > r.largest_accepted_dt_s;
  if (!r.refuse && dt > 0.2 * r.rayleigh_s)
    r.warnings.push_back(fmt::format("time.dt_s = {:.3g} s is {:.0f} % of the Rayleigh step {:.3g} s "
                                     "(radius {:.4g} m); above 20 % results are unreliable, use dt <= {:.3g} s",
                                     dt, 100 * dt / r.rayleigh_s, r.rayleigh_s, r.radius_m, r.recommended_dt_s));
  if (!r.refuse && dt > r.hertz_s / 50.0)
    r.warnings.push_back(fmt::format("time.dt_s = {:.3g} s resolves the Hertz contact time {:.3g} s "
                                     "(at {:.3g} m/s: {}) in only {:.0f} steps; use dt <= {:.3g} s",
                                     dt, r.hertz_s, speed, speed_source, r.hertz_s / dt, r.recommended_dt_s));
  return r;
}

std::string TimestepReport::summary() const {
  return fmt::format("dt = {:.3g} s: {:.1f} % of the Rayleigh step {:.3g} s (radius {:.4g} m), "
                     "1/{:.0f} of the Hertz contact time {:.3g} s at {:.3g} m/s ({})",
                     dt_s, 100 * dt_s / rayleigh_s, rayleigh_s, radius_m, hertz_s / dt_s, hertz_s,
                     speed_mps, speed_source);
}

}  // namespace talus
