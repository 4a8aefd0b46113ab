// Motion on an incline against rigid-body theory (shared/VERIFICATION.md): sliding at
// g(sin θ − μ cos θ), rolling without slip at (5/7) g sin θ, at rest below the friction angle.
// The slope is the plane z = 0 with gravity tilted by θ, so "down-slope" is +x.
#include <gtest/gtest.h>

#include <numbers>

#include "helpers.hpp"

using namespace talus;
using namespace talus::test;

namespace {

constexpr double kG = 9.81, kR = 0.01, kRho = 2700;

struct InclineRun {
  double accel;          // down-slope acceleration of the centre, m/s²
  double displacement;   // down-slope travel over the run, m
  double slip;           // |v − ω r| at the end, m/s
};

InclineRun incline(double theta_deg, double mu, bool locked, double t_end = 0.4, double dt = 1e-5) {
  const double th = theta_deg * std::numbers::pi / 180.0;
  Particles p;
  auto s = sphere({0, 0, kR}, kR, kRho);
  s.rotation_locked = locked;
  p.add(s);
  SimulationConfig cfg = config(dt, {kG * std::sin(th), 0, -kG * std::cos(th)});
  cfg.skin_m = 2e-3;
  Simulation sim(cfg, one_material({}, 0.64, mu), HertzMindlin{}, {plane({0, 0, 0}, {0, 0, 1})},
                 std::move(p));
  // Let the normal contact settle (e = 0.64 damps the initial bounce), then measure.
  sim.step(static_cast<std::uint64_t>(0.1 / dt));
  const double x0 = sim.particles().x[0].x, v0 = sim.particles().v[0].x, t0 = sim.time_s();
  sim.step(static_cast<std::uint64_t>((t_end - 0.1) / dt));
  const Particles& q = sim.particles();
  // Rolling without slip at the contact point: v = ω (r − δ), and r − δ is the centre height.
  return {(q.v[0].x - v0) / (sim.time_s() - t0), q.x[0].x - x0,
          std::fabs(q.v[0].x - q.w[0].y * q.x[0].z)};
}

double sliding(double theta_deg, double mu) {
  const double th = theta_deg * std::numbers::pi / 180.0;
  return kG * (std::sin(th) - mu * std::cos(th));
}

TEST(Incline, LockedSphereSlidesAtCoulombRate) {
  for (double theta : {30.0, 45.0, 60.0}) {
    const auto r = incline(theta, 0.32, true);
    EXPECT_NEAR(r.accel, sliding(theta, 0.32), 0.01 * sliding(theta, 0.32)) << theta;
  }
  EXPECT_NEAR(sliding(45, 0.32), 4.717, 1e-3);
  EXPECT_NEAR(sliding(60, 0.32), 6.926, 1e-3);
}

TEST(Incline, LockedSphereStaysBelowFrictionAngle) {
  // tan 15° = 0.268 < μ = 0.32: static friction (the tangential spring) holds it.
  const auto r = incline(15.0, 0.32, true);
  EXPECT_LT(std::fabs(r.displacement), 1e-5);
  EXPECT_LT(std::fabs(r.accel), 1e-3);
}

TEST(Incline, FreeSphereRollsWithoutSlip) {
  // μ = 0.32 ≥ (2/7) tan θ for θ = 30° and 45°.
  for (double theta : {30.0, 45.0}) {
    const auto r = incline(theta, 0.32, false);
    const double expect = 5.0 / 7.0 * kG * std::sin(theta * std::numbers::pi / 180.0);
    EXPECT_NEAR(r.accel, expect, 0.01 * expect) << theta;
    EXPECT_LT(r.slip, 1e-4) << theta;
  }
}

TEST(Incline, FreeSphereSlipsAboveRollingThreshold) {
  // At 60° rolling needs μ ≥ 0.495; with 0.32 the sphere slides and spins up.
  const auto r = incline(60.0, 0.32, false);
  EXPECT_NEAR(r.accel, sliding(60, 0.32), 0.01 * sliding(60, 0.32));
  EXPECT_GT(r.slip, 0.1);
}

TEST(Incline, SlidingSphereOnFloorReachesFiveSevenths) {
  Particles p;
  p.add(sphere({0, 0, kR}, kR, kRho, {1.0, 0, 0}));
  SimulationConfig cfg = config(1e-5, {0, 0, -kG});
  Simulation sim(cfg, one_material({}, 0.64, 0.32), HertzMindlin{}, {plane({0, 0, 0}, {0, 0, 1})},
                 std::move(p));
  sim.step(50000);  // 0.5 s; rolling starts after 2 v0 / (7 μ g) = 0.091 s
  const Particles& q = sim.particles();
  EXPECT_NEAR(q.v[0].x, 5.0 / 7.0, 0.01 * 5.0 / 7.0);
  EXPECT_NEAR(q.w[0].y * kR, q.v[0].x, 1e-3);
}

}  // namespace
