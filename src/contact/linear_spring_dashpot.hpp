#pragma once
// The simplest law, kept as the documented example of how to add one (ARCHITECTURE.md):
// linear spring k_n with a dashpot chosen so a binary collision rebounds with restitution e,
// and a linear tangential spring k_t = (2/7) k_n capped by Coulomb friction.
// Stiffness is derived from the material pair so no extra scenario key is needed:
// k_n = E* · stiffness_length_m (a contact of that size). Its block form is one line in
// linear_spring_dashpot.cpp.
#include <cmath>
#include <numbers>

#include "contact/contact_block.hpp"
#include "contact/contact_law.hpp"
#include "contact/restitution.hpp"
#include "contact/tangential.hpp"

namespace talus {

template <class TangentialForm = DefaultTangential, class RollingModel = DefaultRolling>
struct LinearSpringDashpot : RollingResistanceLaw<LinearSpringDashpot<TangentialForm, RollingModel>> {
  using Tangential = TangentialForm;
  using Rolling = RollingModel;
  double stiffness_length_m = 0.01;
  explicit LinearSpringDashpot(double stiffness_length = 0.01) : stiffness_length_m(stiffness_length) {}

  struct Pair {
    double e_eff_pa, restitution, friction;
    double damping_ratio;  ///< ζ of the linear oscillator that rebounds with e
    RollingPair rolling;
  };
  static constexpr const char* name() { return "linear"; }
  static Pair make_pair(const MaterialPair& m) {
    // e = exp(−ζπ / sqrt(1 − ζ²)) inverted for ζ; a floored normal force needs more (c = 2ζ).
    const double l = std::log(m.restitution);
    const double zeta = Tangential::kFloorsNormalForce
                            ? 0.5 * damping_for_restitution(kLinearNormal, m.restitution, true)
                            : -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi);
    return {m.e_eff_pa, m.restitution, m.friction, zeta, {m.rolling_friction, m.rolling_damping, m.rolling_stiffness}};
  }

  double normal_stiffness(const Pair& p) const { return p.e_eff_pa * stiffness_length_m; }

  double normal_energy(const ContactGeometry& g, const Pair& p) const {
    return 0.5 * normal_stiffness(p) * g.overlap_m * g.overlap_m;
  }

  template <bool kLanes = false>
  [[gnu::always_inline]] Vec3 contact_force(const ContactGeometry& g, const Vec3& v_rel, const Pair& p,
                                            TangentialHistory& h, double dt, NormalState& ns) const {
    const Vec3& n = g.normal;
    const double k_n = normal_stiffness(p);
    const double k_t = (2.0 / 7.0) * k_n;
    const double gamma_n = 2.0 * p.damping_ratio * std::sqrt(k_n * g.m_eff_kg);

    const double vn = dot(v_rel, n);
    const double fn_elastic = k_n * g.overlap_m;
    const double fn = Tangential::template normal_force<kLanes>(fn_elastic - gamma_n * vn);
    ns = {fn_elastic, fn, k_n, k_t};
    const Vec3 vt = v_rel - vn * n;
    advance_tangential_history<kLanes>(h, n, vt, dt);
    const Vec3 ft = Tangential::template spring_force<kLanes>(h, k_t, p.friction, fn);
    return fn * n + ft;
  }

  /// The block form's lanes of Pair.
  struct PairLanes {
    double e_eff[kBlockSize], restitution[kBlockSize], friction[kBlockSize], zeta[kBlockSize];
    RollingLanes rolling;
    void set(int q, const Pair& p) {
      e_eff[q] = p.e_eff_pa, restitution[q] = p.restitution, friction[q] = p.friction, zeta[q] = p.damping_ratio;
      rolling.set(q, p.rolling);
    }
    [[gnu::always_inline]] Pair get(int q) const {
      return {e_eff[q], restitution[q], friction[q], zeta[q], rolling.get(q)};
    }
  };
};

TALUS_DECLARE_BLOCK_FORMS_ROLLING(LinearSpringDashpot, TangentialLiggghts);
TALUS_DECLARE_BLOCK_FORMS_ROLLING(LinearSpringDashpot, TangentialCoulomb);

static_assert(ContactLaw<LinearSpringDashpot<TangentialLiggghts>> && HasBlockForm<LinearSpringDashpot<TangentialLiggghts>>);
static_assert(ContactLaw<LinearSpringDashpot<TangentialCoulomb>> && HasBlockForm<LinearSpringDashpot<TangentialCoulomb>>);

}  // namespace talus
