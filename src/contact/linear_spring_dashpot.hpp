#pragma once
// The simplest law, kept as the documented example of how to add one (ARCHITECTURE.md):
// linear spring k_n with a dashpot chosen so a binary collision rebounds with restitution e,
// and a linear tangential spring k_t = (2/7) k_n... capped by Coulomb friction.
// Stiffness is derived from the material pair so no extra scenario key is needed:
// k_n = E* · stiffness_length_m (a contact of that size).
#include <cmath>
#include <numbers>

#include "contact/contact_law.hpp"

namespace talus {

struct LinearSpringDashpot {
  double stiffness_length_m = 0.01;

  struct Pair {
    double e_eff_pa, restitution, friction, rolling_friction;
  };
  static constexpr const char* name() { return "linear"; }
  static Pair make_pair(const MaterialPair& m) {
    return {m.e_eff_pa, m.restitution, m.friction, m.rolling_friction};
  }

  double normal_stiffness(const Pair& p) const { return p.e_eff_pa * stiffness_length_m; }

  double normal_energy(const ContactGeometry& g, const Pair& p) const {
    return 0.5 * normal_stiffness(p) * g.overlap_m * g.overlap_m;
  }

  ContactResult evaluate(const ContactGeometry& g, const ContactKinematics& k, const Pair& p,
                         TangentialHistory& h, double dt) const {
    const Vec3& n = g.normal;
    const double k_n = normal_stiffness(p);
    const double k_t = (2.0 / 7.0) * k_n;
    // Linear oscillator: e = exp(-ζπ/sqrt(1-ζ²)) inverted for the damping ratio ζ.
    const double l = std::log(p.restitution);
    const double zeta = -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
    const double gamma_n = 2.0 * zeta * std::sqrt(k_n * g.m_eff_kg);

    const double vn = dot(k.v_rel, n);
    const double fn_elastic = k_n * g.overlap_m;
    const double fn = fn_elastic - gamma_n * vn;
    const Vec3 vt = k.v_rel - vn * n;
    advance_tangential_history(h, n, vt, dt);
    Vec3 ft = h * (-k_t);
    cap_at_coulomb_limit(ft, h, p.friction, fn);
    return {fn * n + ft, rolling_resistance_cdt(p.rolling_friction, fn_elastic, g, k.w_rel)};
  }
};

static_assert(ContactLaw<LinearSpringDashpot>);

}  // namespace talus
