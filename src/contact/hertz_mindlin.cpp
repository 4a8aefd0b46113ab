#include "contact/hertz_mindlin.hpp"

#include "core/simd.hpp"

namespace talus {

namespace {

// The law for one lane, from the contact normal, overlap and relative velocity at the contact
// point: HertzMindlin::evaluate's operations in its order, with its branches as selects.
struct LaneForce {
  double fx, fy, fz, hx, hy, hz;
};
[[gnu::always_inline]] inline LaneForce hertz_mindlin_lane(double nx, double ny, double nz, double delta,
                                                          double vx, double vy, double vz, double r_eff,
                                                          double m_eff, double e_eff, double g_eff,
                                                          double damping, double friction, double tdr,
                                                          double hx, double hy, double hz, double dt) {
  const double sqrt_rd = std::sqrt(r_eff * delta);
  const double s_n = 2.0 * e_eff * sqrt_rd;
  const double s_t = 8.0 * g_eff * sqrt_rd;
  const double k_n = (2.0 / 3.0) * s_n;
  const double gamma_n = damping * std::sqrt(s_n * m_eff);
  const double gamma_t = gamma_n * tdr;
  const double vn = vx * nx + vy * ny + vz * nz;
  const double fn = k_n * delta - gamma_n * vn;
  const double vtx = vx - vn * nx, vty = vy - vn * ny, vtz = vz - vn * nz;
  // advance_tangential_history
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
  const double limit = friction * std::fabs(fn);
  const bool slides = !(ft2 <= limit * limit);
  const double ratio = limit / std::sqrt(slides ? ft2 : 1.0);
  ftx = slides ? ftx * ratio : ftx - gamma_t * vtx;
  fty = slides ? fty * ratio : fty - gamma_t * vty;
  ftz = slides ? ftz * ratio : ftz - gamma_t * vtz;
  return {fn * nx + ftx, fn * ny + fty, fn * nz + ftz, slides ? hx * ratio : hx, slides ? hy * ratio : hy,
          slides ? hz * ratio : hz};
}

}  // namespace

// The same source compiled for two instruction sets; the operations are IEEE-exact and never
// contracted (-ffp-contract=off), so both clones give the same bits as the scalar path.
#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v4", "default")))
#endif
void evaluate_block(const HertzMindlin&, ContactBlock& b, int n, double dt) {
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
    const LaneForce r = hertz_mindlin_lane(nx, ny, nz, delta, vx, vy, vz, b.r_eff[k], b.m_eff[k], b.e_eff[k],
                                           b.g_eff[k], b.damping[k], b.friction[k], b.tdr[k], b.hx[k], b.hy[k],
                                           b.hz[k], dt);
    b.hx[k] = r.hx, b.hy[k] = r.hy, b.hz[k] = r.hz;
    b.fx[k] = r.fx, b.fy[k] = r.fy, b.fz[k] = r.fz;
    // Lever arms −a_i n and +a_j n; the law's own torque (rolling) is zero here: −0 and +0
    // as the scalar path's −r.torque and r.torque.
    const double cx = ny * r.fz - nz * r.fy, cy = nz * r.fx - nx * r.fz, cz = nx * r.fy - ny * r.fx;
    b.tjx[k] = -0.0 - aj * cx, b.tjy[k] = -0.0 - aj * cy, b.tjz[k] = -0.0 - aj * cz;
    b.tix[k] = 0.0 - ai * cx, b.tiy[k] = 0.0 - ai * cy, b.tiz[k] = 0.0 - ai * cz;
    b.overlap[k] = delta;
  }
}

#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v4", "default")))
#endif
void evaluate_wall_block(const HertzMindlin&, WallBlock& b, int n, double dt) {
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    const double nx = b.nx[k], ny = b.ny[k], nz = b.nz[k], a = b.arm[k];
    // v_rel = v_i − (a ω_i) × n − v_wall, as the scalar wall path
    const double lx = a * b.wx[k], ly = a * b.wy[k], lz = a * b.wz[k];
    const double vx = (b.vx[k] - (ly * nz - lz * ny)) - b.vwx[k], vy = (b.vy[k] - (lz * nx - lx * nz)) - b.vwy[k],
                 vz = (b.vz[k] - (lx * ny - ly * nx)) - b.vwz[k];
    const LaneForce r = hertz_mindlin_lane(nx, ny, nz, b.overlap[k], vx, vy, vz, b.ri[k], b.mass[k], b.e_eff[k],
                                           b.g_eff[k], b.damping[k], b.friction[k], b.tdr[k], b.hx[k], b.hy[k],
                                           b.hz[k], dt);
    b.hx[k] = r.hx, b.hy[k] = r.hy, b.hz[k] = r.hz;
    b.fx[k] = r.fx, b.fy[k] = r.fy, b.fz[k] = r.fz;
    const double cx = ny * r.fz - nz * r.fy, cy = nz * r.fx - nx * r.fz, cz = nx * r.fy - ny * r.fx;
    b.tix[k] = 0.0 - a * cx, b.tiy[k] = 0.0 - a * cy, b.tiz[k] = 0.0 - a * cz;
  }
}

bool block_kernel_pays() { return cpu_has_avx512(); }

}  // namespace talus
