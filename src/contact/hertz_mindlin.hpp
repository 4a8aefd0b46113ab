#pragma once
// Hertz normal force with Tsuji-type viscous damping and a Mindlin tangential spring with
// Coulomb limit, exactly as LIGGGHTS' `pair gran model hertz tangential history` (see
// shared/VERIFICATION.md). The total normal force is NOT clamped at zero (LIGGGHTS' default,
// limitForce off): with that choice a binary collision rebounds with the input restitution at
// every impact speed, which the tests check.
#include <algorithm>
#include <cmath>

#include "contact/contact_block.hpp"
#include "contact/contact_law.hpp"

namespace talus {

struct HertzMindlin {
  struct Pair {
    double e_eff_pa, g_eff_pa, damping_factor, friction, rolling_friction;
    double tangential_damping_ratio;  ///< γ_t / γ_n = sqrt(S_t / S_n) = sqrt(4 G* / E*)
  };
  static constexpr const char* name() { return "hertz_mindlin"; }
  static Pair make_pair(const MaterialPair& m) {
    return {m.e_eff_pa, m.g_eff_pa, m.damping_factor, m.friction, m.rolling_friction,
            m.e_eff_pa > 0.0 ? std::sqrt(4.0 * m.g_eff_pa / m.e_eff_pa) : 0.0};
  }

  /// Elastic energy stored in the normal spring, ∫ F dδ = (8/15) E* sqrt(R*) δ^(5/2).
  double normal_energy(const ContactGeometry& g, const Pair& p) const {
    return (8.0 / 15.0) * p.e_eff_pa * std::sqrt(g.r_eff_m) * std::pow(g.overlap_m, 2.5);
  }

  ContactResult evaluate(const ContactGeometry& g, const ContactKinematics& k, const Pair& p,
                         TangentialHistory& h, double dt) const {
    const Vec3& n = g.normal;
    const double sqrt_rd = std::sqrt(g.r_eff_m * g.overlap_m);
    const double s_n = 2.0 * p.e_eff_pa * sqrt_rd;
    const double s_t = 8.0 * p.g_eff_pa * sqrt_rd;
    const double k_n = (2.0 / 3.0) * s_n;  // 4/3 E* sqrt(R* δ)
    const double gamma_n = p.damping_factor * std::sqrt(s_n * g.m_eff_kg);
    const double gamma_t = gamma_n * p.tangential_damping_ratio;  // saves a sqrt per contact

    const double vn = dot(k.v_rel, n);  // > 0 separating
    const double fn_elastic = k_n * g.overlap_m;
    const double fn = fn_elastic - gamma_n * vn;
    const Vec3 vt = k.v_rel - vn * n;

    advance_tangential_history(h, n, vt, dt);
    Vec3 ft = h * (-s_t);
    // Sliding: the spring is rescaled to the Coulomb limit and damping does no work.
    if (!cap_at_coulomb_limit(ft, h, p.friction, fn)) ft -= gamma_t * vt;
    return {fn * n + ft, rolling_resistance_cdt(p.rolling_friction, fn_elastic, g, k.w_rel)};
  }
};

/// The sphere-sphere contact pass's geometry and `evaluate` for contacts [0, n) of a block,
/// as one loop the compiler vectorises (ContactBlock). Every operation is the scalar path's,
/// in the same order, with its branches as selects, so the results are the same bits; rolling
/// resistance is not included (pairs with μ_r > 0 take the scalar path). Built twice, for
/// x86-64-v4 (AVX-512) and the baseline, and chosen at load time (hertz_mindlin.cpp).
void evaluate_block(const HertzMindlin& law, ContactBlock& b, int n, double dt);
/// The same for sphere-wall contacts [0, n): the wall pass's `evaluate` and lever-arm torque.
void evaluate_wall_block(const HertzMindlin& law, WallBlock& b, int n, double dt);

/// Whether this CPU runs evaluate_block vectorised (AVX-512): only then are blocks faster than
/// one contact at a time (bench/law_bench: 0.17 of the time per contact with, 0.98 without).
bool block_kernel_pays();

static_assert(ContactLaw<HertzMindlin>);

}  // namespace talus
