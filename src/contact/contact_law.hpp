#pragma once
// The contract every contact law fulfils. Geometry kernels (sphere-sphere, sphere-wall) fill
// ContactGeometry and ContactKinematics; the law turns them into a force. A law never knows
// whether its partner is a wall: a wall is a partner of infinite mass and radius.
#include <cmath>
#include <concepts>

#include "contact/material.hpp"
#include "contact/tangential.hpp"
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

/// A law: its settings (the struct's members), its tangential form (Tangential, a template
/// parameter: contact/tangential.hpp), its per-material-pair parameters (Pair, made
/// once per pair by make_pair), and one definition of the force, contact_force (normal and
/// tangential; fn_elastic out, for rolling resistance), which evaluate wraps with the law's
/// own torque. contact_force<true> is its select form for a block's lanes (the helpers'
/// kLanes below); where a law branches itself, it does so the same way.
template <class L>
concept ContactLaw = requires(const L& law, const typename L::Pair& pair, const MaterialPair& mp,
                              const ContactGeometry& g, const ContactKinematics& k,
                              TangentialHistory& h, double dt, double& fn_elastic) {
  typename L::Pair;
  typename L::Tangential;  // contact/tangential.hpp
  { L::make_pair(mp) } -> std::same_as<typename L::Pair>;
  { law.template contact_force<true>(g, k.v_rel, pair, h, dt, fn_elastic) } -> std::same_as<Vec3>;
  { law.evaluate(g, k, pair, h, dt) } -> std::same_as<ContactResult>;
  { law.normal_energy(g, pair) } -> std::same_as<double>;
  { L::name() } -> std::convertible_to<const char*>;
};

// The tangential helpers (contact/tangential.hpp) come in two forms chosen by kLanes: the
// branch form (the reference, for one contact at a time) and the select form (every operation
// done, results picked), which a block of contacts runs as one vectorised loop
// (contact/contact_block.hpp). Selects in the scalar path would cost 7-9 % of its time per
// contact (bench/law_bench; bench/JOURNAL.md), hence the two.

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

/// What laws with rolling resistance share (derive from it: struct MyLaw :
/// RollingResistanceLaw<MyLaw>): evaluate(), contact_force plus the constant directional
/// rolling torque, and when the block form applies: where no pair has rolling resistance,
/// which the block form leaves out.
template <class Law>
struct RollingResistanceLaw {
  template <class Pair>
  ContactResult evaluate(const ContactGeometry& g, const ContactKinematics& k, const Pair& p, TangentialHistory& h,
                         double dt) const {
    double fn_elastic;
    const Vec3 f = static_cast<const Law&>(*this).contact_force(g, k.v_rel, p, h, dt, fn_elastic);
    return {f, rolling_resistance_cdt(p.rolling_friction, fn_elastic, g, k.w_rel)};
  }
  template <class Pair>
  static bool block_form_applies(const Pair* table, std::size_t n) {
    for (std::size_t k = 0; k < n; ++k)
      if (table[k].rolling_friction > 0.0) return false;
    return true;
  }
};

}  // namespace talus
