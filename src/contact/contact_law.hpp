#pragma once
// The contract every contact law fulfils. Geometry kernels (sphere-sphere, sphere-wall) fill
// ContactGeometry and ContactKinematics; the law turns them into a force. A law never knows
// whether its partner is a wall: a wall is a partner of infinite mass and radius.
#include <cmath>
#include <concepts>

#include "contact/material.hpp"
#include "contact/rolling.hpp"
#include "contact/tangential.hpp"
#include "core/vec3.hpp"

namespace talus {

struct ContactGeometry {
  Vec3 normal;          ///< unit, from the partner towards particle i
  double overlap_m;     ///< δ > 0 when touching
  double r_eff_m;       ///< R* (a wall: R_i)
  double m_eff_kg;      ///< m* (a wall: m_i)
  double roll_inertia_kgm2 = 0.0;  ///< I_r, for rolling models that use it (contact/rolling.hpp)
};

struct ContactKinematics {
  Vec3 v_rel;  ///< velocity of i relative to the partner at the contact point, m/s
  Vec3 w_rel;  ///< ω_i − ω_partner, rad/s (rolling resistance)
};

/// What a law's normal part leaves for the rolling model: forces and stiffnesses at this
/// overlap (contact/rolling.hpp, RollingContact).
struct NormalState {
  double fn_elastic;  ///< k_n δ, N
  double fn;          ///< the total normal force, damping included, N
  double k_n, k_t;    ///< normal and tangential stiffness, N/m
};

struct ContactResult {
  Vec3 force;   ///< force on i, N (the partner gets −force)
  Vec3 torque;  ///< torque on i beyond the lever-arm torque (rolling resistance), N·m
};

/// A law: its settings (the struct's members), its tangential form and rolling model
/// (Tangential, Rolling: template parameters, contact/tangential.hpp and contact/rolling.hpp),
/// its per-material-pair parameters (Pair, made once per pair by make_pair, with the rolling
/// coefficients in Pair::rolling), and one definition of the force, contact_force (normal and
/// tangential; the NormalState out, for the rolling model), which evaluate wraps with the
/// rolling model's torque. contact_force<true> is its select form for a block's lanes (the
/// helpers' kLanes below); where a law branches itself, it does so the same way.
template <class L>
concept ContactLaw = requires(const L& law, const typename L::Pair& pair, const MaterialPair& mp,
                              const ContactGeometry& g, const ContactKinematics& k,
                              TangentialHistory& h, RollingHistory& rh, double dt, NormalState& ns) {
  typename L::Pair;
  typename L::Tangential;  // contact/tangential.hpp
  typename L::Rolling;     // contact/rolling.hpp
  { L::make_pair(mp) } -> std::same_as<typename L::Pair>;
  { law.template contact_force<true>(g, k.v_rel, pair, h, dt, ns) } -> std::same_as<Vec3>;
  { law.evaluate(g, k, pair, h, rh, dt) } -> std::same_as<ContactResult>;
  { law.normal_energy(g, pair) } -> std::same_as<double>;
  { L::name() } -> std::convertible_to<const char*>;
};

// The tangential helpers (contact/tangential.hpp) come in two forms chosen by kLanes: the
// branch form (the reference, for one contact at a time) and the select form (every operation
// done, results picked), which a block of contacts runs as one vectorised loop
// (contact/contact_block.hpp). Selects in the scalar path would cost 7-9 % of its time per
// contact (bench/law_bench; bench/JOURNAL.md), hence the two.

/// What laws share (derive from it: struct MyLaw : RollingResistanceLaw<MyLaw>): evaluate(),
/// contact_force plus the rolling model's torque (rolling_torque, one definition for the scalar
/// path and a block's lanes), and whether a pair table has rolling resistance at all (where
/// none has and the model keeps no spring, every torque is +0 and a block's lanes skip it).
template <class Law>
struct RollingResistanceLaw {
  /// The rolling model's torque on i from the normal part's state ns.
  template <bool kLanes = false, class Pair>
  [[gnu::always_inline]] static Vec3 rolling_torque(const ContactGeometry& g, const Vec3& w_rel, const Pair& p,
                                                    const NormalState& ns, RollingHistory& rh, double dt) {
    const RollingContact rc{g.normal, w_rel, g.r_eff_m, g.roll_inertia_kgm2, ns.k_n, ns.k_t, ns.fn_elastic, ns.fn,
                            dt};
    return Law::Rolling::template torque<typename Law::Tangential, kLanes>(rc, p.rolling, rh);
  }
  template <class Pair>
  ContactResult evaluate(const ContactGeometry& g, const ContactKinematics& k, const Pair& p, TangentialHistory& h,
                         RollingHistory& rh, double dt) const {
    NormalState ns;
    const Vec3 f = static_cast<const Law&>(*this).contact_force(g, k.v_rel, p, h, dt, ns);
    return {f, rolling_torque(g, k.w_rel, p, ns, rh, dt)};
  }
  /// For a model without a spring (cdt): no rolling history to pass.
  template <class Pair>
    requires(!Law::Rolling::kHasHistory)
  [[gnu::always_inline]] ContactResult evaluate(const ContactGeometry& g, const ContactKinematics& k, const Pair& p,
                                                TangentialHistory& h, double dt) const {
    RollingHistory none{};
    return evaluate(g, k, p, h, none, dt);
  }
  /// Whether a contact may feel a rolling torque: the model keeps a spring, or a pair of the
  /// table (n entries) has μ_r > 0. Otherwise every contact's torque is +0.
  template <class Pair>
  static bool rolls(const Pair* table, std::size_t n) {
    if (Law::Rolling::kHasHistory) return true;
    for (std::size_t k = 0; k < n; ++k)
      if (table[k].rolling.friction > 0.0) return true;
    return false;
  }
};

}  // namespace talus
