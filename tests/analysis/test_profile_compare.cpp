// A simulated deposition profile against a measured one: areas and errors worked by hand.
#include <gtest/gtest.h>

#include <cmath>

#include "analysis/profile_compare.hpp"

using namespace talus;

TEST(ProfileCompare, IdenticalProfilesAgreeExactly) {
  const std::vector<double> x{-0.2, 0.0, 0.3, 0.7, 1.1}, h{0.05, 0.12, 0.08, 0.03, 0.0};
  const ProfileAgreement a = compare_profiles(x, h, x, h);
  EXPECT_EQ(a.rmse_m, 0.0);
  EXPECT_DOUBLE_EQ(a.overlap, 1.0);
}

TEST(ProfileCompare, ShiftedBlocksOverlapByTheirCommonArea) {
  // Height 0.1 on [0, 1] against the same on [0.5, 1.5]: common area 0.05, union 0.15.
  const std::vector<double> sx{0.0, 1.0}, sh{0.1, 0.1}, mx{0.5, 1.5}, mh{0.1, 0.1};
  const ProfileAgreement a = compare_profiles(sx, sh, mx, mh);
  EXPECT_NEAR(a.overlap, 1.0 / 3.0, 1e-12);
  // At the measured points: x = 0.5 (both 0.1), x = 1.5 (simulation 0, beyond its end).
  EXPECT_NEAR(a.rmse_m, std::sqrt(0.5 * 0.1 * 0.1), 1e-12);
}

TEST(ProfileCompare, CrossingTrianglesSplitWhereTheyCross) {
  // A rising ramp 0 → 0.2 and a falling one 0.2 → 0 on [0, 1] cross at x = 0.5, h = 0.1:
  // ∫min = 2 × (½ · 0.5 · 0.1) = 0.05, ∫max = 0.2 − 0.05 = 0.15.
  const std::vector<double> x{0.0, 1.0}, up{0.0, 0.2}, down{0.2, 0.0};
  const ProfileAgreement a = compare_profiles(x, up, x, down);
  EXPECT_NEAR(a.overlap, 1.0 / 3.0, 1e-12);
  EXPECT_NEAR(a.rmse_m, 0.2, 1e-12);
}

TEST(ProfileCompare, DisjointDepositsDoNotOverlap) {
  const std::vector<double> sx{0.0, 0.4}, sh{0.1, 0.1}, mx{0.6, 1.0}, mh{0.2, 0.0};
  const ProfileAgreement a = compare_profiles(sx, sh, mx, mh);
  EXPECT_EQ(a.overlap, 0.0);
  EXPECT_NEAR(a.rmse_m, std::sqrt(0.5 * 0.2 * 0.2), 1e-12);
}

TEST(ProfileCompare, HeightBetweenPointsIsLinearAndZeroOutside) {
  const std::vector<double> x{0.0, 1.0, 2.0}, h{0.0, 0.3, 0.1};
  EXPECT_NEAR(profile_height_at(x, h, 0.5), 0.15, 1e-15);
  EXPECT_NEAR(profile_height_at(x, h, 1.5), 0.2, 1e-15);
  EXPECT_EQ(profile_height_at(x, h, 2.0), 0.1);
  EXPECT_EQ(profile_height_at(x, h, -0.1), 0.0);
  EXPECT_EQ(profile_height_at(x, h, 2.1), 0.0);
}
