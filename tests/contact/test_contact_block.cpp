// Every law's block form (structure of arrays, one vectorised loop; sphere pairs and
// sphere-wall contacts), with every tangential form and rolling model, against the contact
// pass's scalar paths written out term by term: the same bits for every output (rolling springs
// included), over sticking, sliding, fresh and turning contacts, rolling springs held and at
// their cap, so that the
// contact pass can switch to blocks without changing any result. And the select forms of the
// tangential helpers against their branch forms.
#include <gtest/gtest.h>

#include <cstring>
#include <random>
#include <variant>

#include "contact/registry.hpp"

using namespace talus;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// Every output of a block lane against the scalar path's, bit for bit.
template <std::size_t N>
::testing::AssertionResult same_outputs(const double (&got)[N], const double (&want)[N]) {
  for (std::size_t q = 0; q < N; ++q)
    if (!same_bits(got[q], want[q]))
      return ::testing::AssertionFailure() << "output " << q << ": " << got[q] << " vs " << want[q];
  return ::testing::AssertionSuccess();
}

// A random material pair (every seventh frictionless; rolling resistance in most, none in
// every fifth and in every pair when `rolling` is false), its constants set in lane k.
template <class Law, class Block>
typename Law::Pair random_pair(std::mt19937_64& g, Block& b, int k, bool rolling) {
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  MaterialPair mp;
  mp.e_eff_pa = 1e7 + 1e8 * u01(g);
  mp.g_eff_pa = 0.4 * mp.e_eff_pa;
  mp.damping_factor = 0.9 * u01(g);
  mp.friction = (k % 7 == 0) ? 0.0 : 0.6 * u01(g);
  mp.restitution = 0.05 + 0.1 * (k % 10);  // a few values: the coulomb forms solve for their damping once each
  mp.rolling_friction = (!rolling || k % 5 == 0) ? 0.0 : 0.5 * u01(g);
  mp.rolling_damping = (k % 3 == 0) ? 0.0 : 0.6 * u01(g);
  mp.rolling_stiffness = 0.5 + 3.0 * u01(g);
  const typename Law::Pair p = Law::make_pair(mp);
  b.pair.set(k, p);
  return p;
}

// History spring in lane k: none (a new contact), small in the tangent plane, tilted, or along
// the normal nn; the rolling spring none, small (below the cap) or large (beyond it).
template <class Block>
void random_history(std::mt19937_64& g, Block& b, int k, const Vec3& nn) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Vec3 h{};
  switch (k % 4) {
    case 0: break;
    case 1: h = Vec3{u(g), u(g), u(g)} * 1e-6; h -= dot(h, nn) * nn; break;
    case 2: h = Vec3{u(g), u(g), u(g)} * 1e-4; break;
    case 3: h = nn * 1e-5; break;
  }
  b.hx[k] = h.x, b.hy[k] = h.y, b.hz[k] = h.z;
  const Vec3 rh = Vec3{u(g), u(g), u(g)} * (k % 3 == 0 ? 0.0 : (k % 3 == 1 ? 1e-4 : 0.3));
  if constexpr (requires { b.rhx; }) b.rhx[k] = rh.x, b.rhy[k] = rh.y, b.rhz[k] = rh.z;
}

// Lane k's rolling spring, where the block has one.
template <class Block>
RollingHistory rolling_spring(const Block& b, int k) {
  if constexpr (requires { b.rhx; }) return {b.rhx[k], b.rhy[k], b.rhz[k]};
  else return {};
}

// Every combination the registry holds (contact/registry.hpp): each law, tangential form and
// rolling model.
template <class V>
struct AsTestTypes;
template <class... Ts>
struct AsTestTypes<std::variant<Ts...>> {
  using type = ::testing::Types<Ts...>;
};

template <class Law>
class LawBlock : public ::testing::Test {};
using BlockLaws = AsTestTypes<ContactModel>::type;
TYPED_TEST_SUITE(LawBlock, BlockLaws);

// The scalar path's evaluate, with the rolling spring where the model has one.
template <class Law>
ContactResult scalar_evaluate(const Law& law, const ContactGeometry& geo, const ContactKinematics& kin,
                              const typename Law::Pair& pair, TangentialHistory& h, RollingHistory& rh, double dt) {
  if constexpr (Law::Rolling::kHasHistory) return law.evaluate(geo, kin, pair, h, rh, dt);
  else return law.evaluate(geo, kin, pair, h, dt);
}

// What a round of lanes covered.
struct Covered {
  int sliding = 0, sticking = 0, fresh = 0, compared = 0, rolling = 0, capped = 0, held = 0;
  void count(const Vec3& force, const Vec3& nrm, double friction, const Vec3& torque, const RollingHistory& rh,
             const RollingPair& rp, double r_eff) {
    const double fn = dot(force, nrm);
    const double limit = friction * std::fabs(fn);
    (norm2(force - fn * nrm) >= limit * limit * (1 - 1e-9) ? sliding : sticking)++;
    rolling += norm2(torque) > 0.0;
    const double m_max = std::fabs(fn) * r_eff * rp.friction;
    if (norm2(rh) > 0.0) (std::fabs(norm(rh) - m_max) <= 1e-6 * m_max ? capped : held)++;
    ++compared;
  }
  void expect(bool spring) const {
    EXPECT_GT(compared, 5000);
    EXPECT_GT(sliding, 500);
    EXPECT_GT(sticking, 500);
    EXPECT_GT(fresh, 500);
    EXPECT_GT(rolling, 2000);
    if (spring) {
      EXPECT_GT(capped, 500);
      EXPECT_GT(held, 500);
    }
  }
};

TYPED_TEST(LawBlock, PairBlockGivesTheScalarBits) {
  using Law = TypeParam;
  std::mt19937_64 g(1215);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  const Law law;
  const double dt = 1e-5;
  Covered cov;
  for (int round = 0; round < 200; ++round) {
    ContactBlock<Law> b;
    typename Law::Pair pair[kBlockSize];
    const int n = 1 + round % kBlockSize;
    const bool some_rolling = round % 5 != 0;
    for (int k = 0; k < n; ++k) {
      pair[k] = random_pair<Law>(g, b, k, some_rolling);
      const double ri = 0.005 + 0.02 * u01(g), rj = 0.005 + 0.02 * u01(g);
      const Vec3 nn = normalized(Vec3{u(g), u(g), u(g)});
      const double dist = (ri + rj) * (1.0 - 0.01 * u01(g));
      b.dx[k] = nn.x * dist, b.dy[k] = nn.y * dist, b.dz[k] = nn.z * dist;
      b.ri[k] = ri, b.rj[k] = rj, b.r_eff[k] = ri * rj / (ri + rj), b.m_eff[k] = 0.05 * u01(g) + 1e-4;
      const double inertia = rolling_inertia_pair(0.1 * u01(g) + 1e-4, ri, 0.1 * u01(g) + 1e-4, rj);
      if constexpr (Law::Rolling::kUsesInertia) b.inertia[k] = inertia;
      b.vx[k] = u(g), b.vy[k] = u(g), b.vz[k] = u(g);
      b.wix[k] = 50 * u(g), b.wiy[k] = 50 * u(g), b.wiz[k] = 50 * u(g);
      b.wjx[k] = 50 * u(g), b.wjy[k] = 50 * u(g), b.wjz[k] = 50 * u(g);
      if (k % 11 == 0) b.wjx[k] = b.wix[k], b.wjy[k] = b.wiy[k], b.wjz[k] = b.wiz[k];  // no relative spin
      random_history(g, b, k, nn);
    }
    ContactBlock<Law> in = b;
    evaluate_block(law, b, n, dt, Law::rolls(pair, static_cast<std::size_t>(n)));
    for (int k = 0; k < n; ++k) {
      // The contact pass's scalar pair path, term by term.
      const Vec3 d{in.dx[k], in.dy[k], in.dz[k]};
      const double dist = std::sqrt(norm2(d));
      const Vec3 nrm = d * (1.0 / dist);
      const double rsum = in.ri[k] + in.rj[k];
      const double delta = rsum - dist;
      const double ai = in.ri[k] - 0.5 * delta, aj = in.rj[k] - 0.5 * delta;
      const Vec3 wi{in.wix[k], in.wiy[k], in.wiz[k]}, wj{in.wjx[k], in.wjy[k], in.wjz[k]};
      ContactGeometry geo{nrm, delta, in.r_eff[k], in.m_eff[k]};
      if constexpr (Law::Rolling::kUsesInertia) geo.roll_inertia_kgm2 = in.inertia[k];
      const ContactKinematics kin{Vec3{in.vx[k], in.vy[k], in.vz[k]} - cross(ai * wi + aj * wj, nrm), wi - wj};
      TangentialHistory h{in.hx[k], in.hy[k], in.hz[k]};
      RollingHistory rh = rolling_spring(in, k);
      cov.fresh += norm2(h) == 0.0;
      const ContactResult r = scalar_evaluate(law, geo, kin, pair[k], h, rh, dt);
      const Vec3 nxf = cross(nrm, r.force);
      const Vec3 tj = -r.torque - aj * nxf, ti = r.torque - ai * nxf;
      cov.count(r.force, nrm, pair[k].friction, r.torque, Law::Rolling::kHasHistory ? rh : Vec3{}, pair[k].rolling,
                in.r_eff[k]);
      const double got[] = {b.fx[k], b.fy[k], b.fz[k], b.tix[k], b.tiy[k], b.tiz[k], b.tjx[k], b.tjy[k],
                            b.tjz[k], b.hx[k], b.hy[k], b.hz[k], b.overlap[k]};
      const double want[] = {r.force.x, r.force.y, r.force.z, ti.x, ti.y, ti.z, tj.x, tj.y, tj.z, h.x, h.y, h.z, delta};
      ASSERT_TRUE(same_outputs(got, want)) << "round " << round << " contact " << k;
      if constexpr (Law::Rolling::kHasHistory) {
        const double got_r[] = {b.rhx[k], b.rhy[k], b.rhz[k]}, want_r[] = {rh.x, rh.y, rh.z};
        ASSERT_TRUE(same_outputs(got_r, want_r)) << "rolling spring, round " << round << " contact " << k;
      }
    }
  }
  cov.expect(Law::Rolling::kHasHistory);
}

TYPED_TEST(LawBlock, WallBlockGivesTheScalarBits) {
  using Law = TypeParam;
  std::mt19937_64 g(1216);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  const Law law;
  const double dt = 1e-5;
  Covered cov;
  int moving = 0;
  for (int round = 0; round < 200; ++round) {
    WallBlock<Law> b;
    typename Law::Pair pair[kBlockSize];
    const int n = 1 + round % kBlockSize;
    const bool some_rolling = round % 5 != 0;
    for (int k = 0; k < n; ++k) {
      pair[k] = random_pair<Law>(g, b, k, some_rolling);
      const double ri = 0.005 + 0.02 * u01(g);
      const Vec3 nn = normalized(Vec3{u(g), u(g), u(g)});
      const double dist = ri * (1.0 - 0.01 * u01(g));
      b.nx[k] = nn.x, b.ny[k] = nn.y, b.nz[k] = nn.z, b.overlap[k] = ri - dist;
      b.arm[k] = wall_lever_arm<typename Law::Tangential>(ri, ri - dist, dist);
      b.ri[k] = ri, b.mass[k] = 0.05 * u01(g) + 1e-4;
      b.vx[k] = u(g), b.vy[k] = u(g), b.vz[k] = u(g);
      const double spin = k % 11 == 0 ? 0.0 : 50.0;  // no spin in some
      b.wx[k] = spin * u(g), b.wy[k] = spin * u(g), b.wz[k] = spin * u(g);
      // Walls at rest (planes, static meshes) and moving (a swinging gate).
      const bool still = k % 3 != 0;
      moving += !still;
      b.vwx[k] = still ? 0.0 : u(g), b.vwy[k] = still ? 0.0 : u(g), b.vwz[k] = still ? 0.0 : u(g);
      random_history(g, b, k, nn);
    }
    WallBlock<Law> in = b;
    evaluate_wall_block(law, b, n, dt, Law::rolls(pair, static_cast<std::size_t>(n)));
    for (int k = 0; k < n; ++k) {
      // The contact pass's scalar wall path, term by term.
      const Vec3 nrm{in.nx[k], in.ny[k], in.nz[k]};
      const double a = in.arm[k];
      const Vec3 wi{in.wx[k], in.wy[k], in.wz[k]};
      ContactGeometry geo{nrm, in.overlap[k], in.ri[k], in.mass[k]};
      if constexpr (Law::Rolling::kUsesInertia) geo.roll_inertia_kgm2 = rolling_inertia_wall(in.mass[k], in.ri[k]);
      const ContactKinematics kin{Vec3{in.vx[k], in.vy[k], in.vz[k]} - cross(a * wi, nrm) -
                                      Vec3{in.vwx[k], in.vwy[k], in.vwz[k]},
                                  wall_rolling_omega<Law>(wi, a, in.ri[k] - in.overlap[k])};
      TangentialHistory h{in.hx[k], in.hy[k], in.hz[k]};
      RollingHistory rh = rolling_spring(in, k);
      cov.fresh += norm2(h) == 0.0;
      const ContactResult r = scalar_evaluate(law, geo, kin, pair[k], h, rh, dt);
      const Vec3 ti = r.torque - a * cross(nrm, r.force);
      cov.count(r.force, nrm, pair[k].friction, r.torque, Law::Rolling::kHasHistory ? rh : Vec3{}, pair[k].rolling,
                in.ri[k]);
      const double got[] = {b.fx[k], b.fy[k], b.fz[k], b.tix[k], b.tiy[k], b.tiz[k], b.hx[k], b.hy[k], b.hz[k]};
      const double want[] = {r.force.x, r.force.y, r.force.z, ti.x, ti.y, ti.z, h.x, h.y, h.z};
      ASSERT_TRUE(same_outputs(got, want)) << "round " << round << " contact " << k;
      if constexpr (Law::Rolling::kHasHistory) {
        const double got_r[] = {b.rhx[k], b.rhy[k], b.rhz[k]}, want_r[] = {rh.x, rh.y, rh.z};
        ASSERT_TRUE(same_outputs(got_r, want_r)) << "rolling spring, round " << round << " contact " << k;
      }
    }
  }
  cov.expect(Law::Rolling::kHasHistory);
  EXPECT_GT(moving, 1000);
}

TEST(ContactLaw, SelectFormsGiveTheBranchFormsBits) {
  std::mt19937_64 g(1217);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int turned = 0, slid = 0;
  for (int k = 0; k < 20000; ++k) {
    const Vec3 n = normalized(Vec3{u(g), u(g), u(g)});
    // none, in the plane, tilted, along the normal
    Vec3 h = k % 4 == 0 ? Vec3{} : (k % 4 == 3 ? n * 1e-5 : Vec3{u(g), u(g), u(g)} * 1e-5);
    if (k % 4 == 1) h -= dot(h, n) * n;
    const Vec3 vt = Vec3{u(g), u(g), u(g)} * (k % 5 == 0 ? 0.0 : 0.1);
    Vec3 a = h, b = h;
    advance_tangential_history<true>(a, n, vt, 1e-5);
    advance_tangential_history<false>(b, n, vt, 1e-5);
    turned += dot(h, n) != 0.0;
    for (int c = 0; c < 3; ++c) ASSERT_TRUE(same_bits(a[c], b[c])) << k;
    Vec3 fa = a * -1e5, fb = fa, ha = a, hb = a;
    const double fn = 0.5 * u(g), mu = k % 7 == 0 ? 0.0 : 0.5 * (u(g) + 1.0);
    const bool sa = cap_at_coulomb_limit<true>(fa, ha, mu, fn), sb = cap_at_coulomb_limit<false>(fb, hb, mu, fn);
    ASSERT_EQ(sa, sb) << k;
    slid += sa;
    for (int c = 0; c < 3; ++c) ASSERT_TRUE(same_bits(fa[c], fb[c]) && same_bits(ha[c], hb[c])) << k;
  }
  EXPECT_GT(turned, 10000);
  EXPECT_GT(slid, 2000);
  EXPECT_LT(slid, 18000);
}

}  // namespace
