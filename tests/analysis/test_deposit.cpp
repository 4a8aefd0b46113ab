// The deposit analysis on synthetic deposits whose answers are known.
#include <gtest/gtest.h>

#include <numbers>

#include "analysis/deposit.hpp"

using namespace talus;

namespace {

constexpr double kD = 0.02, kR = 0.01;

DepositParticle ball(Vec3 c, double speed = 0.0) {
  DepositParticle p;
  p.centre_m = c;
  p.mass_kg = 0.01;
  p.speed_mps = speed;
  p.equivalent_diameter_m = kD;
  p.spheres = {{c, kR}};
  return p;
}

// Columns of `layers` spheres stacked straight up (simple cubic) over [x0, x1) on the floor,
// across the whole 0.4 m channel.
void column(std::vector<DepositParticle>& out, double x0, double x1, int layers) {
  for (double x = x0 + kR; x < x1; x += kD)
    for (double y = -0.2 + kR; y < 0.2; y += kD)
      for (int k = 0; k < layers; ++k) out.push_back(ball({x, y, kR + k * kD}));
}

TEST(Deposit, SingleLayerCarpetHasNoDepositionalArea) {
  std::vector<DepositParticle> ps;
  column(ps, 0.0, 1.0, 1);
  const DepositResult r = analyse_deposit(ps, {});
  EXPECT_FALSE(r.runout_m.has_value());
  ASSERT_TRUE(r.max_runout_m.has_value());
  EXPECT_NEAR(*r.max_runout_m, 1.0, 1e-9);  // the last sphere's front
  EXPECT_NEAR(r.particle_size_m, kD, 1e-15);
  EXPECT_NEAR(r.max_layers[50], 1.0, 1e-9);  // x bin 50 = [0.5, 0.55): one layer
  EXPECT_DOUBLE_EQ(r.mass_on_slope_kg, 0.0);
  EXPECT_NEAR(r.mass_on_floor_kg, 0.01 * ps.size(), 1e-12);
  EXPECT_EQ(r.deposit_mass_kg, 0.0);
}

TEST(Deposit, PileOfKnownShapeGivesItsEdge) {
  std::vector<DepositParticle> ps;
  column(ps, 0.2, 0.6, 3);   // the deposit: three layers
  column(ps, 0.6, 1.0, 1);   // a carpet beyond it: not depositional
  column(ps, 1.2, 1.3, 3);   // a separate heap downstream: not the depositional area
  ps.push_back(ball({1.8, 0.0, 0.3}, 2.0));   // still flying: not at rest
  ps.push_back(ball({1.5, 0.0, kR}));         // the farthest particle at rest
  const DepositResult r = analyse_deposit(ps, {});
  ASSERT_TRUE(r.runout_m.has_value());
  EXPECT_NEAR(*r.runout_m, 0.6, 1e-9);
  EXPECT_NEAR(*r.max_runout_m, 1.5 + kR, 1e-9);
  EXPECT_EQ(r.particles_at_rest, ps.size() - 1);
  // Deposit mass: the particles with centres in [0.2, 0.6): 20 x 20 columns of 3.
  EXPECT_NEAR(r.deposit_mass_kg, 0.01 * 20 * 20 * 3, 1e-9);
  EXPECT_NEAR(r.mean_layers[44], 3.0, 1e-9);  // x bin [0.2, 0.25)
  // The threshold is a setting: at 0.9 layers the carpet joins the deposit.
  DepositConfig c;
  c.layers_threshold = 0.9;
  EXPECT_NEAR(*analyse_deposit(ps, c).runout_m, 1.0, 1e-9);
}

TEST(Deposit, FloorCentroidIsTheMassWeightedMeanOfTheParticlesAtRestOnTheFloor) {
  std::vector<DepositParticle> ps{ball({0.3, 0.0, kR}), ball({0.3, 0.1, kR}), ball({0.9, 0.0, kR})};
  ps[2].mass_kg = 0.04;                          // 0.01 at 0.3 twice, 0.04 at 0.9: (0.006 + 0.036) / 0.06
  ps.push_back(ball({-0.3, 0.0, 0.3}));           // at rest on the slope: not on the floor
  ps.push_back(ball({2.0, 0.0, kR}, 2.0));        // on the floor but moving: not at rest
  const DepositResult r = analyse_deposit(ps, {});
  ASSERT_TRUE(r.floor_centroid_m.has_value());
  EXPECT_NEAR(*r.floor_centroid_m, 0.7, 1e-12);
  // Only the slope's particle at rest: no centroid on the floor.
  EXPECT_FALSE(analyse_deposit({ps[3], ps[4]}, {}).floor_centroid_m.has_value());
}

TEST(Deposit, HeightOnTheSlopeIsNormalToIt) {
  // Three layers stacked normal to a 45° slope between 0.3 and 0.5 m up it: a deposit on the
  // slope, its downstream edge upstream of the toe.
  const double th = std::numbers::pi / 4;
  const Vec3 up{-std::cos(th), 0, std::sin(th)}, n{std::sin(th), 0, std::cos(th)};
  std::vector<DepositParticle> ps;
  for (double s = 0.3 + kR; s < 0.5; s += kD)
    for (double y = -0.2 + kR; y < 0.2; y += kD)
      for (int k = 0; k < 3; ++k) ps.push_back(ball(up * s + n * (kR + k * kD) + Vec3{0, y, 0}));
  DepositConfig c;
  c.bin_m = 0.02;  // no smaller than the spacing of the spheres across, or half the y bins stay empty
  const DepositResult r = analyse_deposit(ps, c);
  ASSERT_TRUE(r.runout_m.has_value());
  EXPECT_LT(*r.runout_m, 0.0);
  EXPECT_GT(*r.runout_m, -0.3 * std::cos(th) - 0.03);  // near the deposit's lower end
  EXPECT_NEAR(*std::max_element(r.max_layers.begin(), r.max_layers.end()), 3.0, 0.05);
  EXPECT_NEAR(r.mass_on_slope_kg, 0.01 * ps.size(), 1e-12);
}

TEST(Deposit, FlowLineOverATerrainMeasuresAlongTheLine) {
  TriangleMesh floor;
  append_rectangle(floor, {-1, -3, 0}, {5, 0, 0}, {0, 6, 0}, 0.25);
  std::vector<DepositParticle> ps;
  column(ps, 0.2, 0.6, 3);
  column(ps, 0.6, 1.0, 1);
  DepositConfig c;
  c.flow.points_m = {{-1, 0, 0}, {3, 0, 0}};
  c.flow.toe_m = {0, 0, 0};
  c.flow.terrain = &floor;
  const DepositResult straight = analyse_deposit(ps, c);
  ASSERT_TRUE(straight.runout_m.has_value());
  EXPECT_NEAR(*straight.runout_m, 0.6, 1e-9);  // as in the flume's own axes
  // An L-shaped flow line turning left at (1, 0): a heap on the second leg between 0.2 and
  // 0.6 m past the bend is 1.2-1.6 m down the line.
  std::vector<DepositParticle> heap;
  for (double y = 0.2 + kR; y < 0.6; y += kD)
    for (double x = 0.8 + kR; x < 1.2; x += kD)
      for (int k = 0; k < 3; ++k) heap.push_back(ball({x, y, kR + k * kD}));
  c.flow.points_m = {{0, 0, 0}, {1, 0, 0}, {1, 2, 0}};
  c.flow.toe_m = {0, 0, 0};
  const DepositResult bent = analyse_deposit(heap, c);
  ASSERT_TRUE(bent.runout_m.has_value());
  EXPECT_NEAR(*bent.runout_m, 1.6, 1e-9);
  EXPECT_NEAR(*bent.max_runout_m, 1.6, 1e-9);
  EXPECT_NEAR(bent.max_layers[static_cast<std::size_t>((1.3 + 2.0) / 0.05)], 3.0, 1e-9);
}

TEST(Deposit, TerrainHeightUnderAPoint) {
  TriangleMesh m;  // z = 0.5 - 0.25 x over [0, 2] x [-1, 1]
  append_rectangle(m, {0, -1, 0.5}, {2, 0, -0.5}, {0, 2, 0}, 0.1);
  const TerrainHeight h(m, 0.05);
  EXPECT_NEAR(h.at(0.73, 0.2), 0.5 - 0.25 * 0.73, 1e-12);
  EXPECT_NEAR(h.at(1.0, -0.999), 0.25, 1e-12);
  EXPECT_FALSE(std::isfinite(h.at(2.5, 0.0)));
}

TEST(Deposit, CsvHasOneRowPerBin) {
  std::vector<DepositParticle> ps;
  column(ps, 0.0, 0.2, 2);
  const DepositResult r = analyse_deposit(ps, {});
  const std::string prof = deposition_profile_csv(r), map = deposition_map_csv(r);
  EXPECT_EQ(std::count(prof.begin(), prof.end(), '\n'), 2 + 100);   // comment, header, 100 x bins
  EXPECT_EQ(std::count(map.begin(), map.end(), '\n'), 1 + 100 * 8);  // header, 100 x 8 cells
}

}  // namespace
