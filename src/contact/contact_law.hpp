#pragma once
// The contract every contact law fulfils. Geometry kernels (sphere-sphere, sphere-wall) fill
// ContactGeometry and ContactKinematics; the law turns them into a force. A law never knows
// whether its partner is a wall: a wall is a partner of infinite mass and radius.
#include <cmath>
#include <concepts>

#include "contact/material.hpp"
#include "core/vec3.hpp"

namespace talus {

struct ContactGeometry {
  Vec3 normal;          ///< unit, from the partner towards particle i
  double overlap_m;     ///< δ > 0 when touching
  double r_eff_m;       ///< R* (a wall: R_i)
  double m_eff_kg;      ///< m* (a wall: m_i)
};

struct ContactKinematics {
  Vec3 v_rel;  ///< velocity of i relative to the partner at the contact point, m/s
  Vec3 w_rel;  ///< ω_i − ω_partner, rad/s (rolling resistance)
};

struct ContactResult {
  Vec3 force;   ///< force on i, N (the partner gets −force)
  Vec3 torque;  ///< torque on i beyond the lever-arm torque (rolling resistance), N·m
};

/// Per-contact state carried between steps: the elastic tangential displacement, m.
/// Trivially copyable so contact lists can be moved, sorted, checkpointed and sent to a GPU.
using TangentialHistory = Vec3;

template <class L>
concept ContactLaw = requires(const L& law, const typename L::Pair& pair, const MaterialPair& mp,
                              const ContactGeometry& g, const ContactKinematics& k,
                              TangentialHistory& h, double dt) {
  typename L::Pair;
  { L::make_pair(mp) } -> std::same_as<typename L::Pair>;
  { law.evaluate(g, k, pair, h, dt) } -> std::same_as<ContactResult>;
  { law.normal_energy(g, pair) } -> std::same_as<double>;
  { L::name() } -> std::convertible_to<const char*>;
};

/// LIGGGHTS' tangential spring update, shared by laws with a history spring: rotate the
/// stored displacement into the current tangent plane keeping its length (the contact turned
/// since the last step), then add this step's tangential slip.
inline void advance_tangential_history(TangentialHistory& h, const Vec3& n, const Vec3& vt,
                                       double dt) {
  const double hn = dot(h, n);
  if (hn != 0.0) {
    const double old2 = norm2(h);
    h -= hn * n;
    const double new2 = norm2(h);
    if (new2 > 0.0) h *= std::sqrt(old2 / new2);
  }
  h += vt * dt;
}

/// Coulomb's limit on the tangential spring force ft = −k_t h: when |ft| exceeds μ |F_n| the
/// contact slides, and force and spring are rescaled to the limit. Returns true when sliding.
inline bool cap_at_coulomb_limit(Vec3& ft, TangentialHistory& h, double friction, double fn) {
  const double ft2 = norm2(ft);
  const double limit = friction * std::fabs(fn);
  if (ft2 <= limit * limit) return false;
  const double ratio = limit / std::sqrt(ft2);
  ft *= ratio;
  h *= ratio;
  return true;
}

/// Constant directional torque ("cdt"): magnitude μ_r F_n,elastic R*, opposing the rolling part
/// (tangential to the contact) of the relative angular velocity; twisting is not resisted.
inline Vec3 rolling_resistance_cdt(double mu_r, double fn_elastic, const ContactGeometry& g,
                                   const Vec3& w_rel) {
  if (mu_r <= 0.0) return {};
  const Vec3 wr = w_rel - dot(w_rel, g.normal) * g.normal;
  const double m = norm(wr);
  if (m <= 0.0) return {};
  return wr * (-mu_r * fn_elastic * g.r_eff_m / m);
}

}  // namespace talus
