#pragma once
// Time-step safety (LIGGGHTS' fix check/timestep/gran): the Rayleigh wave step of the smallest
// particle and the Hertz contact time at the highest expected impact speed.
#include <string>
#include <vector>

#include "contact/material.hpp"
#include "particles/particles.hpp"

namespace talus {

/// Δt_R = π r sqrt(ρ/G) / (0.1631 ν + 0.8766).
double rayleigh_time_s(double radius_m, const Material& m);

struct TimestepReport {
  double dt_s = 0, rayleigh_s = 0, hertz_s = 0, speed_mps = 0, radius_m = 0;
  std::string speed_source;  ///< where speed_mps came from, for the messages
  double largest_accepted_dt_s = 0, recommended_dt_s = 0;
  bool refuse = false;
  std::vector<std::string> warnings;
  std::string summary() const;
};

/// Warns above 20 % of the Rayleigh step or 1/50 of the Hertz time; refuses above the Rayleigh
/// step or 1/10 of the Hertz time (a contact resolved in fewer than ten steps).
TimestepReport check_timestep(double dt_s, double speed_mps, const Particles& p,
                              const MaterialTable& m, const std::string& speed_source = "given");

}  // namespace talus
