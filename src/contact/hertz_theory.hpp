#pragma once
// Hertz's closed forms for an elastic impact of approach speed v (Johnson, Contact Mechanics,
// 1985), what the time-step check and the overlap advice estimate with. The tests derive their
// own, as the theory they check the law against.
#include <cmath>

namespace talus {

/// Contact time, t_c = 2.868 (m*² / (R* E*² v))^(1/5).
inline double hertz_contact_time_s(double m_eff_kg, double r_eff_m, double e_eff_pa, double v_mps) {
  return 2.868 * std::pow(m_eff_kg * m_eff_kg / (r_eff_m * e_eff_pa * e_eff_pa * v_mps), 0.2);
}

/// Largest overlap, δ_max = (15 m* v² / (16 E* sqrt(R*)))^(2/5).
inline double hertz_max_overlap_m(double m_eff_kg, double r_eff_m, double e_eff_pa, double v_mps) {
  return std::pow(15.0 * m_eff_kg * v_mps * v_mps / (16.0 * e_eff_pa * std::sqrt(r_eff_m)), 0.4);
}

}  // namespace talus
