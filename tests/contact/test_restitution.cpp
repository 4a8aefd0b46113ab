// The restitution of a damped normal contact (contact/restitution.hpp) against the closed form
// where one exists, and its inverse, which the "coulomb" tangential form takes its damping from.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "contact/material.hpp"
#include "contact/restitution.hpp"

using namespace talus;

namespace {

// The linear spring-dashpot's rebound, exp(−ζπ / sqrt(1 − ζ²)), with c = 2ζ.
double linear_closed_form(double zeta) { return std::exp(-zeta * std::numbers::pi / std::sqrt(1 - zeta * zeta)); }

TEST(Restitution, LinearMatchesTheClosedForm) {
  for (double zeta : {0.01, 0.1, 0.3, 0.6, 0.9})
    EXPECT_NEAR(normal_restitution(kLinearNormal, 2 * zeta, false), linear_closed_form(zeta), 1e-9) << zeta;
  EXPECT_NEAR(normal_restitution(kLinearNormal, 0.0, false), 1.0, 1e-9);
  EXPECT_NEAR(normal_restitution(kHertzNormal, 0.0, false), 1.0, 1e-9);
}

// LIGGGHTS' damping coefficient for Hertz (−2 sqrt(5/6) β) is a fit; the integral shows how
// close it comes to the e it is given: 2e-5 across the range.
TEST(Restitution, LiggghtsHertzDampingGivesItsRestitution) {
  for (double e : {0.05, 0.26, 0.5, 0.64, 0.9})
    EXPECT_NEAR(normal_restitution(kHertzNormal, MaterialTable::damping_factor(e) * std::sqrt(1.5), false), e, 1e-4 * e)
        << e;
}

// Flooring the force at zero ends the contact before the overlap closes, while the damping
// still brakes: the rebound is livelier for the same c, and the more so the larger c.
TEST(Restitution, FlooredReboundsAreLivelier) {
  double gap = 0.0;
  for (double c : {0.1, 0.5, 1.0, 2.0}) {
    const double free = normal_restitution(kHertzNormal, c, false), floored = normal_restitution(kHertzNormal, c, true);
    EXPECT_GT(floored, free) << c;
    EXPECT_GT(floored - free, gap) << c;
    gap = floored - free;
    EXPECT_GT(normal_restitution(kLinearNormal, c, true), normal_restitution(kLinearNormal, c, false)) << c;
  }
}

TEST(Restitution, DampingForRestitutionInvertsIt) {
  for (NormalModel m : {kHertzNormal, kLinearNormal})
    for (bool floored : {false, true})
      for (double e : {0.01, 0.05, 0.26, 0.5, 0.64, 0.9, 0.99}) {
        const double c = damping_for_restitution(m, e, floored);
        EXPECT_GT(c, 0.0);
        EXPECT_NEAR(normal_restitution(m, c, floored), e, 1e-8) << e << " floored " << floored;
        EXPECT_EQ(damping_for_restitution(m, e, floored), c);  // remembered, the same bits
      }
  // The linear unfloored case has the closed form's ζ.
  const double l = std::log(0.26);
  EXPECT_NEAR(damping_for_restitution(kLinearNormal, 0.26, false) / 2, -l / std::sqrt(l * l + std::numbers::pi * std::numbers::pi),
              1e-8);
  EXPECT_EQ(damping_for_restitution(kHertzNormal, 1.0, true), 0.0);
  // Below a millionth the rebound is solved as 1e-6, finite and positive (e falls as 1/c²).
  for (NormalModel m : {kHertzNormal, kLinearNormal}) {
    const double c = damping_for_restitution(m, 1e-12, true);
    EXPECT_EQ(c, damping_for_restitution(m, 1e-6, true));
    EXPECT_GT(c, 900.0);
    EXPECT_LT(c, 1200.0);
  }
}

}  // namespace
