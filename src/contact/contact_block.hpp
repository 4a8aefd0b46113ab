#pragma once
// A law's block form: touching contacts in structure-of-arrays blocks of 64, evaluated in one
// vectorised loop instead of one at a time. The loop is built here, once for every law, from
// the same definitions the scalar path calls (sphere_pair_geometry, pair_contact_velocity, the
// law's contact_force and its rolling model's torque in their select forms, lever_torques),
// each lane doing the scalar operations in their order with branches as selects, so a block
// gives the scalar path's bits (-ffp-contract=off; tests/contact/test_contact_block.cpp checks
// every combination of the registry). A law opts in with one line per tangential form in its
// .cpp, TALUS_BLOCK_FORMS_ROLLING(Law, Form) (every rolling model), which builds the loops for
// AVX-512 and the baseline (chosen at load time); the contact pass (engine/contact_pass.hpp)
// uses them where block_kernel_pays(). The gain per contact: bench/law_bench.cpp.
//
// Inputs per pair contact k: d = x_i − x_j, the radii, R* and m*, v_i − v_j, ω_i, ω_j, the
// pair's constants (the law's PairLanes), the history spring (also an output), and for a
// rolling model its spring (in and out) and I_r. Outputs:
// the force on i, the torque on i about its centre (lever arm −a_i n), the torque on j, and
// the overlap. A wall block takes the wall pass's geometry instead (unit normal towards the
// centre, overlap, lever arm, the wall's velocity at the contact point).
#include <concepts>

#include "contact/contact_law.hpp"
#include "contact/kinematics.hpp"
#include "geometry/sphere_pair.hpp"

namespace talus {

inline constexpr int kBlockSize = 64;

/// A block's lanes of the rolling coefficients (a law's PairLanes holds one).
struct RollingLanes {
  double friction[kBlockSize], damping[kBlockSize], stiffness[kBlockSize];
  void set(int q, const RollingPair& p) { friction[q] = p.friction, damping[q] = p.damping, stiffness[q] = p.stiffness; }
  [[gnu::always_inline]] RollingPair get(int q) const { return {friction[q], damping[q], stiffness[q]}; }
};

/// A rolling model's spring lanes (in and out) and I_r lanes, present only where the model has
/// them (empty bases otherwise: the default's blocks stay their old size, which the law bench's
/// working set notices).
template <bool kSpring>
struct RollingSpringLanes {
  double rhx[kBlockSize], rhy[kBlockSize], rhz[kBlockSize];
};
template <>
struct RollingSpringLanes<false> {};
template <bool kInertia>
struct RollingInertiaLanes {
  double inertia[kBlockSize];
};
template <>
struct RollingInertiaLanes<false> {};

template <class Law>
struct ContactBlock : RollingSpringLanes<Law::Rolling::kHasHistory>, RollingInertiaLanes<Law::Rolling::kUsesInertia> {
  static constexpr int kSize = kBlockSize;
  // in
  double dx[kSize], dy[kSize], dz[kSize];
  double ri[kSize], rj[kSize], r_eff[kSize], m_eff[kSize];
  double vx[kSize], vy[kSize], vz[kSize];  // v_i − v_j
  double wix[kSize], wiy[kSize], wiz[kSize], wjx[kSize], wjy[kSize], wjz[kSize];
  typename Law::PairLanes pair;
  // in and out
  double hx[kSize], hy[kSize], hz[kSize];
  // out
  double fx[kSize], fy[kSize], fz[kSize];
  double tix[kSize], tiy[kSize], tiz[kSize], tjx[kSize], tjy[kSize], tjz[kSize];
  double overlap[kSize];
};

template <class Law>
struct WallBlock : RollingSpringLanes<Law::Rolling::kHasHistory> {
  static constexpr int kSize = kBlockSize;
  // in
  double nx[kSize], ny[kSize], nz[kSize], overlap[kSize], arm[kSize];
  double ri[kSize], mass[kSize];  // R* and m* of a sphere-wall contact
  double vx[kSize], vy[kSize], vz[kSize], wx[kSize], wy[kSize], wz[kSize];
  double vwx[kSize], vwy[kSize], vwz[kSize];
  typename Law::PairLanes pair;
  // in and out
  double hx[kSize], hy[kSize], hz[kSize];
  // out
  double fx[kSize], fy[kSize], fz[kSize], tix[kSize], tiy[kSize], tiz[kSize];
};

/// The pair block's loop: the scalar pair path (engine/contact_pass.hpp, pairs_of) lane by
/// lane. kRolling: the rolling model's torque (Law::rolls); without it every contact's torque
/// is +0, as the scalar path's.
template <bool kRolling, class Law>
[[gnu::always_inline]] inline void evaluate_pair_lanes(const Law& law, ContactBlock<Law>& b, int n, double dt) {
#pragma GCC ivdep
  for (int k = 0; k < n; ++k) {
    const Vec3 d{b.dx[k], b.dy[k], b.dz[k]};
    const SpherePairGeometry s = sphere_pair_geometry(d, norm2(d), b.ri[k], b.rj[k]);
    const Vec3 wi{b.wix[k], b.wiy[k], b.wiz[k]}, wj{b.wjx[k], b.wjy[k], b.wjz[k]};
    const Vec3 v = pair_contact_velocity({b.vx[k], b.vy[k], b.vz[k]}, wi, wj, s.arm_i_m, s.arm_j_m, s.normal);
    TangentialHistory h{b.hx[k], b.hy[k], b.hz[k]};
    NormalState ns;
    ContactGeometry g{s.normal, s.overlap_m, b.r_eff[k], b.m_eff[k]};
    if constexpr (Law::Rolling::kUsesInertia) g.roll_inertia_kgm2 = b.inertia[k];
    const typename Law::Pair p = b.pair.get(k);
    const Vec3 f = law.template contact_force<true>(g, v, p, h, dt, ns);
    Vec3 torque{};  // +0: −0 and +0 in the two lever torques, as the scalar path's
    if constexpr (kRolling) {
      RollingHistory rh{};
      if constexpr (Law::Rolling::kHasHistory) rh = {b.rhx[k], b.rhy[k], b.rhz[k]};
      torque = Law::template rolling_torque<true>(g, wi - wj, p, ns, rh, dt);
      if constexpr (Law::Rolling::kHasHistory) b.rhx[k] = rh.x, b.rhy[k] = rh.y, b.rhz[k] = rh.z;
    }
    const LeverTorques lt = lever_torques(s.normal, f, torque, s.arm_i_m, s.arm_j_m);
    b.hx[k] = h.x, b.hy[k] = h.y, b.hz[k] = h.z;
    b.fx[k] = f.x, b.fy[k] = f.y, b.fz[k] = f.z;
    b.tix[k] = lt.on_i.x, b.tiy[k] = lt.on_i.y, b.tiz[k] = lt.on_i.z;
    b.tjx[k] = lt.on_j.x, b.tjy[k] = lt.on_j.y, b.tjz[k] = lt.on_j.z;
    b.overlap[k] = s.overlap_m;
  }
}

/// The wall block's loop: the scalar wall path lane by lane.
template <bool kRolling, class Law>
[[gnu::always_inline]] inline void evaluate_wall_lanes(const Law& law, WallBlock<Law>& b, int n, double dt) {
#pragma GCC ivdep
  for (int k = 0; k < n; ++k) {
    const Vec3 nrm{b.nx[k], b.ny[k], b.nz[k]};
    const double a = b.arm[k];
    const Vec3 wi{b.wx[k], b.wy[k], b.wz[k]};
    const Vec3 v = wall_contact_velocity({b.vx[k], b.vy[k], b.vz[k]}, wi, a, nrm, {b.vwx[k], b.vwy[k], b.vwz[k]});
    TangentialHistory h{b.hx[k], b.hy[k], b.hz[k]};
    NormalState ns;
    ContactGeometry g{nrm, b.overlap[k], b.ri[k], b.mass[k]};
    if constexpr (Law::Rolling::kUsesInertia) g.roll_inertia_kgm2 = rolling_inertia_wall(b.mass[k], b.ri[k]);
    const typename Law::Pair p = b.pair.get(k);
    const Vec3 f = law.template contact_force<true>(g, v, p, h, dt, ns);
    Vec3 torque{};
    if constexpr (kRolling) {
      RollingHistory rh{};
      if constexpr (Law::Rolling::kHasHistory) rh = {b.rhx[k], b.rhy[k], b.rhz[k]};
      torque = Law::template rolling_torque<true>(g, wall_rolling_omega<Law>(wi, a, b.ri[k] - b.overlap[k]), p, ns,
                                                  rh, dt);
      if constexpr (Law::Rolling::kHasHistory) b.rhx[k] = rh.x, b.rhy[k] = rh.y, b.rhz[k] = rh.z;
    }
    const LeverTorques lt = lever_torques(nrm, f, torque, a, 0.0);
    b.hx[k] = h.x, b.hy[k] = h.y, b.hz[k] = h.z;
    b.fx[k] = f.x, b.fy[k] = f.y, b.fz[k] = f.z;
    b.tix[k] = lt.on_i.x, b.tiy[k] = lt.on_i.y, b.tiz[k] = lt.on_i.z;
  }
}

/// A law with a block form: TALUS_BLOCK_FORM(Law) in its .cpp.
template <class Law>
concept HasBlockForm = requires(const Law& law, ContactBlock<Law>& b, WallBlock<Law>& w, int n, double dt,
                                const typename Law::Pair* table, std::size_t np) {
  { evaluate_block(law, b, n, dt, true) } -> std::same_as<void>;
  { evaluate_wall_block(law, w, n, dt, true) } -> std::same_as<void>;
  { Law::rolls(table, np) } -> std::same_as<bool>;
};

/// Whether this CPU runs the block loops vectorised (AVX-512): only then are blocks faster
/// than one contact at a time (bench/law_bench: 0.17 of the time per contact with, 0.98
/// without).
bool block_kernel_pays();

}  // namespace talus

// Builds Law's block form for x86-64-v4 (AVX-512) and the baseline, chosen at load time; the
// arithmetic is IEEE-exact and never contracted, so both clones give the scalar path's bits.
// The declarations go in the law's header (TALUS_DECLARE_BLOCK_FORM), so that the contact pass
// sees them. (Variadic: a law's template arguments hold commas.)
#define TALUS_DECLARE_BLOCK_FORM(...)                                                          \
  void evaluate_block(const __VA_ARGS__& law, ContactBlock<__VA_ARGS__>& b, int n, double dt, bool rolling);   \
  void evaluate_wall_block(const __VA_ARGS__& law, WallBlock<__VA_ARGS__>& b, int n, double dt, bool rolling)
#if defined(__GNUC__) && defined(__x86_64__)
#define TALUS_BLOCK_CLONES __attribute__((target_clones("arch=x86-64-v4", "default")))
#else
#define TALUS_BLOCK_CLONES
#endif
#define TALUS_BLOCK_FORM(...)                                                                                  \
  TALUS_BLOCK_CLONES void evaluate_block(const __VA_ARGS__& law, ContactBlock<__VA_ARGS__>& b, int n, double dt, bool rolling) {   \
    if (rolling) evaluate_pair_lanes<true>(law, b, n, dt);                                                     \
    else evaluate_pair_lanes<false>(law, b, n, dt);                                                            \
  }                                                                                                            \
  TALUS_BLOCK_CLONES void evaluate_wall_block(const __VA_ARGS__& law, WallBlock<__VA_ARGS__>& b, int n, double dt, bool rolling) { \
    if (rolling) evaluate_wall_lanes<true>(law, b, n, dt);                                                     \
    else evaluate_wall_lanes<false>(law, b, n, dt);                                                            \
  }

// Every rolling model's instantiation of a law with a tangential form (contact/registry.hpp's
// models), declared and built in one line each.
#define TALUS_DECLARE_BLOCK_FORMS_ROLLING(L, Form)        \
  TALUS_DECLARE_BLOCK_FORM(L<Form, RollingCdt>);          \
  TALUS_DECLARE_BLOCK_FORM(L<Form, RollingEpsd>);         \
  TALUS_DECLARE_BLOCK_FORM(L<Form, RollingEpsd2>);        \
  TALUS_DECLARE_BLOCK_FORM(L<Form, RollingEpsd3>)
#define TALUS_BLOCK_FORMS_ROLLING(L, Form)  \
  TALUS_BLOCK_FORM(L<Form, RollingCdt>)     \
  TALUS_BLOCK_FORM(L<Form, RollingEpsd>)    \
  TALUS_BLOCK_FORM(L<Form, RollingEpsd2>)   \
  TALUS_BLOCK_FORM(L<Form, RollingEpsd3>)
