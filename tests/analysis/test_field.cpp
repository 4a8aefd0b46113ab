// The camera's velocity field (analysis/field.hpp) on synthetic particle sets with known
// answers: binning keeps every particle's mass and count, a uniform flow down the slope gives
// the same velocity in every occupied cell, a rigid rotation gives ω × (r̄ − c) in each cell
// (r̄ its mass-weighted centroid: the mean of a linear field), the slab selects by y, and the
// solid fraction is the particles' volume over the cell's.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "analysis/field.hpp"

using namespace talus;

namespace {

constexpr double kTheta = 45.0;

Vec3 slope_point(double s, double h, double y = 0.0) {  // s < 0: up the slope from the toe
  const double th = kTheta * std::numbers::pi / 180.0;
  const Vec3 t{std::cos(th), 0.0, -std::sin(th)}, n{std::sin(th), 0.0, std::cos(th)};
  return t * s + n * h + Vec3{0.0, y, 0.0};
}

std::size_t cell(const VelocityField& f, const FieldGrid& g, double s, double h) {
  return static_cast<std::size_t>(std::floor((s - g.s_min_m) / g.cell_m)) * f.n_h +
         static_cast<std::size_t>(std::floor(h / g.cell_m));
}

TEST(VelocityField, CoordinatesFollowTheSlopeAndTheFloor) {
  const GroundCoordinates a = ground_coordinates(slope_point(-1.2, 0.05), kTheta);
  EXPECT_NEAR(a.s_m, -1.2, 1e-12);
  EXPECT_NEAR(a.h_m, 0.05, 1e-12);
  const GroundCoordinates b = ground_coordinates({0.7, 0.1, 0.03}, kTheta);
  EXPECT_NEAR(b.s_m, 0.7, 1e-15);
  EXPECT_NEAR(b.h_m, 0.03, 1e-15);
  // Sliding down the slope at 2 m/s is all along the ground.
  const double th = kTheta * std::numbers::pi / 180.0;
  const GroundVelocity v = ground_components(slope_point(-1.0, 0.02), {2 * std::cos(th), 0, -2 * std::sin(th)}, kTheta);
  EXPECT_NEAR(v.s_mps, 2.0, 1e-12);
  EXPECT_NEAR(v.h_mps, 0.0, 1e-12);
}

TEST(VelocityField, BinningKeepsMassAndCount) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> s(-1.9, 2.9), h(0.0, 0.45), m(0.01, 0.2);
  std::vector<FieldParticle> ps;
  double mass = 0.0;
  for (int k = 0; k < 2000; ++k) {
    const double sk = s(rng);
    const Vec3 x = sk < 0 ? slope_point(sk, h(rng)) : Vec3{sk, 0.0, h(rng)};
    if (sk < 0 && x.x >= 0) continue;  // above the toe's corner: the floor's side, and maybe off the grid
    ps.push_back({x, {1, 0, 0}, m(rng), 1e-6});
    mass += ps.back().mass_kg;
  }
  const FieldGrid g;
  const VelocityField f = bin_velocity_field(ps, g);
  std::uint64_t count = 0;
  double binned = 0.0;
  for (std::size_t k = 0; k < f.count.size(); ++k) count += f.count[k], binned += f.mass_kg[k];
  EXPECT_EQ(count, ps.size());
  EXPECT_EQ(f.outside, 0u);
  EXPECT_NEAR(binned, mass, 1e-12 * mass);
  // One more, off the grid: counted as outside, not binned.
  ps.push_back({{5.0, 0.0, 0.1}, {}, 1.0, 1e-6});
  EXPECT_EQ(bin_velocity_field(ps, g).outside, 1u);
}

TEST(VelocityField, UniformFlowGivesAUniformField) {
  const double th = kTheta * std::numbers::pi / 180.0, u = 1.7;
  const Vec3 down{u * std::cos(th), 0.0, -u * std::sin(th)};
  std::vector<FieldParticle> ps;
  for (int i = 0; i < 40; ++i)
    for (int j = 0; j < 6; ++j) ps.push_back({slope_point(-1.5 + 0.031 * i, 0.005 + 0.013 * j), down, 0.05 + 0.01 * j, 1e-6});
  const FieldGrid g;
  const VelocityField f = bin_velocity_field(ps, g);
  int occupied = 0;
  for (std::size_t k = 0; k < f.count.size(); ++k) {
    if (!f.count[k]) continue;
    ++occupied;
    EXPECT_NEAR(f.v_s_mps[k], u, 1e-12);
    EXPECT_NEAR(f.v_h_mps[k], 0.0, 1e-12);
    EXPECT_NEAR(f.speed_mps[k], u, 1e-12);
  }
  EXPECT_GT(occupied, 50);
}

TEST(VelocityField, RigidRotationGivesOmegaCrossTheCentroid) {
  // On the floor, spinning about the y axis through c: v = ω × (x − c).
  const Vec3 omega{0.0, 3.0, 0.0}, c{1.0, 0.0, 0.1};
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> x(0.8, 1.2), z(0.0, 0.2), m(0.01, 0.1);
  std::vector<FieldParticle> ps;
  for (int k = 0; k < 3000; ++k) {
    const Vec3 p{x(rng), 0.0, z(rng)};
    ps.push_back({p, cross(omega, p - c), m(rng), 1e-6});
  }
  const FieldGrid g;
  const VelocityField f = bin_velocity_field(ps, g);
  // Each cell's mass-weighted centroid, from the particles directly.
  std::vector<Vec3> moment(f.count.size());
  for (const FieldParticle& p : ps) moment[cell(f, g, p.centre_m.x, p.centre_m.z)] += p.centre_m * p.mass_kg;
  int checked = 0;
  for (std::size_t k = 0; k < f.count.size(); ++k) {
    if (!f.count[k]) continue;
    const Vec3 want = cross(omega, moment[k] * (1.0 / f.mass_kg[k]) - c);
    EXPECT_NEAR(f.v_s_mps[k], want.x, 1e-12);
    EXPECT_NEAR(f.v_h_mps[k], want.z, 1e-12);
    ++checked;
  }
  EXPECT_GT(checked, 100);
}

TEST(VelocityField, TheSlabSelectsAndSetsTheSolidFraction) {
  FieldGrid g;
  g.y_min_m = -0.2, g.y_max_m = -0.18;  // 2 cm behind the wall at y = -0.2
  const double v = 4.0 / 3.0 * std::numbers::pi * 0.004 * 0.004 * 0.004;
  std::vector<FieldParticle> ps;
  for (int k = 0; k < 5; ++k) ps.push_back({{0.505, -0.19, 0.005}, {1, 0, 0}, 0.001, v});  // one cell
  ps.push_back({{0.505, 0.0, 0.005}, {1, 0, 0}, 0.001, v});                                 // mid-channel: unseen
  const VelocityField f = bin_velocity_field(ps, g);
  const std::size_t k = cell(f, g, 0.505, 0.005);
  EXPECT_EQ(f.count[k], 5u);
  EXPECT_NEAR(f.solid_fraction[k], 5 * v / (0.02 * 0.02 * 0.02), 1e-12);
  EXPECT_EQ(f.outside, 0u);
}

}  // namespace

namespace {

// A block of rock 0.3 m long on the floor (s from 0.2 to 0.5 m, 0.1 m thick), with two rocks
// that bounced ahead of it (at 0.9 and 1.4 m): the continuous mass ends at the block's front,
// the farthest particle is the last rock, and the thickness at stations is the block's.
TEST(FlowFront, TheContinuousMassEndsWhereTheGapOpens) {
  std::vector<FieldParticle> ps;
  for (int i = 0; i <= 30; ++i)
    for (int j = 0; j <= 10; ++j) ps.push_back({{0.2 + 0.01 * i, 0.0, 0.01 * j}, {}, 0.01, 1e-6});
  ps.push_back({{0.9, 0.0, 0.01}, {}, 0.01, 1e-6});
  ps.push_back({{1.4, 0.0, 0.01}, {}, 0.01, 1e-6});
  const FlowFront f = measure_front(ps, kTheta, 0.04, {0.3, 0.45, 0.7}, 0.02);
  EXPECT_NEAR(f.farthest_s_m, 1.4, 1e-12);
  EXPECT_NEAR(f.mass_front_s_m, 0.5, 1e-12);
  ASSERT_EQ(f.thickness_m.size(), 3u);
  EXPECT_NEAR(f.thickness_m[0], 0.1, 1e-12);
  EXPECT_NEAR(f.thickness_m[1], 0.1, 1e-12);
  EXPECT_EQ(f.thickness_m[2], 0.0);  // between the block and the first rock: nothing there
  // Close the gaps (rocks every 3 cm up to 1.4 m): the continuous mass reaches the last one.
  for (double s = 0.53; s < 1.4; s += 0.03) ps.push_back({{s, 0.0, 0.01}, {}, 0.01, 1e-6});
  EXPECT_NEAR(measure_front(ps, kTheta, 0.04, {}, 0.02).mass_front_s_m, 1.4, 1e-12);
}

// On the slope the same block is measured along it: s from the toe, upstream negative.
TEST(FlowFront, OnTheSlopeAlongTheSlope) {
  std::vector<FieldParticle> ps;
  for (int i = 0; i <= 20; ++i) ps.push_back({slope_point(-1.0 + 0.01 * i, 0.02), {}, 0.01, 1e-6});
  const FlowFront f = measure_front(ps, kTheta, 0.03, {-0.9}, 0.02);
  EXPECT_NEAR(f.mass_front_s_m, -0.8, 1e-12);
  EXPECT_NEAR(f.thickness_m[0], 0.02, 1e-12);
}

}  // namespace

namespace {

// From above the second axis is y across the flume, every particle is seen whatever its y,
// the second velocity component is v_y, and a cell holds the solid thickness (volume / area).
TEST(VelocityField, TopViewBinsAcrossTheFlume) {
  FieldGrid g;
  g.view = FieldGrid::View::kTop;
  g.b_min_m = -0.2, g.b_max_m = 0.2;
  const double v = 1e-6;
  std::vector<FieldParticle> ps;
  for (int k = 0; k < 3; ++k) ps.push_back({{0.505, -0.19, 0.01 + 0.05 * k}, {1.0, 0.5, 0.0}, 0.002, v});  // one column
  ps.push_back({{0.505, 0.15, 0.02}, {2.0, -0.3, 0.0}, 0.001, v});
  const VelocityField f = bin_velocity_field(ps, g);
  auto at = [&](double s, double y) {
    return static_cast<std::size_t>(std::floor((s - g.s_min_m) / g.cell_m)) * f.n_h +
           static_cast<std::size_t>(std::floor((y - g.b_min_m) / g.cell_m));
  };
  EXPECT_EQ(f.n_h, 20);
  EXPECT_EQ(f.count[at(0.505, -0.19)], 3u);
  EXPECT_NEAR(f.v_h_mps[at(0.505, -0.19)], 0.5, 1e-12);
  EXPECT_NEAR(f.solid_fraction[at(0.505, -0.19)], 3 * v / (0.02 * 0.02), 1e-15);
  EXPECT_EQ(f.count[at(0.505, 0.15)], 1u);
  EXPECT_NEAR(f.v_h_mps[at(0.505, 0.15)], -0.3, 1e-12);
}

// A row of four equal particles on the floor pressed together along x by 10 N (each contact
// carries 10 N): every section between two centres carries 10 N over the slab's depth; the
// cells of the contact points hold one contact each with a normal force of 10 N; and a wall
// contact adds to its cell but not to any section.
TEST(ContactForces, BinnedPerCellAndCarriedThroughSections) {
  FieldGrid g;
  g.y_min_m = -0.2, g.y_max_m = 0.2;  // depth 0.4 m
  std::vector<FieldContact> cs;
  const double f = 10.0;
  for (int k = 0; k < 3; ++k) {
    const Vec3 ci{0.105 + 0.04 * k, 0.0, 0.01}, cj{0.145 + 0.04 * k, 0.0, 0.01};
    // Force on i (upstream) from j (downstream): −x; the normal points from j to i.
    cs.push_back({ci, cj, (ci + cj) * 0.5, {-1, 0, 0}, {-f, 0, 0}, false});
  }
  cs.push_back({{0.105, 0, 0.01}, {0.105, 0, 0.01}, {0.105, 0, 0.0}, {0, 0, 1}, {0, 0, 3.0}, true});  // the floor
  const ForceField ff = bin_contact_forces(cs, g);
  double carried = 0.0;
  int crossed = 0;
  for (std::size_t q = 0; q < ff.section_s_m.size(); ++q) {
    const double s = ff.section_s_m[q];
    const bool inside = s > 0.105 && s <= 0.225;
    if (inside) {
      EXPECT_NEAR(ff.thrust_npm[q], f / 0.4, 1e-12) << "section at s = " << s;
      ++crossed;
    } else {
      EXPECT_EQ(ff.thrust_npm[q], 0.0) << "section at s = " << s;
    }
    carried += ff.thrust_npm[q];
  }
  EXPECT_EQ(crossed, 6);  // sections at 0.12, 0.14, ..., 0.22
  EXPECT_NEAR(carried, 6 * f / 0.4, 1e-9);
  auto at = [&](double s, double h) {
    return static_cast<std::size_t>(std::floor((s - g.s_min_m) / g.cell_m)) * ff.n_h + static_cast<std::size_t>(std::floor(h / g.cell_m));
  };
  EXPECT_EQ(ff.count[at(0.125, 0.01)], 1u);
  EXPECT_NEAR(ff.fn_mean_n[at(0.125, 0.01)], f, 1e-12);
  EXPECT_EQ(ff.count[at(0.105, 0.0)], 1u);  // the wall contact's point
  EXPECT_NEAR(ff.fn_max_n[at(0.105, 0.0)], 3.0, 1e-12);
  // Pulled apart instead (a tensile force): the thrust is negative.
  for (auto& c : cs) c.force_n = -1.0 * c.force_n;
  const ForceField pulled = bin_contact_forces(cs, g);
  EXPECT_NEAR(pulled.thrust_npm[static_cast<std::size_t>(std::lround((0.14 - g.s_min_m) / g.cell_m)) - 1], -f / 0.4, 1e-12);
}

}  // namespace
