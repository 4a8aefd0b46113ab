// The vectorised free rotation of many bodies (rotate_free_many) against rotate_free one body
// at a time: the same bits for orientation and angular momentum, over slow and fast spins
// (both Taylor series and the library's sin and cos), axes at rest and block remainders, so
// that clump runs keep their state hashes whichever is used. And the vectorised placement of a
// body's spheres (x = X + R a, v = V + ω × R a, ω) against the scalar formulas, bit for bit.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <random>
#include <vector>

#include "engine/simulation.hpp"
#include "helpers.hpp"
#include "integrate/rigid_body.hpp"
#include "particles/clump_template.hpp"

using namespace talus;

namespace {

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// rotate_free_many on the bodies against rotate_free one body at a time: the same bits for
// orientation and angular momentum, or the first output that differs.
testing::AssertionResult many_gives_scalar_bits(std::vector<Quat> q, std::vector<Vec3> pi, const std::vector<Vec3>& ii,
                                                double dt) {
  const std::size_t n = q.size();
  std::vector<Quat> q1 = q;
  std::vector<Vec3> pi1 = pi;
  for (std::size_t b = 0; b < n; ++b) rotate_free(q1[b], pi1[b], ii[b], dt);
  rotate_free_many(q.data(), pi.data(), ii.data(), n, dt);
  for (std::size_t b = 0; b < n; ++b) {
    const double got[] = {q[b].w, q[b].x, q[b].y, q[b].z, pi[b].x, pi[b].y, pi[b].z};
    const double want[] = {q1[b].w, q1[b].x, q1[b].y, q1[b].z, pi1[b].x, pi1[b].y, pi1[b].z};
    for (int k = 0; k < 7; ++k)
      if (!same_bits(got[k], want[k]))
        return testing::AssertionFailure() << "body " << b << " output " << k << ": " << got[k] << " vs " << want[k];
  }
  return testing::AssertionSuccess();
}

TEST(RigidBlock, RotateFreeManyGivesTheScalarBits) {
  std::mt19937_64 g(1217);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  const double dt = 1e-5;
  int zero_axis = 0, fast = 0, compared = 0;
  for (int round = 0; round < 100; ++round) {
    const std::size_t n = 1 + static_cast<std::size_t>(round) * 7 % 53;  // remainders of 16
    std::vector<Quat> q(n);
    std::vector<Vec3> pi(n), ii(n);
    for (std::size_t b = 0; b < n; ++b) {
      Quat a{u(g), u(g), u(g), u(g)};
      const double s = 1.0 / std::sqrt(a.w * a.w + a.x * a.x + a.y * a.y + a.z * a.z);
      q[b] = {a.w * s, a.x * s, a.y * s, a.z * s};
      ii[b] = Vec3{1.0 + u01(g), 1.0 + u01(g), 1.0 + u01(g)} * 1e5;  // 1/kg m², a 20 mm rock
      // Half angles per sub-step from 1e-9 (short series) through 1e-3..1e-2 (long series) to
      // above 1e-2 (the library), and an axis with no spin (no rotation about it).
      const double scale = std::pow(10.0, -9.0 + 8.5 * u01(g)) / (0.5 * dt * 1e5);
      pi[b] = Vec3{u(g), u(g), u(g)} * scale;
      // No spin about y, as +0 or −0: a rotation by zero must leave the sign of a zero alone.
      if (b % 5 == 0) pi[b].y = (b % 10 == 0) ? -0.0 : 0.0, ++zero_axis;
      if (b % 15 == 0) pi[b].z = -0.0;  // then the x rotation turns (−0, −0): no change either
      fast += std::fabs(0.25 * dt * pi[b].x * ii[b].x) >= 1e-2;
    }
    ASSERT_TRUE(many_gives_scalar_bits(q, pi, ii, dt)) << "round " << round;
    compared += static_cast<int>(n);
  }
  EXPECT_GT(compared, 2000);
  EXPECT_GT(zero_axis, 300);
  EXPECT_GT(fast, 50);
}

// Blocks of slow bodies only, the usual case, which rotate_free_many runs without the long
// series: half angles up to the short series' bound of 1e-3 and just past it (the block's test
// of |π| must send those to the general lanes), the same bits as one body at a time.
TEST(RigidBlock, SlowBlocksGiveTheScalarBits) {
  std::mt19937_64 g(3301);
  std::uniform_real_distribution<double> u(-1.0, 1.0), u01(0.0, 1.0);
  const double dt = 1e-5;
  int compared = 0, near_bound = 0;
  for (int round = 0; round < 200; ++round) {
    const std::size_t n = 16 + static_cast<std::size_t>(round) % 17;
    std::vector<Quat> q(n);
    std::vector<Vec3> pi(n), ii(n);
    // This round's largest half angle: 1e-9 .. 1e-3, a quarter of the rounds within 1 % of it.
    const double top = round % 4 == 0 ? 1e-3 * (0.99 + 0.02 * u01(g)) : std::pow(10.0, -9.0 + 6.0 * u01(g));
    near_bound += round % 4 == 0;
    for (std::size_t b = 0; b < n; ++b) {
      q[b] = normalized(Quat{u(g), u(g), u(g), u(g)});
      ii[b] = Vec3{1.0 + u01(g), 1.0 + u01(g), 1.0 + u01(g)} * 1e5;
      const Vec3 dir = normalized(Vec3{u(g), u(g), u(g)});
      // |π| so that dt/2 |π| |1/I| (the block's bound on the half angles of the five turns) is
      // `top` for one body of the block and below it for the others.
      pi[b] = dir * (top * (b == 0 ? 1.0 : u01(g)) / (0.5 * dt * norm(ii[b])));
    }
    ASSERT_TRUE(many_gives_scalar_bits(q, pi, ii, dt)) << "round " << round;
    compared += static_cast<int>(n);
  }
  EXPECT_GT(compared, 4000);
  EXPECT_EQ(near_bound, 50);
}

TEST(RigidBlock, PlacedSpheresGiveTheScalarBits) {
  std::mt19937_64 g(4099);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const ClumpTemplate rock = generate_ellipsoid_clump("rock", {1.0, 0.75, 0.55}, 6);
  Particles p;
  Bodies bd;
  for (int k = 0; k < 40; ++k) {  // far apart: free flight, no contacts
    ClumpPlacement c;
    c.position_m = Vec3{static_cast<double>(k), u(g), u(g)} * 0.5;
    c.velocity_mps = Vec3{u(g), u(g), u(g)} * 3.0;
    c.angular_velocity_radps = Vec3{u(g), u(g), u(g)} * 40.0;
    c.orientation = normalized(Quat{u(g), u(g), u(g), u(g)});
    c.scale = 0.02;
    c.mass_kg = 0.1;
    add_clump(rock, c, p, bd);
  }
  Simulation sim(test::config(1e-5, {0, 0, -9.81}), test::one_material({}, 0.5, 0.3), HertzMindlin{}, {},
                 std::move(p), std::move(bd));
  int compared = 0;
  for (int round = 0; round < 3; ++round) {
    if (round) sim.step(57);  // the spheres are placed again after each step's rotation
    const Particles& q = sim.particles();
    const Bodies& b = sim.bodies();
    for (std::size_t k = 0; k < q.size(); ++k) {
      const std::uint32_t i = q.body[k];
      const Mat3 R = rotation_matrix(b.q[i]);
      const Vec3 om = R * Vec3{b.pi[i].x * b.inv_inertia[i].x, b.pi[i].y * b.inv_inertia[i].y,
                               b.pi[i].z * b.inv_inertia[i].z};
      const Vec3 r = R * q.offset[k];
      const Vec3 want[] = {b.x[i] + r, b.v[i] + cross(om, r), om};
      const Vec3 got[] = {q.x[k], q.v[k], q.w[k]};
      for (int a = 0; a < 3; ++a)
        for (int c = 0; c < 3; ++c)
          ASSERT_TRUE(same_bits(got[a][c], want[a][c]))
              << "round " << round << " sphere " << k << " output " << a << "." << c << ": " << got[a][c]
              << " vs " << want[a][c];
      ++compared;
    }
  }
  EXPECT_EQ(compared, 3 * 40 * 6);
}

}  // namespace
