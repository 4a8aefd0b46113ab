#pragma once
// A simulated deposition profile against a measured one (a study's [[measured]], docs/studies.md):
// both are heights along the flow, x from the toe, piecewise linear between their points and
// zero beyond their ends.
#include <vector>

namespace talus {

struct ProfileAgreement {
  double rmse_m = 0.0;   ///< root mean square of simulated − measured height at the measured points
  double overlap = 0.0;  ///< the side-view deposit areas: ∫ min(h_sim, h_meas) dx / ∫ max(h_sim, h_meas) dx (1: the same)
};

/// Both profiles' x must increase. The overlap is integrated exactly (the two piecewise linear
/// heights split at every point of either and where they cross).
ProfileAgreement compare_profiles(const std::vector<double>& sim_x_m, const std::vector<double>& sim_h_m,
                                  const std::vector<double>& meas_x_m, const std::vector<double>& meas_h_m);

/// A piecewise linear height at x: zero outside [x.front(), x.back()].
double profile_height_at(const std::vector<double>& x_m, const std::vector<double>& h_m, double x);

}  // namespace talus
