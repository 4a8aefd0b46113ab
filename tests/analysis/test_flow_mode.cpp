// The dead zone and the flow mode (analysis/flow_mode.hpp) on planted fields and particle sets:
// a static block at the toe with material moving upstream of it is found (its mass, area,
// extent and onset after the hold time); a uniformly moving flow, a stopped one, and a block
// with only its downstream front moving have none; the order-keeping push-out and the
// overtaking override are told apart by the order measure; and the toe measure (ToeCrossings) on
// planted flows: a plug pushed across the toe, a front that stalls at the toe with the rest
// riding over it, and a late stall, which fix the definition and its threshold.
#include <gtest/gtest.h>

#include "analysis/flow_mode.hpp"

using namespace talus;

namespace {

FieldGrid toe_grid() {
  FieldGrid g;
  g.s_min_m = -1.0, g.s_max_m = 1.0, g.b_max_m = 0.2, g.cell_m = 0.02;
  g.y_min_m = -0.2, g.y_max_m = 0.2;
  return g;
}

// A field with a layer of material 0.04 m thick from s = -0.6 to 0.6 m moving at `speed`, and a
// still block (speed 0) of 10 × 2 cells from s = 0 to 0.2 m when `block`.
VelocityField planted(const FieldGrid& g, double speed, bool block) {
  VelocityField f;
  f.n_s = g.n_s(), f.n_h = g.n_b();
  const std::size_t n = static_cast<std::size_t>(f.n_s * f.n_h);
  f.count.assign(n, 0), f.mass_kg.assign(n, 0.0), f.speed_mps.assign(n, 0.0);
  f.v_s_mps.assign(n, 0.0), f.v_h_mps.assign(n, 0.0), f.solid_fraction.assign(n, 0.0);
  for (int is = 0; is < f.n_s; ++is)
    for (int ih = 0; ih < 2; ++ih) {
      const double s = g.s_min_m + (is + 0.5) * g.cell_m;
      if (s < -0.6 || s > 0.6) continue;
      const std::size_t k = static_cast<std::size_t>(is * f.n_h + ih);
      f.count[k] = 1, f.mass_kg[k] = 0.1;
      f.speed_mps[k] = block && s > 0.0 && s < 0.2 ? 0.0 : speed;
    }
  return f;
}

TEST(DeadZone, FindsAPlantedStillBlockAfterTheHoldTime) {
  const FieldGrid g = toe_grid();
  DeadZoneConfig c;  // 0.05 m/s, s in [-0.5, 0.5], held 0.02 s
  DeadZoneTracker t(c, g);
  DeadZoneFrame d;
  for (int k = 0; k <= 5; ++k) {
    d = t.add(0.002 * k, planted(g, 1.5, k >= 1));  // the block stops at t = 0.002 s
    if (k < 5) {
      EXPECT_EQ(d.cells, 0u) << "frame " << k;
    }
  }
  for (int k = 6; k <= 12; ++k) d = t.add(0.002 * k, planted(g, 1.5, true));
  EXPECT_TRUE(d.flowing);
  EXPECT_EQ(d.cells, 20u);
  EXPECT_NEAR(d.mass_kg, 2.0, 1e-12);
  EXPECT_NEAR(d.area_m2, 20 * 0.02 * 0.02, 1e-15);
  EXPECT_NEAR(d.s_min_m, 0.0, 1e-12);
  EXPECT_NEAR(d.s_max_m, 0.2, 1e-12);
  ASSERT_TRUE(t.onset_s());
  EXPECT_NEAR(*t.onset_s(), 0.022, 1e-12);  // still since 0.002 s, for 0.02 s
  EXPECT_NEAR(t.peak_mass_kg(), 2.0, 1e-12);
  // The block moves off again: gone at once, the peak and the last dead zone kept.
  d = t.add(0.026, planted(g, 1.5, false));
  EXPECT_EQ(d.cells, 0u);
  EXPECT_NEAR(t.peak_mass_kg(), 2.0, 1e-12);
  EXPECT_NEAR(t.final_mass_kg(), 2.0, 1e-12);
}

// The same still block with the material moving only downstream of it (a front spreading on
// the floor, nothing coming down the slope): a deposit forming, not a dead zone.
TEST(DeadZone, NoneWithoutMaterialMovingUpstream) {
  const FieldGrid g = toe_grid();
  DeadZoneTracker t(DeadZoneConfig{}, g);
  for (int k = 0; k < 30; ++k) {
    VelocityField f = planted(g, 1.5, true);
    for (int is = 0; is < f.n_s; ++is)
      for (int ih = 0; ih < f.n_h; ++ih) {
        const double s = g.s_min_m + (is + 0.5) * g.cell_m;
        if (s < 0.2) f.speed_mps[static_cast<std::size_t>(is * f.n_h + ih)] = 0.0;  // all still up to the block's front
      }
    const DeadZoneFrame d = t.add(0.002 * k, f);
    EXPECT_TRUE(d.flowing);  // the front still moves
    EXPECT_EQ(d.cells, 0u);
  }
  EXPECT_FALSE(t.onset_s());
  // Only the block, its lower row still and the following debris riding over it (the upper
  // row moving), nothing upstream: a dead zone, the override at the toe.
  DeadZoneTracker over(DeadZoneConfig{}, g);
  DeadZoneFrame d;
  for (int k = 0; k < 30; ++k) {
    VelocityField f = planted(g, 0.0, false);
    for (int is = 0; is < f.n_s; ++is) {
      const double s = g.s_min_m + (is + 0.5) * g.cell_m;
      for (int ih = 0; ih < f.n_h; ++ih)
        if (!(s > 0.0 && s < 0.2)) {
          f.count[static_cast<std::size_t>(is * f.n_h + ih)] = 0;
          f.mass_kg[static_cast<std::size_t>(is * f.n_h + ih)] = 0.0;
        }
      if (s > 0.0 && s < 0.2) {  // the upper cell moves, and carries more than 5 % of the mass in each column
        f.speed_mps[static_cast<std::size_t>(is * f.n_h + 1)] = 2.0;
        f.mass_kg[static_cast<std::size_t>(is * f.n_h + 1)] = 0.2;
      }
    }
    d = over.add(0.002 * k, f);
  }
  EXPECT_EQ(d.cells, 10u);  // the lower cells under it
  EXPECT_NEAR(d.mass_kg, 1.0, 1e-12);
}

TEST(DeadZone, NoneInAUniformlyMovingFlowNorOnceEverythingStops) {
  const FieldGrid g = toe_grid();
  DeadZoneTracker moving(DeadZoneConfig{}, g);
  for (int k = 0; k < 50; ++k) EXPECT_EQ(moving.add(0.002 * k, planted(g, 0.8, false)).cells, 0u);
  EXPECT_FALSE(moving.onset_s());
  // Everything at rest: not a dead zone (nothing upstream moves) however long it stays.
  DeadZoneTracker stopped(DeadZoneConfig{}, g);
  for (int k = 0; k < 50; ++k) {
    const DeadZoneFrame d = stopped.add(0.002 * k, planted(g, 0.0, false));
    EXPECT_FALSE(d.flowing);
    EXPECT_EQ(d.cells, 0u);
  }
  EXPECT_FALSE(stopped.onset_s());
  // A still block far up the slope (outside [-0.5, 0.5]) is not at the toe.
  DeadZoneConfig far;
  far.s_min_m = 0.3, far.s_max_m = 0.5;
  DeadZoneTracker elsewhere(far, g);
  for (int k = 0; k < 50; ++k) EXPECT_EQ(elsewhere.add(0.002 * k, planted(g, 1.5, true)).cells, 0u);
}

constexpr double kTheta = 45.0;

// 100 particles in a column on the slope at the release (s from -1.0 to -0.5, downstream
// first = released first), ending on the floor.
std::vector<FieldParticle> released() {
  std::vector<FieldParticle> ps;
  const double c = std::cos(kTheta * 3.14159265358979323846 / 180.0), s = std::sin(kTheta * 3.14159265358979323846 / 180.0);
  for (int k = 0; k < 100; ++k) {
    const double along = -1.0 + 0.005 * k;
    ps.push_back({{along * c, 0.0, -along * s + 0.02}, {}, 0.01, 1e-6, static_cast<std::uint64_t>(k)});
  }
  return ps;
}

TEST(FlowOrder, PushOutKeepsTheOrderOverrideReversesIt) {
  const std::vector<FieldParticle> start = released();
  // Push-out: each ends 1.5 m on from where it was, the first released farthest.
  std::vector<FieldParticle> pushed, over;
  for (const FieldParticle& p : start) {
    const double s0 = ground_coordinates(p.centre_m, kTheta).s_m;
    pushed.push_back({{s0 + 1.5 + 1.0, 0.0, 0.02}, {}, p.mass_kg, p.volume_m3, p.tag});
    // Override: the front stalls at the toe (s 0.1..0.2), the rest rides over it and beyond, the
    // last released farthest and highest.
    const double rank = (s0 + 1.0) / 0.5;  // 0 last released .. 1 first
    over.push_back(rank > 0.8 ? FieldParticle{{0.1 + 0.5 * (rank - 0.8), 0.0, 0.01}, {}, p.mass_kg, p.volume_m3, p.tag}
                              : FieldParticle{{0.3 + 0.8 * (0.8 - rank), 0.0, 0.05}, {}, p.mass_kg, p.volume_m3, p.tag});
  }
  const FlowModeResult a = flow_mode(start, pushed, kTheta);
  EXPECT_EQ(a.mode, "kept");
  EXPECT_NEAR(a.rank_correlation, 1.0, 1e-12);
  EXPECT_GT(a.first_final_s_m, a.last_final_s_m);
  const FlowModeResult b = flow_mode(start, over, kTheta);
  EXPECT_EQ(b.mode, "reversed");
  EXPECT_LT(b.rank_correlation, -0.2);
  EXPECT_LT(b.first_final_s_m, b.last_final_s_m);
  EXPECT_LT(b.first_final_h_m, b.last_final_h_m);
  EXPECT_EQ(b.particles, 100u);
  // A particle lost on the way is left out; fewer than three seen: no mode.
  over.pop_back();
  EXPECT_EQ(flow_mode(start, over, kTheta).particles, 99u);
  EXPECT_EQ(flow_mode(start, {over[0], over[1]}, kTheta).mode, "none");
}

// A point and a velocity given in the ground's coordinates (s along the ground from the toe,
// h normal to it; the slope for s < 0, the floor beyond), for planting flows.
FieldParticle on_ground(double s, double h, double v_s, std::uint64_t tag, double mass = 0.01) {
  const double th = kTheta * 3.14159265358979323846 / 180.0;
  const Vec3 t{std::cos(th), 0.0, -std::sin(th)}, n{std::sin(th), 0.0, std::cos(th)};
  if (s >= 0.0) return {{s, 0.0, h}, {v_s, 0.0, 0.0}, mass, 1e-6, tag};
  return {t * s + n * h, t * v_s, mass, 1e-6, tag};
}

// 100 particles queued on the slope (s0 = −0.05 − 0.01 k, k = 0 nearest the toe: released
// first), moving down at 1 m/s. The first `front` travel along the bottom (h = 0.01 m) and stop
// all at one moment, k at s = last_stop + 0.01 (front − 1 − k); the rest ride at h = 0.06 m, 0.1 m
// behind (at that height a particle passes the toe's section, x = 0, at s = −h), and stop at
// s = 1.5 + 0.01 k. Frames every 2 ms for 2 s.
ToeCrossingResult planted_flow(int front, double last_stop) {
  std::vector<FieldParticle> start;
  for (int k = 0; k < 100; ++k)
    start.push_back(on_ground(-0.05 - 0.01 * k - (k < front ? 0.0 : 0.1), k < front ? 0.01 : 0.06, 0.0,
                              static_cast<std::uint64_t>(k)));
  ToeCrossings toe(ToeCrossingConfig{}, kTheta, start);
  for (int f = 1; f <= 1000; ++f) {
    const double t = 0.002 * f;
    std::vector<FieldParticle> ps;
    for (int k = 0; k < 100; ++k) {
      const bool base = k < front;
      const double s0 = -0.05 - 0.01 * k - (base ? 0.0 : 0.1), stop = base ? last_stop + 0.01 * (front - 1 - k) : 1.5 + 0.01 * k;
      const double s = std::min(s0 + t, stop);
      ps.push_back(on_ground(s, base ? 0.01 : 0.06, s < stop ? 1.0 : 0.0, static_cast<std::uint64_t>(k)));
    }
    toe.add(t, ps);
  }
  return toe.result();
}

TEST(FlowMode, PlantedPushOutOverrideAndLateStallAreToldApart) {
  // Push-out: the whole queue along the bottom, still moving as it crosses; nothing stops at
  // the toe (the last one stops at s = 0.28 m, beyond the base's window).
  const ToeCrossingResult push = planted_flow(100, 0.28);
  EXPECT_EQ(push.mode, "push_out");
  ASSERT_TRUE(push.view.ratio());
  EXPECT_NEAR(*push.view.ratio(), 1.0, 1e-12);  // the base moves with the debris crossing it
  EXPECT_NEAR(push.crossed_mass_kg, 1.0, 1e-12);
  EXPECT_EQ(push.over_stalled_mass_kg, 0.0);
  EXPECT_FALSE(push.first_stall_s);
  // Override: the first 30 stop at s = 0.27 .. −0.02 (the 28 stopping at s ≥ 0 have crossed),
  // all at t = 0.32 s; the base at the toe is then still, and the 70 behind ride over it:
  // 70 / 98 of the mass crossing crosses over a stalled base.
  const ToeCrossingResult over = planted_flow(30, -0.02);
  EXPECT_EQ(over.mode, "override");
  EXPECT_NEAR(over.crossed_mass_kg, 0.98, 1e-12);
  EXPECT_NEAR(over.share, 70.0 / 98.0, 1e-12);
  // The 28 crossed with the base moving along (ratio 1 each), the 70 over it at rest (0).
  EXPECT_NEAR(*over.view.ratio(), 28.0 / 98.0, 1e-12);
  EXPECT_NEAR(*over.whole.ratio(), 28.0 / 98.0, 1e-12);
  ASSERT_TRUE(over.first_stall_s);
  EXPECT_NEAR(*over.first_stall_s, 0.32, 0.0021);
  ASSERT_TRUE(over.first_crossing_s);
  EXPECT_LT(*over.first_crossing_s, *over.first_stall_s);
  // A late stall: the first 85 cross along the bottom (83 of them) and stop, the base stalls only
  // then (t = 0.87 s), and the last 15 ride over it: a dead zone that forms late leaves the flow
  // a push-out (15 / 98 < 0.5).
  const ToeCrossingResult late = planted_flow(85, -0.02);
  EXPECT_EQ(late.mode, "push_out");
  EXPECT_NEAR(late.share, 15.0 / 98.0, 1e-12);
  EXPECT_NEAR(*late.view.ratio(), 83.0 / 98.0, 1e-12);
  ASSERT_TRUE(late.first_stall_s);
  EXPECT_NEAR(*late.first_stall_s, 0.87, 0.0021);
  // The threshold lies between: half the queue stalled at the toe, half riding over, is 50 / 98.
  EXPECT_EQ(planted_flow(50, -0.02).mode, "override");
  EXPECT_EQ(planted_flow(52, -0.02).mode, "push_out");  // 48 / 98
}

// A base of 6 particles lying at the toe (s from −0.025 to 0.025 m, h = 0.01 m) that creeps at
// `base_mps` (positions held: a planted frame set, a base fed as fast as it moves on), and 50
// particles riding over it at h = 0.06 m and 1 m/s. At y = `y` (metres), or half at −0.1 m with
// the base creeping at `base_mps` and half at +0.1 m with it at `other_mps`.
ToeCrossingResult planted_creep(double base_mps, double other_mps, const ToeCrossingConfig& cfg = {}) {
  const auto at = [](FieldParticle p, double y) {
    p.centre_m.y = y;
    return p;
  };
  const auto frame = [&](double t) {
    std::vector<FieldParticle> ps;
    for (int side = 0; side < 2; ++side) {
      const double y = side ? 0.1 : -0.1, v = side ? other_mps : base_mps;
      const std::uint64_t tag0 = side ? 1000 : 0;
      for (int k = 0; k < 6; ++k) ps.push_back(at(on_ground(-0.025 + 0.01 * k, 0.01, v, tag0 + k), y));
      for (int k = 0; k < 50; ++k) ps.push_back(at(on_ground(-0.1 - 0.01 * k + t, 0.06, 1.0, tag0 + 100 + k), y));
    }
    return ps;
  };
  ToeCrossings toe(cfg, kTheta, frame(0.0));
  for (int f = 1; f <= 500; ++f) toe.add(0.002 * f, frame(0.002 * f));
  return toe.result();
}

TEST(FlowMode, ABaseThatCreepsIsToldFromOneThatMovesWithTheFlow) {
  // The base never stalls (its speed stays above 0.05 m/s), so no mass crosses over a stalled
  // base, but the debris rides over a base that lags it: override below half its speed.
  const ToeCrossingResult slow = planted_creep(0.3, 0.3);
  EXPECT_EQ(slow.mode, "override");
  EXPECT_NEAR(*slow.view.ratio(), 0.3, 1e-12);
  EXPECT_NEAR(slow.crossed_mass_kg, 1.0, 1e-12);  // the 100 riders (the base's 6 at s >= 0 never cross)
  EXPECT_EQ(slow.share, 0.0);
  EXPECT_FALSE(slow.first_stall_s);
  EXPECT_EQ(planted_creep(0.45, 0.45).mode, "override");
  EXPECT_EQ(planted_creep(0.55, 0.55).mode, "push_out");
  EXPECT_EQ(planted_creep(0.9, 0.9).mode, "push_out");
  // A base at rest: the ratio is 0 and the share 1.
  const ToeCrossingResult still = planted_creep(0.0, 0.0);
  EXPECT_EQ(still.view.ratio(), 0.0);
  EXPECT_NEAR(still.share, 1.0, 1e-12);
}

TEST(FlowMode, TheViewThroughTheWallDecidesAndTheWholeWidthIsBesideIt) {
  // Seen through the wall at y < 0 (the slab −0.15 .. −0.05 m) the base creeps at 0.2 of the
  // debris' speed; at y > 0 it moves with it. Over the whole width the base's mean is 0.6.
  ToeCrossingConfig wall;
  wall.view_y_min_m = -0.15, wall.view_y_max_m = -0.05;
  const ToeCrossingResult r = planted_creep(0.2, 1.0, wall);
  EXPECT_NEAR(*r.view.ratio(), 0.2, 1e-12);
  EXPECT_NEAR(r.view.mass_kg, 0.5, 1e-12);
  EXPECT_NEAR(*r.whole.ratio(), 0.6, 1e-12);
  EXPECT_NEAR(r.whole.mass_kg, 1.0, 1e-12);
  EXPECT_EQ(r.mode, "override");
  wall.view_y_min_m = 0.05, wall.view_y_max_m = 0.15;  // the other wall
  EXPECT_EQ(planted_creep(0.2, 1.0, wall).mode, "push_out");
  // Nothing crosses in the view: the whole width decides.
  wall.view_y_min_m = 0.5, wall.view_y_max_m = 0.6;
  const ToeCrossingResult none = planted_creep(0.2, 1.0, wall);
  EXPECT_FALSE(none.view.ratio());
  EXPECT_EQ(none.mode, "push_out");
}

TEST(FlowMode, ACrossingCountsOnceAndNeverFromBeyondTheToe) {
  // One particle released beyond the toe (never counts), one that crosses, comes back and
  // crosses again (counts once), one that never reaches the toe.
  const std::vector<FieldParticle> start{on_ground(0.2, 0.01, 0, 1), on_ground(-0.1, 0.01, 0, 2),
                                         on_ground(-0.5, 0.01, 0, 3)};
  ToeCrossings toe(ToeCrossingConfig{}, kTheta, start);
  const double path[] = {-0.05, 0.05, -0.05, 0.05, 0.1};
  for (int f = 0; f < 5; ++f)
    toe.add(0.002 * (f + 1), {on_ground(0.2 + 0.01 * f, 0.01, 1, 1), on_ground(path[f], 0.01, 1, 2),
                              on_ground(-0.4, 0.01, 1, 3)});
  const ToeCrossingResult r = toe.result();
  EXPECT_NEAR(r.crossed_mass_kg, 0.01, 1e-15);
  EXPECT_EQ(r.frames, 5u);
  // Nothing at all crossing: no mode.
  ToeCrossings none(ToeCrossingConfig{}, kTheta, {start[2]});
  none.add(0.002, {on_ground(-0.4, 0.01, 1, 3)});
  EXPECT_EQ(none.result().mode, "none");
}

}  // namespace
