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

/// The impact speed whose largest overlap is δ: the elastic energy (8/15) E* sqrt(R*) δ^(5/2)
/// as kinetic energy of m*, v = sqrt((16/15) E* sqrt(R*) δ^(5/2) / m*).
inline double hertz_impact_speed_mps(double m_eff_kg, double r_eff_m, double e_eff_pa, double overlap_m) {
  return std::sqrt(16.0 / 15.0 * e_eff_pa * std::sqrt(r_eff_m) * std::pow(overlap_m, 2.5) / m_eff_kg);
}

}  // namespace talus
