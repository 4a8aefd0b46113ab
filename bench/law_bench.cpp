// Per-contact cost of Hertz-Mindlin (each tangential form; with the liggghts form also under
// rolling resistance, cdt and epsd at μ_r = 0.3) evaluated one contact at a time (the contact
// pass's scalar path) against the block form (ContactBlock, one vectorisable loop), on the same 4,096
// touching sphere-sphere contacts in blocks of 64 (overlaps of 0-1 % of the radii sum, sliding
// and sticking, fresh and loaded springs), alternating the two 5 times. Prints ns per contact
// and the ratio, and checks that both give the same bits. Whether the block loop vectorises
// depends on the instruction set the build targets (TALUS_NATIVE=ON: -march=native).
//
//   ./build/bench/law_bench
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <vector>

#include "contact/hertz_mindlin.hpp"

using namespace talus;

namespace {

// The scalar path one contact at a time, as the contact pass does it. Kept from
// vectorising: here it runs over plain arrays, which the kernel's indexed partners and
// per-contact slots do not allow, so a vectorised copy would not measure the kernel's way.
template <class Law>
#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-tree-vectorize")))
#endif
void scalar_block(const Law& law, const typename Law::Pair& pair, ContactBlock<Law>& b, double dt) {
  for (int k = 0; k < kBlockSize; ++k) {
    const Vec3 d{b.dx[k], b.dy[k], b.dz[k]};
    const double dist = std::sqrt(norm2(d));
    const Vec3 nrm = d * (1.0 / dist);
    const double delta = (b.ri[k] + b.rj[k]) - dist;
    const double ai = b.ri[k] - 0.5 * delta, aj = b.rj[k] - 0.5 * delta;
    const Vec3 wi{b.wix[k], b.wiy[k], b.wiz[k]}, wj{b.wjx[k], b.wjy[k], b.wjz[k]};
    ContactGeometry geo{nrm, delta, b.r_eff[k], b.m_eff[k]};
    if constexpr (Law::Rolling::kUsesInertia) geo.roll_inertia_kgm2 = b.inertia[k];
    const ContactKinematics kin{Vec3{b.vx[k], b.vy[k], b.vz[k]} - cross(ai * wi + aj * wj, nrm), wi - wj};
    TangentialHistory h{b.hx[k], b.hy[k], b.hz[k]};
    ContactResult r;
    if constexpr (Law::Rolling::kHasHistory) {
      RollingHistory rh{b.rhx[k], b.rhy[k], b.rhz[k]};
      r = law.evaluate(geo, kin, pair, h, rh, dt);
      b.rhx[k] = rh.x, b.rhy[k] = rh.y, b.rhz[k] = rh.z;
    } else {
      r = law.evaluate(geo, kin, pair, h, dt);
    }
    const Vec3 nxf = cross(nrm, r.force);
    const Vec3 tj = -r.torque - aj * nxf, ti = r.torque - ai * nxf;
    b.hx[k] = h.x, b.hy[k] = h.y, b.hz[k] = h.z;
    b.fx[k] = r.force.x, b.fy[k] = r.force.y, b.fz[k] = r.force.z;
    b.tix[k] = ti.x, b.tiy[k] = ti.y, b.tiz[k] = ti.z, b.tjx[k] = tj.x, b.tjy[k] = tj.y, b.tjz[k] = tj.z;
    b.overlap[k] = delta;
  }
}

template <class Law>
bool measure(double rolling_friction = 0.0) {
  constexpr int kBlocks = 64, kN = kBlockSize;
  std::mt19937_64 g(42);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  MaterialPair mp;
  mp.e_eff_pa = 2.84e7, mp.g_eff_pa = 1.04e7, mp.damping_factor = 0.77, mp.friction = 0.466;
  mp.rolling_friction = rolling_friction, mp.rolling_damping = 0.3;
  const Law law;
  const typename Law::Pair pair = Law::make_pair(mp);
  const double dt = 1e-5;
  std::vector<ContactBlock<Law>> in(kBlocks);
  for (ContactBlock<Law>& b : in)
    for (int k = 0; k < kN; ++k) {
      const double ri = 0.0095 + 0.009 * u01(g), rj = 0.0095 + 0.009 * u01(g);
      const Vec3 n = normalized(Vec3{u(g), u(g), u(g)});
      const double dist = (ri + rj) * (1.0 - 0.01 * u01(g));
      b.dx[k] = n.x * dist, b.dy[k] = n.y * dist, b.dz[k] = n.z * dist;
      b.ri[k] = ri, b.rj[k] = rj, b.r_eff[k] = ri * rj / (ri + rj), b.m_eff[k] = 0.01 + 0.02 * u01(g);
      b.vx[k] = 0.1 * u(g), b.vy[k] = 0.1 * u(g), b.vz[k] = 0.1 * u(g);
      b.wix[k] = 10 * u(g), b.wiy[k] = 10 * u(g), b.wiz[k] = 10 * u(g);
      b.wjx[k] = 10 * u(g), b.wjy[k] = 10 * u(g), b.wjz[k] = 10 * u(g);
      b.pair.set(k, pair);
      Vec3 h = k % 5 == 0 ? Vec3{} : Vec3{u(g), u(g), u(g)} * 2e-6;
      h -= dot(h, n) * (0.999 * n);  // nearly in the tangent plane, as after a step
      b.hx[k] = h.x, b.hy[k] = h.y, b.hz[k] = h.z;
      if constexpr (Law::Rolling::kUsesInertia) b.inertia[k] = rolling_inertia_pair(0.03, ri, 0.03, rj);
      if constexpr (Law::Rolling::kHasHistory) {
        const Vec3 rh = k % 5 == 0 ? Vec3{} : Vec3{u(g), u(g), u(g)} * 1e-4;
        b.rhx[k] = rh.x, b.rhy[k] = rh.y, b.rhz[k] = rh.z;
      }
    }
  const bool rolling = Law::rolls(&pair, 1);
  std::vector<ContactBlock<Law>> s = in, v = in;
  auto scalar = [&](ContactBlock<Law>& b) { scalar_block(law, pair, b, dt); };
  const int reps = 400;
  double t_scalar = 0.0, t_block = 0.0;
  for (int round = 0; round < 5; ++round) {
    auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r)
      for (ContactBlock<Law>& b : s) scalar(b);
    auto t1 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r)
      for (ContactBlock<Law>& b : v) evaluate_block(law, b, kN, dt, rolling);
    auto t2 = std::chrono::steady_clock::now();
    t_scalar += std::chrono::duration<double>(t1 - t0).count();
    t_block += std::chrono::duration<double>(t2 - t1).count();
  }
  bool same = true;
  for (int q = 0; q < kBlocks; ++q) same = same && std::memcmp(&s[q], &v[q], sizeof(ContactBlock<Law>)) == 0;
  const double per = 1e9 / (5.0 * reps * kBlocks * kN);
  std::printf("%-8s %-4s mu_r %.1f: scalar %.2f ns per contact, block %.2f ns per contact, block/scalar %.3f, "
              "same bits: %s\n",
              Law::Tangential::name(), Law::Rolling::name(), rolling_friction, t_scalar * per, t_block * per, t_block / t_scalar, same ? "yes" : "NO");
  return same;
}

}  // namespace

int main() {
  const bool liggghts = measure<HertzMindlin<TangentialLiggghts>>();
  const bool coulomb = measure<HertzMindlin<TangentialCoulomb>>();
  const bool cdt = measure<HertzMindlin<TangentialLiggghts, RollingCdt>>(0.3);
  const bool epsd = measure<HertzMindlin<TangentialLiggghts, RollingEpsd>>(0.3);
  return liggghts && coulomb && cdt && epsd ? 0 : 1;
}
