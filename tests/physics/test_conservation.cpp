// Conservation laws: an elastic frictionless gas in a box keeps its energy; a cloud of
// frictional, dissipative spheres with no walls and no gravity keeps its momentum.
#include <gtest/gtest.h>

#include "core/rng.hpp"
#include "helpers.hpp"

using namespace talus;
using namespace talus::test;

namespace {

Particles random_cloud(int n, double half, double r, double speed, std::uint64_t seed) {
  Particles p;
  Rng rng(seed);
  const int side = static_cast<int>(std::ceil(std::cbrt(n)));
  const double pitch = 2 * half / side;
  int k = 0;
  for (int i = 0; i < side && k < n; ++i)
    for (int j = 0; j < side && k < n; ++j)
      for (int l = 0; l < side && k < n; ++l, ++k) {
        const Vec3 x{-half + (i + 0.5) * pitch, -half + (j + 0.5) * pitch, -half + (l + 0.5) * pitch};
        const Vec3 v{rng.uniform(-speed, speed), rng.uniform(-speed, speed), rng.uniform(-speed, speed)};
        const Vec3 w{rng.uniform(-50, 50), rng.uniform(-50, 50), rng.uniform(-50, 50)};
        p.add(sphere(x, r * rng.uniform(0.8, 1.0), 2700, v, w));
      }
  return p;
}

TEST(Conservation, ElasticGasEnergyDriftBelow1e4Over1e5Steps) {
  const double half = 0.06;
  std::vector<Wall> box;
  for (int a = 0; a < 3; ++a)
    for (double sgn : {-1.0, 1.0}) {
      Vec3 pt{}, n{};
      pt[a] = sgn * half;
      n[a] = -sgn;
      box.push_back(plane(pt, n));
    }
  auto p = random_cloud(125, half * 0.9, 0.008, 1.0, 11);
  SimulationConfig cfg = config(2e-6);
  cfg.skin_m = 1e-3;
  Simulation sim(cfg, one_material({}, 1.0, 0.0), HertzMindlin{}, box, std::move(p));
  sim.step(0);
  auto energy = [&] { return sim.kinetic_energy().total() + sim.contact_elastic_energy_j(); };
  const double e0 = energy();
  std::uint64_t contacts_seen = 0;
  double worst = 0;
  for (int chunk = 0; chunk < 100; ++chunk) {
    sim.step(1000);
    contacts_seen += sim.touching_contacts();
    worst = std::max(worst, std::fabs(energy() - e0) / e0);
  }
  EXPECT_EQ(sim.steps(), 100000u);
  EXPECT_GT(contacts_seen, 50u) << "the gas must actually collide for the test to mean anything";
  EXPECT_GT(sim.neighbors().builds, 10u);
  EXPECT_LT(worst, 1e-4) << "energy (kinetic + elastic) drifted";
}

TEST(Conservation, DissipativeCloudConservesMomentum) {
  auto p = random_cloud(216, 0.08, 0.0095, 0.5, 5);
  // Push the cloud together so many frictional contacts happen.
  for (std::size_t k = 0; k < p.size(); ++k) p.v[k] -= p.x[k] * 10.0;
  SimulationConfig cfg = config(1e-5);
  Simulation sim(cfg, one_material({}, 0.3, 0.5, 0.05), HertzMindlin{}, {}, std::move(p));
  auto momentum = [&] { return sim.linear_momentum(); };
  auto angular = [&] {
    const Particles& q = sim.particles();
    Vec3 l{};
    for (std::size_t k = 0; k < q.size(); ++k)
      l += cross(q.x[k], q.v[k]) * q.mass[k] + q.w[k] * q.inertia[k];
    return l;
  };
  sim.step(0);
  const Vec3 p0 = momentum(), l0 = angular();
  double scale_p = 0, scale_l = 0;
  for (std::size_t k = 0; k < sim.particles().size(); ++k) {
    scale_p += sim.particles().mass[k] * norm(sim.particles().v[k]);
    scale_l += sim.particles().mass[k] * norm(cross(sim.particles().x[k], sim.particles().v[k]));
  }
  const double ke0 = sim.kinetic_energy().total();
  sim.step(20000);
  EXPECT_LT(sim.kinetic_energy().total(), 0.5 * ke0) << "collisions must dissipate";
  EXPECT_LT(norm(momentum() - p0), 1e-12 * scale_p);
  EXPECT_LT(norm(angular() - l0), 1e-9 * scale_l);
}

TEST(LinearLaw, RestitutionMatchesInput) {
  for (double e : {0.3, 0.7}) {
    Particles p;
    p.add(sphere({0, 0, 0.0101}, 0.01, 2700, {0, 0, -1.0}));
    SimulationConfig cfg = config(1e-6);
    Simulation sim(cfg, one_material({}, e, 0.0), LinearSpringDashpot{0.01},
                   {plane({0, 0, 0}, {0, 0, 1})}, std::move(p));
    sim.step(20000);
    EXPECT_NEAR(sim.particles().v[0].z, e, 0.01 * e);
  }
}

}  // namespace
