#pragma once
// Hertz normal force with Tsuji-type viscous damping and a Mindlin tangential spring with
// Coulomb limit. With TangentialLiggghts it is exactly LIGGGHTS' `pair gran model hertz
// tangential history` (see shared/VERIFICATION.md; the total normal force is not floored,
// limitForce off); with TangentialCoulomb the normal force is floored at zero and the total
// tangential force capped (contact/tangential.hpp). Either way a binary collision rebounds with
// the input restitution at every impact speed, which the tests check. contact_force is the one
// definition; the block form (hertz_mindlin.cpp) runs it lane by lane.
#include <cmath>

#include "contact/contact_block.hpp"
#include "contact/contact_law.hpp"
#include "contact/restitution.hpp"
#include "contact/tangential.hpp"

namespace talus {

template <class TangentialForm = DefaultTangential, class RollingModel = DefaultRolling>
struct HertzMindlin : RollingResistanceLaw<HertzMindlin<TangentialForm, RollingModel>> {
  using Tangential = TangentialForm;
  using Rolling = RollingModel;
  struct Pair {
    double e_eff_pa, g_eff_pa, damping_factor, friction;
    double tangential_damping_ratio;  ///< γ_t / γ_n = sqrt(S_t / S_n) = sqrt(4 G* / E*)
    RollingPair rolling;
  };
  static constexpr const char* name() { return "hertz_mindlin"; }
  static Pair make_pair(const MaterialPair& m) {
    // A floored normal force needs more damping for the same e: c = damping_factor sqrt(3/2).
    const double damping = Tangential::kFloorsNormalForce
                               ? damping_for_restitution(kHertzNormal, m.restitution, true) / std::sqrt(1.5)
                               : m.damping_factor;
    return {m.e_eff_pa, m.g_eff_pa, damping, m.friction,
            m.e_eff_pa > 0.0 ? std::sqrt(4.0 * m.g_eff_pa / m.e_eff_pa) : 0.0,
            {m.rolling_friction, m.rolling_damping, m.rolling_stiffness}};
  }

  /// Elastic energy stored in the normal spring, ∫ F dδ = (8/15) E* sqrt(R*) δ^(5/2).
  double normal_energy(const ContactGeometry& g, const Pair& p) const {
    return (8.0 / 15.0) * p.e_eff_pa * std::sqrt(g.r_eff_m) * std::pow(g.overlap_m, 2.5);
  }

  /// The force on i (normal and tangential), the history spring updated.
  template <bool kLanes = false>
  [[gnu::always_inline]] Vec3 contact_force(const ContactGeometry& g, const Vec3& v_rel, const Pair& p,
                                            TangentialHistory& h, double dt, NormalState& ns) const {
    const Vec3& n = g.normal;
    const double sqrt_rd = std::sqrt(g.r_eff_m * g.overlap_m);
    const double s_n = 2.0 * p.e_eff_pa * sqrt_rd;
    const double s_t = 8.0 * p.g_eff_pa * sqrt_rd;
    const double k_n = (2.0 / 3.0) * s_n;  // 4/3 E* sqrt(R* δ)
    const double gamma_n = p.damping_factor * std::sqrt(s_n * g.m_eff_kg);
    const double gamma_t = gamma_n * p.tangential_damping_ratio;  // saves a sqrt per contact

    const double vn = dot(v_rel, n);  // > 0 separating
    const double fn_elastic = k_n * g.overlap_m;
    const double fn = Tangential::template normal_force<kLanes>(fn_elastic - gamma_n * vn);
    ns = {fn_elastic, fn, k_n, s_t};
    const Vec3 vt = v_rel - vn * n;

    advance_tangential_history<kLanes>(h, n, vt, dt);
    const Vec3 ft = Tangential::template damped_force<kLanes>(h, vt, s_t, gamma_t, p.friction, fn);
    return fn * n + ft;
  }

  /// The block form's lanes of Pair.
  struct PairLanes {
    double e_eff[kBlockSize], g_eff[kBlockSize], damping[kBlockSize], friction[kBlockSize], tdr[kBlockSize];
    RollingLanes rolling;
    void set(int q, const Pair& p) {
      e_eff[q] = p.e_eff_pa, g_eff[q] = p.g_eff_pa, damping[q] = p.damping_factor;
      friction[q] = p.friction, tdr[q] = p.tangential_damping_ratio;
      rolling.set(q, p.rolling);
    }
    [[gnu::always_inline]] Pair get(int q) const {
      return {e_eff[q], g_eff[q], damping[q], friction[q], tdr[q], rolling.get(q)};
    }
  };
};

TALUS_DECLARE_BLOCK_FORMS_ROLLING(HertzMindlin, TangentialLiggghts);
TALUS_DECLARE_BLOCK_FORMS_ROLLING(HertzMindlin, TangentialCoulomb);

static_assert(ContactLaw<HertzMindlin<TangentialLiggghts>> && HasBlockForm<HertzMindlin<TangentialLiggghts>>);
static_assert(ContactLaw<HertzMindlin<TangentialCoulomb>> && HasBlockForm<HertzMindlin<TangentialCoulomb>>);

}  // namespace talus
