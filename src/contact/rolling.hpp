#pragma once
// Rolling resistance models (physics.rolling_model): the torque a contact opposes to the
// rolling of its two surfaces on each other, beyond the lever-arm torque of the contact force.
// A model is a small value type; a law takes one as a template parameter
// (HertzMindlin<TangentialLiggghts, RollingEpsd>), so each model is its own instantiation with
// no branch per contact. One registry line each (contact/registry.hpp). docs/method.md,
// "Rolling resistance", says what each is and when to use it.
//
// The contract: name(); kHasHistory (the model keeps a spring per contact, RollingHistory,
// which the contact lists then carry like the tangential one: rebuilds, checkpoints, mesh
// patches); kUsesInertia (the pass fills RollingContact::inertia_kgm2); and
// torque<Form, kLanes>(contact, coefficients, history) → the torque on i (j gets its
// opposite), Form the law's tangential form (a form may ask for LIGGGHTS' conventions: cdt
// below), kLanes its select form for a block's lanes (contact/contact_block.hpp), which gives
// the branch form's bits (tests/contact/test_contact_block.cpp).
#include <cmath>

#include "core/vec3.hpp"

namespace talus {

/// Per-contact state of a rolling model with a spring: the elastic rolling torque it held at
/// the end of the last step, N·m, seen from i (the torque on i is its opposite). Antisymmetric
/// in i and j like the tangential spring.
using RollingHistory = Vec3;

/// A material pair's rolling coefficients (pairs[].rolling_*): μ_r (all models), the viscous
/// damping ratio η_r of epsd and epsd3's dashpot, and epsd3's stiffness factor c_k.
struct RollingPair {
  double friction = 0.0;
  double damping = 0.0;
  double stiffness = 0.0;
};

/// What a rolling model reads of one contact, filled by the contact pass.
struct RollingContact {
  Vec3 normal;          ///< unit, from the partner towards i
  Vec3 w_rel;           ///< ω_i − ω_partner, rad/s (a wall: as the tangential form defines it)
  double r_eff_m;       ///< R* (a wall: R_i)
  double inertia_kgm2;  ///< I_r for the dashpot (kUsesInertia models only)
  double k_n, k_t;      ///< the law's normal and tangential stiffness at this overlap, N/m
  double fn_elastic_n;  ///< the elastic normal force, N
  double fn_n;          ///< the total normal force (damping included, as the form gives it), N
  double dt_s;
};

/// The rolling part of ω_rel: its component along the normal (twist) removed.
[[gnu::always_inline]] inline Vec3 rolling_part(const Vec3& w_rel, const Vec3& n) {
  return w_rel - dot(w_rel, n) * n;
}

/// The dashpot inertias LIGGGHTS' epsd models use (3D): 1.4 m r² for a sphere on a wall, and
/// for a pair 1.4 times the reduced (m_i r_i²)(m_j r_j²) / (m_i r_i² + m_j r_j²), with each
/// sphere's mass as contacts see it (a clump sphere's is its body's).
inline double rolling_inertia_wall(double m, double r) { return 1.4 * m * r * r; }
inline double rolling_inertia_pair(double mi, double ri, double mj, double rj) {
  const double a = mi * ri * ri, b = mj * rj * rj;
  return 1.4 * a * b / (a + b);
}

/// Constant directional torque ("cdt", the default): magnitude μ_r F_n,elastic R*, opposing
/// the rolling part of the relative angular velocity; twisting is not resisted. No spring: the
/// torque flips with the rolling direction, so it holds a sphere on a slope below its rolling
/// threshold only by chattering about ω = 0 (epsd's spring holds it still). Under a form with
/// kCdtAlongFullSpin (liggghts), LIGGGHTS' rolling_model_cdt: the torque μ_r F_n R* along the
/// whole ω_rel, twist included, and then its normal part removed, so a twisting contact
/// resists rolling by |ω_t| / |ω| less.
struct RollingCdt {
  static constexpr const char* name() { return "cdt"; }
  static constexpr bool kHasHistory = false;
  static constexpr bool kUsesInertia = false;
  template <class Form, bool kLanes = false>
  [[gnu::always_inline]] static Vec3 torque(const RollingContact& c, const RollingPair& p, RollingHistory&) {
    if constexpr (kLanes) {
      // Every branch below as a select; the negated tests keep a NaN on the scalar path's side.
      const bool on = !(p.friction <= 0.0);
      if constexpr (Form::kCdtAlongFullSpin) {
        const double m = norm(c.w_rel);
        const bool spins = !(m <= 0.0);
        const Vec3 t = -rolling_part(c.w_rel * (p.friction * c.fn_elastic_n * c.r_eff_m / (spins ? m : 1.0)), c.normal);
        return select(on && spins, t, Vec3{});
      } else {
        const Vec3 wr = rolling_part(c.w_rel, c.normal);
        const double m = norm(wr);
        const bool rolls = !(m <= 0.0);
        const Vec3 t = wr * (-p.friction * c.fn_elastic_n * c.r_eff_m / (rolls ? m : 1.0));
        return select(on && rolls, t, Vec3{});
      }
    } else {
      if (p.friction <= 0.0) return {};
      if constexpr (Form::kCdtAlongFullSpin) {
        const double m = norm(c.w_rel);
        if (m <= 0.0) return {};
        return -rolling_part(c.w_rel * (p.friction * c.fn_elastic_n * c.r_eff_m / m), c.normal);
      }
      const Vec3 wr = rolling_part(c.w_rel, c.normal);
      const double m = norm(wr);
      if (m <= 0.0) return {};
      return wr * (-p.friction * c.fn_elastic_n * c.r_eff_m / m);
    }
  }
};

/// The elastic-plastic spring (and dashpot) the epsd models share, as LIGGGHTS' rolling_model_
/// epsd*.h compute it: the spring torque M += k_r ω_t dt (not rotated with the contact), capped
/// at M_max = |F_n| R* μ_r (full mobilisation: the spring keeps the capped torque); below the cap
/// a dashpot C_r ω_t is added (C_r = 0: none), which never enters the spring.
template <bool kLanes = false>
[[gnu::always_inline]] inline Vec3 elastic_plastic_rolling_torque(const RollingContact& c, double k_r, double mu_r,
                                                                 double c_r_per_sqrt, RollingHistory& h) {
  const Vec3 wt = rolling_part(c.w_rel, c.normal);
  Vec3 m = h + wt * (c.dt_s * k_r);
  const double mag = norm(m);
  const double m_max = std::fabs(c.fn_n) * c.r_eff_m * mu_r;
  if constexpr (kLanes) {
    const bool capped = mag > m_max;
    const Vec3 at_cap = m * (m_max / (capped ? mag : 1.0));
    const Vec3 damped = m + wt * (c_r_per_sqrt * std::sqrt(c.inertia_kgm2 * k_r));
    h = select(capped, at_cap, m);
    return -select(capped, at_cap, c_r_per_sqrt > 0.0 ? damped : m);
  } else {
    if (mag > m_max) {
      m *= m_max / mag;
      h = m;
      return -m;
    }
    h = m;
    if (c_r_per_sqrt > 0.0) m += wt * (c_r_per_sqrt * std::sqrt(c.inertia_kgm2 * k_r));
    return -m;
  }
}

/// "epsd" (Iwashita & Oda 1998, Ai et al. 2011's model A/C): k_r = 2.25 k_n μ_r² R*², viscous
/// damping C_r = 2 η_r sqrt(I_r k_r) below the cap.
struct RollingEpsd {
  static constexpr const char* name() { return "epsd"; }
  static constexpr bool kHasHistory = true;
  static constexpr bool kUsesInertia = true;
  template <class Form, bool kLanes = false>
  [[gnu::always_inline]] static Vec3 torque(const RollingContact& c, const RollingPair& p, RollingHistory& h) {
    const double k_r = 2.25 * c.k_n * p.friction * p.friction * c.r_eff_m * c.r_eff_m;
    return elastic_plastic_rolling_torque<kLanes>(c, k_r, p.friction, 2.0 * p.damping, h);
  }
};

/// "epsd2" (Wensrich & Katterfeld 2012): k_r = k_t R*², no dashpot.
struct RollingEpsd2 {
  static constexpr const char* name() { return "epsd2"; }
  static constexpr bool kHasHistory = true;
  static constexpr bool kUsesInertia = false;
  template <class Form, bool kLanes = false>
  [[gnu::always_inline]] static Vec3 torque(const RollingContact& c, const RollingPair& p, RollingHistory& h) {
    const double k_r = c.k_t * c.r_eff_m * c.r_eff_m;
    return elastic_plastic_rolling_torque<kLanes>(c, k_r, p.friction, 0.0, h);
  }
};

/// "epsd3": epsd with the stiffness factor a parameter, k_r = c_k k_n μ_r² R*²
/// (pairs[].rolling_stiffness; 2.25 is epsd).
struct RollingEpsd3 {
  static constexpr const char* name() { return "epsd3"; }
  static constexpr bool kHasHistory = true;
  static constexpr bool kUsesInertia = true;
  template <class Form, bool kLanes = false>
  [[gnu::always_inline]] static Vec3 torque(const RollingContact& c, const RollingPair& p, RollingHistory& h) {
    const double k_r = p.stiffness * c.k_n * p.friction * p.friction * c.r_eff_m * c.r_eff_m;
    return elastic_plastic_rolling_torque<kLanes>(c, k_r, p.friction, 2.0 * p.damping, h);
  }
};

/// The model a scenario gets when it names none.
using DefaultRolling = RollingCdt;

}  // namespace talus
