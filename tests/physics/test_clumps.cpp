// Rigid clumps against rigid-body theory: torque-free rotation (steady about principal axes,
// the tennis-racket flip, conservation), resting height on a plane, incline at rest and
// sliding, a one-sphere clump against the sphere core, momentum in a clump collision, and a
// blown-up (NaN) state stopping the run.
#include <gtest/gtest.h>

#include <fenv.h>

#include <limits>
#include <numbers>

#include "core/error.hpp"
#include "helpers.hpp"
#include "integrate/rigid_body.hpp"
#include "particles/clump_template.hpp"

using namespace talus;
using namespace talus::test;

namespace {

constexpr double kRho = 2700, kG = 9.81;

const ClumpTemplate& rock() {
  static const ClumpTemplate t = generate_ellipsoid_clump("rock", {1.0, 0.75, 0.55}, 6);
  return t;
}

// Four spheres in a square in the body's x-y plane: a flat clump that rests on all four.
const ClumpTemplate& flat() {
  static const ClumpTemplate t = make_clump_template(
      "flat", {{{0.01, 0.01, 0}, 0.01}, {{-0.01, 0.01, 0}, 0.01}, {{0.01, -0.01, 0}, 0.01},
               {{-0.01, -0.01, 0}, 0.01}});
  return t;
}

struct World {
  Particles p;
  Bodies b;
};

ClumpPlacement at(Vec3 x, double scale, double mass, Quat q = {}, Vec3 v = {}, Vec3 w = {}) {
  ClumpPlacement c;
  c.position_m = x;
  c.velocity_mps = v;
  c.angular_velocity_radps = w;
  c.orientation = q;
  c.scale = scale;
  c.mass_kg = mass;
  return c;
}

double energy(const Simulation& s) { return s.kinetic_energy().total(); }

Vec3 body_omega(const Simulation& s) {
  const Bodies& b = s.bodies();
  return {b.pi[0].x * b.inv_inertia[0].x, b.pi[0].y * b.inv_inertia[0].y, b.pi[0].z * b.inv_inertia[0].z};
}

TEST(RigidBody, RotationAboutEachPrincipalAxisIsSteady) {
  for (int axis = 0; axis < 3; ++axis) {
    World w;
    Vec3 wb{};
    wb[axis] = 20.0;
    const Quat q = normalized(Quat{0.9, 0.1, -0.3, 0.2});
    add_clump(rock(), at({}, 0.02, 0.1, q, {}, rotate(q, wb)), w.p, w.b);
    Simulation sim(config(1e-5), one_material({}, 0.5, 0.3), HertzMindlin{}, {}, std::move(w.p), std::move(w.b));
    sim.step(20000);
    const Vec3 om = body_omega(sim);
    for (int a = 0; a < 3; ++a) EXPECT_NEAR(om[a], wb[a], 1e-9) << axis << " " << a;
    // The spheres turn with the body: ω of every sphere is the body's, in world frame.
    const Vec3 ww = sim.bodies().omega_world(0);
    EXPECT_NEAR(norm(ww - rotate(q, wb)), 0.0, 1e-9);
  }
}

TEST(RigidBody, IntermediateAxisFlipsAndInvariantsHold) {
  World w;
  const Vec3 wb{1e-3, 20.0, 1e-3};
  add_clump(rock(), at({}, 0.02, 0.1, {}, {}, wb), w.p, w.b);
  Simulation sim(config(5e-5), one_material({}, 0.5, 0.3), HertzMindlin{}, {}, std::move(w.p), std::move(w.b));
  const double e0 = energy(sim);
  const Vec3 l0 = sim.angular_momentum();
  double min_wy = 1e9, max_de = 0, max_dl = 0, max_dq = 0;
  for (int k = 0; k < 1000; ++k) {
    sim.step(100);  // 10^5 steps in all
    min_wy = std::min(min_wy, body_omega(sim).y);
    max_de = std::max(max_de, std::fabs(energy(sim) - e0) / e0);
    max_dl = std::max(max_dl, norm(sim.angular_momentum() - l0) / norm(l0));
    max_dq = std::max(max_dq, std::fabs(std::sqrt(norm2(sim.bodies().q[0])) - 1.0));
  }
  EXPECT_LT(min_wy, -15.0);  // turned over: spin about the intermediate axis reversed
  EXPECT_LT(max_de, 1e-6);
  EXPECT_LT(max_dl, 1e-6);
  EXPECT_LT(max_dq, 1e-14);
  // And rotation about the other two axes, perturbed the same way, stays put.
  for (const Vec3 wp : {Vec3{20.0, 1e-3, 1e-3}, Vec3{1e-3, 1e-3, 20.0}}) {
    World u;
    add_clump(rock(), at({}, 0.02, 0.1, {}, {}, wp), u.p, u.b);
    Simulation s2(config(5e-5), one_material({}, 0.5, 0.3), HertzMindlin{}, {}, std::move(u.p), std::move(u.b));
    s2.step(100000);
    const Vec3 om = body_omega(s2);
    EXPECT_GT(wp.x > 1 ? om.x : om.z, 19.9);
  }
}

TEST(Clump, FlatClumpRestsAtHertzHeight) {
  World w;
  const double m = 0.05;
  add_clump(flat(), at({0, 0, 0.0102}, 1.0, m), w.p, w.b);
  SimulationConfig cfg = config(1e-5, {0, 0, -kG});
  Simulation sim(cfg, one_material({}, 0.3, 0.5), HertzMindlin{}, {plane({0, 0, 0}, {0, 0, 1})},
                 std::move(w.p), std::move(w.b));
  sim.step(60000);
  const double e_star = 5e7 / (1 - 0.32 * 0.32);  // sphere on a wall of the same material
  const double e_eff = 1.0 / (2 * (1 - 0.32 * 0.32) / 5e7);
  ASSERT_NEAR(e_eff, 0.5 * e_star, 1e-6);
  const double f = m * kG / 4;  // each sphere carries a quarter
  const double delta = std::pow(3.0 * f / (4.0 * e_eff * std::sqrt(0.01)), 2.0 / 3.0);
  EXPECT_NEAR(sim.bodies().x[0].z, 0.01 - delta, 0.01 * delta);
  EXPECT_LT(energy(sim), 1e-12);
  const Quat q = sim.bodies().q[0];
  EXPECT_NEAR(std::fabs(q.w), 1.0, 1e-6);  // still flat
}

double incline_travel(double theta_deg, double mu, double* accel) {
  const double th = theta_deg * std::numbers::pi / 180;
  World w;
  add_clump(flat(), at({0, 0, 0.00999}, 1.0, 0.05), w.p, w.b);
  SimulationConfig cfg = config(1e-5, {kG * std::sin(th), 0, -kG * std::cos(th)});
  Simulation sim(cfg, one_material({}, 0.3, mu), HertzMindlin{}, {plane({0, 0, 0}, {0, 0, 1})},
                 std::move(w.p), std::move(w.b));
  sim.step(10000);  // settle the normal contacts
  const double x0 = sim.bodies().x[0].x, v0 = sim.bodies().v[0].x, t0 = sim.time_s();
  sim.step(20000);
  *accel = (sim.bodies().v[0].x - v0) / (sim.time_s() - t0);
  return sim.bodies().x[0].x - x0;
}

TEST(Clump, InclineAtRestBelowFrictionAngleSlidesAbove) {
  double a;
  EXPECT_LT(std::fabs(incline_travel(15, 0.4, &a)), 1e-6);  // tan 15° = 0.27 < 0.4
  for (double theta : {35.0, 50.0}) {
    const double th = theta * std::numbers::pi / 180;
    const double expect = kG * (std::sin(th) - 0.4 * std::cos(th));
    EXPECT_GT(incline_travel(theta, 0.4, &a), 0.0);
    EXPECT_NEAR(a, expect, 0.01 * expect) << theta;
  }
}

TEST(Clump, OneSphereClumpFollowsTheSphereCore) {
  // Thrown spinning at a plane: bounces, slides, rolls. Same trajectory as a free sphere.
  const double r = 0.01, m = kRho * 4.0 / 3.0 * std::numbers::pi * r * r * r;
  const Vec3 x0{0, 0, 0.03}, v0{0.5, 0.1, -1.0}, w0{3, -20, 5};
  Particles ps;
  ps.add(sphere(x0, r, kRho, v0, w0));
  SimulationConfig cfg = config(1e-5, {0, 0, -kG});
  const MaterialTable mt = one_material({}, 0.6, 0.3, 0.05);
  Simulation a(cfg, mt, HertzMindlin{}, {plane({0, 0, 0}, {0, 0, 1})}, std::move(ps));
  const ClumpTemplate one = make_clump_template("one", {{{0, 0, 0}, r}});
  World w;
  add_clump(one, at(x0, 1.0, m, {}, v0, w0), w.p, w.b);
  EXPECT_NEAR(w.b.inertia[0].x, 0.4 * m * r * r, 3e-3 * 0.4 * m * r * r);  // octree estimate
  w.b.inertia[0] = {0.4 * m * r * r, 0.4 * m * r * r, 0.4 * m * r * r};  // exact, as the core
  w.b.inv_inertia[0] = {1 / w.b.inertia[0].x, 1 / w.b.inertia[0].y, 1 / w.b.inertia[0].z};
  w.b.pi[0] = w0 * w.b.inertia[0].x;
  Simulation b(cfg, mt, HertzMindlin{}, {plane({0, 0, 0}, {0, 0, 1})}, std::move(w.p), std::move(w.b));
  for (int k = 0; k < 30; ++k) {
    a.step(1000);
    b.step(1000);
    EXPECT_NEAR(norm(a.particles().x[0] - b.bodies().x[0]), 0.0, 1e-9) << k;
    // Round-off differs (the body turns ω through its frame), and the stick-slip switch can
    // amplify it once: equal to ~1e-7 relative, not bitwise.
    EXPECT_NEAR(norm(a.particles().v[0] - b.bodies().v[0]), 0.0, 1e-7) << k;
    EXPECT_NEAR(norm(a.particles().w[0] - b.bodies().omega_world(0)), 0.0, 1e-5) << k;
  }
  EXPECT_GT(a.particles().x[0].x, 0.05);  // it did travel and roll
}

TEST(Clump, CollisionConservesMomentumAndNeverTouchesItself) {
  World w;
  const double m = 0.2;
  add_clump(rock(), at({-0.03, 0.004, 0}, 0.02, m, normalized(Quat{1, 0.2, 0.1, 0}), {1, 0, 0}), w.p, w.b);
  add_clump(rock(), at({0.03, 0, 0.003}, 0.02, m, normalized(Quat{0.3, 1, 0.2, 0.5}), {-1, 0, 0}, {0, 5, 0}), w.p, w.b);
  SimulationConfig cfg = config(1e-6);
  Simulation sim(cfg, one_material({}, 0.5, 0.4), HertzMindlin{}, {}, std::move(w.p), std::move(w.b));
  const Vec3 p0 = sim.linear_momentum(), l0 = sim.angular_momentum();
  const double e0 = energy(sim);
  std::size_t max_touch = 0;
  for (int k = 0; k < 60; ++k) {
    sim.step(1000);
    max_touch = std::max(max_touch, sim.touching_contacts());
    for (std::size_t c = 0; c < sim.neighbors().pairs.size(); ++c)
      ASSERT_NE(sim.particles().body[sim.neighbors().pairs.i[c]], sim.particles().body[sim.neighbors().pairs.j[c]]);
  }
  EXPECT_GT(max_touch, 0u);                 // they did collide
  EXPECT_LT(energy(sim), 0.95 * e0);        // inelastic
  EXPECT_LT(sim.bodies().v[0].x, 0.5);      // and bounced
  EXPECT_NEAR(norm(sim.linear_momentum() - p0), 0.0, 1e-12 * m);
  EXPECT_NEAR(norm(sim.angular_momentum() - l0), 0.0, 1e-10 * norm(l0));
}

// A state that blows up (here a NaN velocity, as a far too large step would make) stops the
// run with a PhysicsFault that says so, whether the bad force lands on a clump or on a free
// sphere, and a particle with a NaN position is not taken for one that left the domain.
TEST(Clump, NonFiniteStateStopsTheRun) {
  struct NoTraps {  // the test runner traps invalid operations; here NaN is the point
    int old = fedisableexcept(FE_ALL_EXCEPT);
    ~NoTraps() { feenableexcept(old); }
  } no_traps;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (int c = 0; c < 3; ++c) {  // NaN on: the clump touching the sphere, the sphere, a lone clump
    World w;
    add_clump(rock(), at({0, 0, 0}, 0.02, 0.2, {}, c != 1 ? Vec3{nan, 0, 0} : Vec3{}), w.p, w.b);
    double reach = 0;  // the clump's extent along +x
    for (std::size_t k = 0; k < w.p.size(); ++k) reach = std::max(reach, w.p.x[k].x + w.p.radius[k]);
    const double r = 0.006, x = c == 2 ? 0.5 : reach + r - 1e-4;  // touching, 0.1 mm deep
    w.p.add(sphere({x, 0, 0}, r, kRho, c == 1 ? Vec3{nan, 0, 0} : Vec3{}));
    Simulation sim(config(1e-6), one_material({}, 0.5, 0.4), HertzMindlin{}, {}, std::move(w.p),
                   std::move(w.b));
    try {
      sim.step(100);
      ADD_FAILURE() << "case " << c << ": no fault with a NaN velocity";
    } catch (const PhysicsFault& e) {
      EXPECT_NE(std::string(e.what()).find("non-finite"), std::string::npos) << e.what();
    }
    EXPECT_EQ(sim.lost_count(), 0u) << "case " << c;
  }
}

// Two spheres placed 0.8 of a radius into each other (the C++ API does not check placement):
// with the default limit (the smaller radius) a recorded deep overlap, not a fault; with a
// limit of 0.5 the first step stops the run and names the cause, the placement.
TEST(Clump, OverlapBeyondTheLimitStopsWithItsCause) {
  for (double limit : {1.0, 0.5}) {
    Particles p;
    p.add(sphere({0, 0, 0}, 0.01, kRho));
    p.add(sphere({0.012, 0, 0}, 0.01, kRho));
    SimulationConfig cfg = config(1e-6);
    cfg.max_overlap_ratio = limit;
    Simulation sim(cfg, one_material({}, 0.5, 0.4), HertzMindlin{}, {}, std::move(p));
    try {
      sim.step(10);
      EXPECT_EQ(limit, 1.0) << "no fault beyond the limit";
      EXPECT_NEAR(sim.deep_overlaps().largest_ratio, 0.8, 1e-3);
      EXPECT_EQ(sim.deep_overlaps().largest_step, 0u);  // the first forces, before any motion
      EXPECT_GE(sim.deep_overlaps().steps_over_025, 1u);
    } catch (const PhysicsFault& e) {
      EXPECT_EQ(limit, 0.5) << e.what();
      EXPECT_NE(std::string(e.what()).find("overlap 0.8 of the smaller radius"), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find("the particles were placed overlapping"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
