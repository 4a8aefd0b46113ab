// Simulation::contact_force_list, what the snapshots' force chains and the camera's wall loads
// read: a static column on a floor loads the floor with its weight and each contact with the
// weight above it; a sphere resting on a triangle mesh loads the mesh with its weight; and
// listing the forces changes nothing of the run (the same state, bit for bit, with or without).
#include <gtest/gtest.h>

#include <numbers>

#include "helpers.hpp"

using namespace talus;
using namespace talus::test;

namespace {

constexpr double kG = 9.81, kR = 0.01, kRho = 2700.0;

Simulation column(int n) {
  Particles p;
  for (int k = 0; k < n; ++k) p.add(sphere({0, 0, kR + 2 * kR * k - 1e-5 * k}, kR, kRho));
  return Simulation(config(1e-5, {0, 0, -kG}), one_material({}, 0.2, 0.5), HertzMindlin{},
                    {plane({0, 0, 0}, {0, 0, 1})}, std::move(p));
}

TEST(ContactForces, AStaticColumnLoadsTheFloorWithItsWeight) {
  const int n = 5;
  Simulation sim = column(n);
  sim.step(50000);  // 0.5 s: settled (e = 0.2)
  const double m = kRho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR;
  const std::vector<ContactForce> cs = sim.contact_force_list();
  ASSERT_EQ(cs.size(), static_cast<std::size_t>(n));  // n − 1 pairs and the floor
  double floor_load = 0.0;
  for (const ContactForce& c : cs) {
    if (c.wall) {
      EXPECT_EQ(c.partner, 0u);
      floor_load += c.force_n.z;  // what the floor carries: its push up on the column
      EXPECT_NEAR(c.point_m.z, 0.0, 1e-12);
      continue;
    }
    // A pair: the force on i pushes it away from j with the weight of what is above the contact.
    const std::uint32_t upper = sim.particles().x[c.i].z > sim.particles().x[c.partner].z ? c.i : c.partner;
    int above = 0;
    for (std::size_t k = 0; k < sim.particles().size(); ++k) above += sim.particles().x[k].z >= sim.particles().x[upper].z;
    EXPECT_NEAR(c.normal_n(), above * m * kG, 1e-3 * above * m * kG);
    EXPECT_NEAR(norm(c.tangential_n()), 0.0, 1e-9);
    EXPECT_NEAR(c.point_m.z, 0.5 * (sim.particles().x[c.i].z + sim.particles().x[c.partner].z), 1e-4);
  }
  EXPECT_NEAR(floor_load, n * m * kG, 1e-3 * n * m * kG);
}

TEST(ContactForces, ListingThemChangesNothing) {
  Simulation a = column(4), b = column(4);
  for (int k = 0; k < 20; ++k) {
    a.step(500);
    b.step(500);
    (void)b.contact_force_list();
  }
  EXPECT_EQ(a.state_hash(), b.state_hash());
}

TEST(ContactForces, ASphereOnAMeshLoadsTheMesh) {
  MeshWall w;
  w.name = "board";
  append_rectangle(w.mesh, {-0.1, -0.1, 0}, {0.2, 0, 0}, {0, 0.2, 0}, 0.02);
  MeshSet meshes;
  meshes.meshes.push_back(w);
  Particles p;
  p.add(sphere({0.001, 0.0013, kR}, kR, kRho));  // over a flat patch of triangles: one contact
  Simulation sim(config(1e-5, {0, 0, -kG}), one_material({}, 0.2, 0.5), HertzMindlin{}, {}, std::move(p),
                 Bodies{}, std::move(meshes));
  sim.step(30000);
  const std::vector<ContactForce> cs = sim.contact_force_list();
  ASSERT_EQ(cs.size(), 1u);
  EXPECT_TRUE(cs[0].wall);
  EXPECT_EQ(cs[0].partner, 0u);  // no primitive walls: the first mesh
  const double weight = kRho * 4.0 / 3.0 * std::numbers::pi * kR * kR * kR * kG;
  EXPECT_NEAR(cs[0].normal_n(), weight, 1e-3 * weight);
}

}  // namespace
