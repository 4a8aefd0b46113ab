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
/// resistance is not included (pairs with μ_r > 0 take the scalar path).
inline void evaluate_block(const HertzMindlin&, ContactBlock& b, int n, double dt) {
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const double dx = b.dx[k], dy = b.dy[k], dz = b.dz[k];
    const double dist = std::sqrt(dx * dx + dy * dy + dz * dz);
    const double inv = 1.0 / dist;
    const double nx = dx * inv, ny = dy * inv, nz = dz * inv;
    const double ri = b.ri[k], rj = b.rj[k];
    const double delta = (ri + rj) - dist;
    const double ai = ri - 0.5 * delta, aj = rj - 0.5 * delta;
    // v_rel = (v_i − v_j) − (a_i ω_i + a_j ω_j) × n
    const double lx = ai * b.wix[k] + aj * b.wjx[k], ly = ai * b.wiy[k] + aj * b.wjy[k],
                 lz = ai * b.wiz[k] + aj * b.wjz[k];
    const double vx = b.vx[k] - (ly * nz - lz * ny), vy = b.vy[k] - (lz * nx - lx * nz),
                 vz = b.vz[k] - (lx * ny - ly * nx);
    const double sqrt_rd = std::sqrt(b.r_eff[k] * delta);
    const double s_n = 2.0 * b.e_eff[k] * sqrt_rd;
    const double s_t = 8.0 * b.g_eff[k] * sqrt_rd;
    const double k_n = (2.0 / 3.0) * s_n;
    const double gamma_n = b.damping[k] * std::sqrt(s_n * b.m_eff[k]);
    const double gamma_t = gamma_n * b.tdr[k];
    const double vn = vx * nx + vy * ny + vz * nz;
    const double fn = k_n * delta - gamma_n * vn;
    const double vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
    // advance_tangential_history
    double hx = b.hx[k], hy = b.hy[k], hz = b.hz[k];
    const double hn = hx * nx + hy * ny + hz * nz;
    const double old2 = hx * hx + hy * hy + hz * hz;
    const double px = hx - hn * nx, py = hy - hn * ny, pz = hz - hn * nz;
    const double new2 = px * px + py * py + pz * pz;
    const double scale = new2 > 0.0 ? std::sqrt(old2 / (new2 > 0.0 ? new2 : 1.0)) : 1.0;
    const bool turned = hn != 0.0;
    hx = turned ? (new2 > 0.0 ? px * scale : px) : hx;
    hy = turned ? (new2 > 0.0 ? py * scale : py) : hy;
    hz = turned ? (new2 > 0.0 ? pz * scale : pz) : hz;
    hx = hx + vtx * dt, hy = hy + vty * dt, hz = hz + vtz * dt;
    // cap_at_coulomb_limit
    double ftx = hx * (-s_t), fty = hy * (-s_t), ftz = hz * (-s_t);
    const double ft2 = ftx * ftx + fty * fty + ftz * ftz;
    const double limit = b.friction[k] * std::fabs(fn);
    const bool slides = !(ft2 <= limit * limit);
    const double ratio = limit / std::sqrt(slides ? ft2 : 1.0);
    ftx = slides ? ftx * ratio : ftx - gamma_t * vtx;
    fty = slides ? fty * ratio : fty - gamma_t * vty;
    ftz = slides ? ftz * ratio : ftz - gamma_t * vtz;
    b.hx[k] = slides ? hx * ratio : hx;
    b.hy[k] = slides ? hy * ratio : hy;
    b.hz[k] = slides ? hz * ratio : hz;
    const double fx = fn * nx + ftx, fy = fn * ny + fty, fz = fn * nz + ftz;
    b.fx[k] = fx, b.fy[k] = fy, b.fz[k] = fz;
    // Lever arms −a_i n and +a_j n; the law's own torque (rolling) is zero here: −0 and +0
    // as the scalar path's −r.torque and r.torque.
    const double cx = ny * fz - nz * fy, cy = nz * fx - nx * fz, cz = nx * fy - ny * fx;
    b.tjx[k] = -0.0 - aj * cx, b.tjy[k] = -0.0 - aj * cy, b.tjz[k] = -0.0 - aj * cz;
    b.tix[k] = 0.0 - ai * cx, b.tiy[k] = 0.0 - ai * cy, b.tiz[k] = 0.0 - ai * cz;
    b.overlap[k] = delta;
  }
}

static_assert(ContactLaw<HertzMindlin>);

}  // namespace talus
