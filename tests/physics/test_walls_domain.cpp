// Walls that disappear, rectangle edges, rolling resistance, and particles leaving the domain.
#include <gtest/gtest.h>

#include <numbers>

#include "helpers.hpp"
#include "io/vtk.hpp"

using namespace talus;
using namespace talus::test;

namespace {

Wall rectangle(Vec3 origin, Vec3 e1, Vec3 e2) {
  Wall w;
  w.type = WallType::Rectangle;
  w.name = "rect";
  w.point = origin;
  w.len1 = norm(e1);
  w.len2 = norm(e2);
  w.u1 = e1 * (1.0 / w.len1);
  w.u2 = e2 * (1.0 / w.len2);
  w.normal = cross(w.u1, w.u2);
  return w;
}

TEST(Walls, RemovedWallLetsTheSphereFallAtItsTime) {
  Particles p;
  p.add(sphere({0, 0, 0.01}, 0.01, 2700));  // settles on the "gate" within a few ms
  std::vector<Wall> walls{plane({0, 0, 0}, {0, 0, 1})};
  walls[0].remove_at_s = 0.05;
  Simulation sim(config(1e-5, {0, 0, -9.81}), one_material({}, 0.3, 0.5), HertzMindlin{}, walls,
                 std::move(p));
  sim.step(4000);  // 0.04 s: still held
  EXPECT_GT(sim.particles().x[0].z, 0.009);
  EXPECT_TRUE(sim.walls()[0].active);
  sim.step(6000);  // 0.1 s: free fall for 0.05 s
  EXPECT_FALSE(sim.walls()[0].active);
  EXPECT_NEAR(sim.particles().v[0].z, -9.81 * 0.05, 0.02 * 9.81 * 0.05);
}

TEST(Walls, RectangleEdgeReboundsAlongTheEdgeNormal) {
  // A square board in the plane z = 0, x in [0, 1]; the sphere comes down at 45° onto the
  // edge x = 0 from the side (x < 0), so it touches the edge, not the face.
  const double r = 0.01, e = 0.64, v = 1.0;
  Particles p;
  const Vec3 dir = normalized(Vec3{1, 0, -1});
  const Vec3 x0 = Vec3{0, 0.5, 0} - dir * (r * 1.01);
  p.add(sphere(x0, r, 2700, dir * v));
  Simulation sim(config(2e-6), one_material({}, e, 0.0), HertzMindlin{},
                 {rectangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0})}, std::move(p));
  sim.step(20000);
  // Frictionless edge contact: the velocity reverses along the edge normal (−dir) with e.
  EXPECT_NEAR(dot(sim.particles().v[0], -dir), e * v, 0.01 * e * v);
  EXPECT_NEAR(norm(sim.particles().v[0] - dot(sim.particles().v[0], dir) * dir), 0.0, 1e-6);
}

TEST(Walls, SphereOnFaceOfRectangleMatchesPlane) {
  auto run = [](Wall w) {
    Particles p;
    p.add(sphere({0.3, 0.4, 0.0101}, 0.01, 2700, {0.2, 0, 0}));
    Simulation sim(config(1e-5, {0, 0, -9.81}), one_material({}, 0.5, 0.3), HertzMindlin{}, {w},
                   std::move(p));
    sim.step(20000);
    return sim.particles().x[0];
  };
  const Vec3 a = run(plane({0, 0, 0}, {0, 0, 1}));
  const Vec3 b = run(rectangle({0, 0, 0}, {1, 0, 0}, {0, 1, 0}));
  EXPECT_LT(norm(a - b), 1e-12);
}

TEST(RollingResistance, CdtDeceleratesARollingSphereAtFiveSeventhsMuRG) {
  // Resistive torque μ_r N R on a sphere rolling without slip: a = −(5/7) μ_r g.
  const double r = 0.01, g = 9.81, mu_r = 0.05, v0 = 1.0;
  Particles p;
  p.add(sphere({0, 0, r}, r, 2700, {v0, 0, 0}, {0, v0 / r, 0}));
  Simulation sim(config(1e-5, {0, 0, -g}), one_material({}, 0.5, 0.5, mu_r), HertzMindlin{},
                 {plane({0, 0, 0}, {0, 0, 1})}, std::move(p));
  sim.step(5000);
  const double va = sim.particles().v[0].x, ta = sim.time_s();
  sim.step(10000);
  const double a = (sim.particles().v[0].x - va) / (sim.time_s() - ta);
  EXPECT_NEAR(a, -5.0 / 7.0 * mu_r * g, 0.02 * 5.0 / 7.0 * mu_r * g);
}

TEST(Domain, ParticleLeavingTheDomainIsRemovedAndCounted) {
  Particles p;
  p.add(sphere({0, 0, 0.5}, 0.01, 2700, {5, 0, 0}));
  p.add(sphere({0, 0.2, 0.5}, 0.02, 2700));
  const double m_out = p.mass[0], m_total = p.mass[0] + p.mass[1];
  SimulationConfig cfg = config(1e-4);
  cfg.domain_min_m = {-1, -1, -1};
  cfg.domain_max_m = {1, 1, 1};
  Simulation sim(cfg, one_material({}, 0.5, 0.5), HertzMindlin{}, {}, std::move(p));
  sim.step(3000);  // the first one crosses x = 1 at t = 0.2 s
  EXPECT_EQ(sim.particles().size(), 1u);
  EXPECT_EQ(sim.lost_count(), 1u);
  EXPECT_DOUBLE_EQ(sim.lost_mass_kg(), m_out);
  EXPECT_DOUBLE_EQ(sim.total_mass_kg() + sim.lost_mass_kg(), m_total);
  EXPECT_EQ(sim.particles().tag[0], 1u);
  // The record says which particle went, when, where and through which face.
  ASSERT_EQ(sim.losses().size(), 1u);
  const Simulation::Loss& l = sim.losses()[0];
  EXPECT_EQ(l.tag, 0u);
  EXPECT_FALSE(l.clump);
  EXPECT_DOUBLE_EQ(l.mass_kg, m_out);
  EXPECT_GE(l.time_s, 0.2);
  EXPECT_LE(l.time_s, 0.2005);  // removed at the first check after it crossed
  EXPECT_NEAR(l.x_m.x, 1.0 + 5.0 * (l.time_s - 0.2), 1e-9);
  EXPECT_EQ(exit_face(l.x_m, cfg.domain_min_m, cfg.domain_max_m), "x+");
  EXPECT_EQ(exit_face({0, 0, -1.5}, cfg.domain_min_m, cfg.domain_max_m), "z-");
}

}  // namespace
