// Triangle-mesh walls against the analytic plane and contact theory: one force per smooth patch
// wherever a sphere sits, no spike rolling across edges, restitution off convex edges and
// vertices, moving meshes carrying particles, the gate's schedule.
#include <gtest/gtest.h>

#include <numbers>

#include "helpers.hpp"

using namespace talus;
using namespace talus::test;

namespace {

constexpr double kR = 0.01, kRho = 2700, kG = 9.81;

MeshSet square(double half, double h, MeshMotion motion = {}) {
  MeshWall w;
  w.name = "square";
  append_rectangle(w.mesh, {-half, -half, 0}, {2 * half, 0, 0}, {0, 2 * half, 0}, h);
  w.motion = motion;
  MeshSet m;
  m.meshes.push_back(w);
  return m;
}

struct Pair {
  Vec3 f_plane, f_mesh, t_plane, t_mesh;
};

Pair one_evaluation(Vec3 x, Vec3 v, Vec3 w) {
  auto run = [&](bool mesh) {
    Particles p;
    p.add(sphere(x, kR, kRho, v, w));
    SimulationConfig cfg = config(1e-5);
    Simulation sim(cfg, one_material({}, 0.5, 0.3), HertzMindlin{},
                   mesh ? std::vector<Wall>{} : std::vector<Wall>{plane({0, 0, 0}, {0, 0, 1})}, std::move(p),
                   {}, mesh ? square(0.1, 0.02) : MeshSet{});
    sim.step(3);  // three steps: the tangential spring is loaded too
    return std::pair{sim.particles().f[0], sim.particles().t[0]};
  };
  const auto a = run(false), b = run(true);
  return {a.first, b.first, a.second, b.second};
}

TEST(MeshContact, SameForceAsThePlaneWhereverTheSphereSits) {
  const double z = kR - 2e-5;
  for (const Vec3 at : {Vec3{0.013, 0.027, z},    // inside a triangle
                        Vec3{0.02, 0.031, z},     // on a grid edge
                        Vec3{0.005, 0.005, z},    // on a cell's diagonal
                        Vec3{0.02, 0.04, z},      // on a vertex shared by six triangles
                        Vec3{0.02 + 1e-5, 0.04 + 2e-6, z}}) {  // just off that vertex
    const Pair r = one_evaluation(at, {0.05, -0.02, -0.01}, {1, 2, 3});
    ASSERT_GT(norm(r.f_plane), 0.1);
    EXPECT_LT(norm(r.f_mesh - r.f_plane), 1e-9 * norm(r.f_plane)) << at.x << " " << at.y;
    EXPECT_LT(norm(r.t_mesh - r.t_plane), 1e-9 * norm(r.t_plane) + 1e-15) << at.x << " " << at.y;
  }
}

TEST(MeshContact, RollingAcrossEdgesHasNoSpike) {
  const double th = 20 * std::numbers::pi / 180;
  const Vec3 g{kG * std::sin(th), 0.0, -kG * std::cos(th)};
  const double m = kRho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  auto make = [&](bool mesh) {
    Particles p;
    p.add(sphere({-0.18, 0.003, kR - 1.5e-5}, kR, kRho));
    SimulationConfig cfg = config(1e-5, g);
    cfg.skin_m = 2e-3;
    return std::make_unique<Simulation>(cfg, one_material({}, 0.5, 0.5), HertzMindlin{},
                                        mesh ? std::vector<Wall>{} : std::vector<Wall>{plane({0, 0, 0}, {0, 0, 1})},
                                        std::move(p), Bodies{}, mesh ? square(0.2, 0.01) : MeshSet{});
  };
  auto a = make(false), b = make(true);
  a->step(5000);  // let the first contact settle
  b->step(5000);
  double worst = 0;
  for (int k = 0; k < 25000; ++k) {
    b->step(1);
    const double n = b->particles().f[0].z + m * kG * std::cos(th);  // contact normal force
    worst = std::max(worst, std::fabs(n - m * kG * std::cos(th)) / (m * kG * std::cos(th)));
  }
  a->step(25000);
  EXPECT_LT(worst, 0.01);
  EXPECT_GT(b->particles().x[0].x, -0.12);  // rolled 6 cm or more: across 6+ rows of 1 cm triangles
  EXPECT_NEAR(b->particles().v[0].x, a->particles().v[0].x, 1e-6 * a->particles().v[0].x);
  EXPECT_NEAR(b->particles().v[0].x, 5.0 / 7.0 * kG * std::sin(th) * 0.3, 0.01 * a->particles().v[0].x);
}

double rebound_speed(MeshSet mesh, Vec3 x0, Vec3 dir, double e) {
  Particles p;
  p.add(sphere(x0, kR, kRho, dir * 1.0));
  SimulationConfig cfg = config(1e-6);
  cfg.skin_m = 2e-3;
  Simulation sim(cfg, one_material({}, e, 0.3), HertzMindlin{}, {}, std::move(p), {}, std::move(mesh));
  sim.step(8000);
  return -dot(sim.particles().v[0], dir);
}

TEST(MeshContact, ConvexEdgeAndVertexReboundWithRestitution) {
  // A roof: two boards meeting at a ridge along y; a sphere falls straight onto the ridge.
  MeshWall roof;
  roof.name = "roof";
  append_rectangle(roof.mesh, {-0.05, -0.05, -0.05}, {0.05, 0, 0.05}, {0, 0.1, 0}, 0.02);
  append_rectangle(roof.mesh, {0.0, -0.05, 0.0}, {0.05, 0, -0.05}, {0, 0.1, 0}, 0.02);
  // A pyramid: four triangles meeting at an apex at the origin.
  MeshWall pyr;
  pyr.name = "pyramid";
  pyr.mesh.vertices = {{0, 0, 0}, {-0.05, -0.05, -0.05}, {0.05, -0.05, -0.05}, {0.05, 0.05, -0.05}, {-0.05, 0.05, -0.05}};
  pyr.mesh.triangles = {{0, 1, 2}, {0, 2, 3}, {0, 3, 4}, {0, 4, 1}};
  for (double e : {0.3, 0.64}) {
    MeshSet a, b;
    a.meshes.push_back(roof);
    b.meshes.push_back(pyr);
    // The ridge point at y = 0.013 lies on the edge shared by two triangles of each board.
    EXPECT_NEAR(rebound_speed(a, {0, 0.013, kR + 1e-3}, {0, 0, -1}, e), e, 0.01 * e);
    EXPECT_NEAR(rebound_speed(b, {0, 0, kR + 1e-3}, {0, 0, -1}, e), e, 0.01 * e);
    // Along the edge normal of the ridge at 30° off vertical: the same restitution.
    const Vec3 d = normalized(Vec3{0.5, 0, -std::sqrt(3.0) / 2});
    MeshSet c;
    c.meshes.push_back(roof);
    EXPECT_NEAR(rebound_speed(c, Vec3{0, 0.013, 0} - d * (kR + 1e-3), d, e), e, 0.01 * e);
  }
}

TEST(MovingMesh, TranslatingPlateCarriesASphereByFriction) {
  MeshMotion mo;
  mo.velocity_mps = {0.2, 0, 0};
  Particles p;
  auto s = sphere({0, 0, kR - 1.6e-5}, kR, kRho);
  s.rotation_locked = true;
  p.add(s);
  SimulationConfig cfg = config(1e-5, {0, 0, -kG});
  cfg.skin_m = 2e-3;
  const double mu = 0.3;
  Simulation sim(cfg, one_material({}, 0.3, mu), HertzMindlin{}, {}, std::move(p), {}, square(0.2, 0.05, mo));
  sim.step(2000);
  const double v1 = sim.particles().v[0].x, t1 = sim.time_s();
  sim.step(2000);
  const double a = (sim.particles().v[0].x - v1) / (sim.time_s() - t1);
  EXPECT_NEAR(a, mu * kG, 0.01 * mu * kG);  // sliding: kinetic friction drives it
  sim.step(10000);
  EXPECT_NEAR(sim.particles().v[0].x, 0.2, 0.002);  // then it moves with the plate
  EXPECT_NEAR(sim.meshes().a[0].x, -0.2 + 0.2 * sim.time_s(), 1e-12);
}

TEST(MovingMesh, RotationFollowsItsScheduleAndSpinsASphereOnAPlate) {
  // A turntable about z at 2 rad/s: a locked sphere at radius 0.1 m is dragged round.
  MeshMotion mo;
  mo.axis_point_m = {};
  mo.axis_direction = {0, 0, 1};
  mo.time_s = {0.0, 10.0};
  mo.angle_rad = {0.0, 20.0};
  MeshSet m = square(0.2, 0.05, mo);
  Particles p;
  auto s = sphere({0.1, 0, kR - 1.6e-5}, kR, kRho);
  s.rotation_locked = true;
  p.add(s);
  SimulationConfig cfg = config(1e-5, {0, 0, -kG});
  cfg.skin_m = 2e-3;
  Simulation sim(cfg, one_material({}, 0.3, 0.3), HertzMindlin{}, {}, std::move(p), {}, std::move(m));
  sim.step(1000);
  EXPECT_GT(sim.particles().v[0].y, 0.0);  // pushed the way the plate turns at its position
  sim.step(24000);
  EXPECT_NEAR(sim.meshes().angle[0], 2.0 * sim.time_s(), 1e-12);
  const Vec3 corner = rotate_about({-0.2, -0.2, 0}, {0, 0, 1}, 2.0 * sim.time_s());
  EXPECT_NEAR(norm(sim.meshes().a[0] - corner), 0.0, 1e-12);
}

}  // namespace
