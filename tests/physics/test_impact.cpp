// Normal and oblique impacts against Hertz theory and Chung & Ooi (2011) benchmarks 1-4
// (inputs in shared/VERIFICATION.md), with both tangential forms; tests 5-8 (friction in
// sliding and rolling impacts) are in test_chung_ooi_friction.cpp.
#include <gtest/gtest.h>

#include <limits>
#include <numbers>

#include "physics/impact_rig.hpp"

using namespace talus;
using namespace talus::test;

namespace {

double e_eff_same(double E, double nu) { return E / (2.0 * (1.0 - nu * nu)); }
double e_eff_rigid_pair(double E1, double nu1, double E2, double nu2) {
  return 1.0 / ((1 - nu1 * nu1) / E1 + (1 - nu2 * nu2) / E2);
}

// The paper's rock: E = 5e7 Pa, ν = 0.32, ρ = 2700, r = 9.5 mm (smallest class).
constexpr double kR = 0.0095, kRho = 2700;

struct RestitutionCase {
  double e, v;
};
class WallRestitution : public ::testing::TestWithParam<RestitutionCase> {};
class PairRestitution : public ::testing::TestWithParam<RestitutionCase> {};

TEST_P(WallRestitution, ReboundEqualsInput) {
  const auto [e, v] = GetParam();
  const MaterialSpec m;
  const auto th = hertz_theory(e_eff_same(m.E, m.nu), kR, sphere_mass(kR, kRho), v);
  for (const ContactModel& law : hertz_forms()) {
    const auto r = sphere_wall_impact(one_material(m, e, 0.3), kR, kRho, {0, 0, -v}, th.t_c / 400, 0, {}, law);
    EXPECT_NEAR(r.e_normal, e, 0.01 * e) << "e=" << e << " v=" << v << " " << form_name(law);
  }
}

TEST_P(PairRestitution, ReboundEqualsInput) {
  const auto [e, v] = GetParam();
  const MaterialSpec m;
  const double E = m.E / (2.0 * (1 - m.nu * m.nu));
  const auto th = hertz_theory(E, kR / 2, sphere_mass(kR, kRho) / 2, 2 * v);
  for (const ContactModel& law : hertz_forms()) {
    const auto r = sphere_sphere_impact(one_material(m, e, 0.3), kR, kRho, v, th.t_c / 400, law);
    EXPECT_NEAR(r.e_normal, e, 0.01 * e) << "e=" << e << " v=" << v << " " << form_name(law);
  }
}

const RestitutionCase kCases[] = {{0.26, 0.5}, {0.26, 3.0}, {0.5, 0.5}, {0.5, 3.0},
                                  {0.64, 0.5}, {0.64, 3.0}, {0.9, 0.5}, {0.9, 3.0}};
INSTANTIATE_TEST_SUITE_P(PaperRock, WallRestitution, ::testing::ValuesIn(kCases));
INSTANTIATE_TEST_SUITE_P(PaperRock, PairRestitution, ::testing::ValuesIn(kCases));

TEST(ElasticImpact, WallDurationAndPeakForceMatchHertz) {
  for (double v : {0.5, 3.0}) {
    const MaterialSpec m;
    const auto th = hertz_theory(e_eff_same(m.E, m.nu), kR, sphere_mass(kR, kRho), v);
    const auto r = sphere_wall_impact(one_material(m, 1.0, 0.0), kR, kRho, {0, 0, -v}, th.t_c / 1000);
    EXPECT_NEAR(r.contact_time_s, th.t_c, 0.02 * th.t_c) << v;
    EXPECT_NEAR(r.peak_force_n, th.f_max, 0.02 * th.f_max) << v;
    EXPECT_NEAR(r.peak_overlap_m, th.delta_max, 0.02 * th.delta_max) << v;
    EXPECT_NEAR(r.e_normal, 1.0, 1e-3);
  }
}

TEST(ElasticImpact, PairDurationAndPeakForceMatchHertz) {
  const MaterialSpec m;
  const double v = 1.0;
  const auto th = hertz_theory(e_eff_same(m.E, m.nu), kR / 2,
                               sphere_mass(kR, kRho) / 2, 2 * v);
  // E* of two identical spheres is E / (2(1-ν²)); e_eff_same already halves.
  const auto r = sphere_sphere_impact(one_material(m, 1.0, 0.0), kR, kRho, v, th.t_c / 1000);
  EXPECT_NEAR(r.contact_time_s, th.t_c, 0.02 * th.t_c);
  EXPECT_NEAR(r.peak_force_n, th.f_max, 0.02 * th.f_max);
  EXPECT_NEAR(r.peak_overlap_m, th.delta_max, 0.02 * th.delta_max);
}

// Chung & Ooi test 1: two equal spheres head-on at ±10 m/s, elastic.
TEST(ChungOoi, Test1HeadOnSpheres) {
  struct M {
    double E, nu, rho, fmax, dmax, tc;
  };
  for (const M& c : {M{4.8e10, 0.20, 2800, 10.7e3, 274e-6, 40.3e-6},
                     M{2.0e10, 0.25, 2500, 7.11e3, 368e-6, 54.2e-6}}) {
    const double R = 0.010;
    const auto th = hertz_theory(e_eff_same(c.E, c.nu), R / 2, sphere_mass(R, c.rho) / 2, 20.0);
    // The published values are what our closed form gives (to their 3 digits)...
    EXPECT_NEAR(th.f_max, c.fmax, 0.01 * c.fmax);
    EXPECT_NEAR(th.delta_max, c.dmax, 0.01 * c.dmax);
    EXPECT_NEAR(th.t_c, c.tc, 0.01 * c.tc);
    // ...and the simulation reproduces the closed form.
    for (const ContactModel& law : hertz_forms()) {
      const auto r = sphere_sphere_impact(one_material({c.E, c.nu, c.rho}, 1.0, 0.0), R, c.rho, 10.0,
                                          th.t_c / 1000, law);
      EXPECT_NEAR(r.peak_force_n, th.f_max, 0.02 * th.f_max) << form_name(law);
      EXPECT_NEAR(r.peak_overlap_m, th.delta_max, 0.02 * th.delta_max) << form_name(law);
      EXPECT_NEAR(r.contact_time_s, th.t_c, 0.02 * th.t_c) << form_name(law);
      EXPECT_NEAR(r.e_normal, 1.0, 1e-3) << form_name(law);
    }
  }
}

MaterialTable rigid_wall(MaterialSpec s, double e, double mu) {
  return sphere_on_wall(s, {std::numeric_limits<double>::infinity(), 0.3, 0.0}, e, mu);
}
double e_eff_rigid(double E, double nu) { return E / (1.0 - nu * nu); }

// Chung & Ooi test 2: sphere on a rigid plane at 0.2 m/s, elastic (a wall material of infinite
// Young's modulus, so E* = E / (1 − ν²)).
TEST(ChungOoi, Test2SphereOnPlane) {
  struct M {
    double E, nu, rho, fmax, dmax, tc;
  };
  for (const M& c : {M{7.0e10, 0.30, 2699, 11.37e3, 49.7e-6, 732e-6},
                     M{4.0e10, 0.35, 1800, 7.23e3, 52.1e-6, 767e-6}}) {
    const double R = 0.10, v = 0.2;
    const auto th = hertz_theory(e_eff_rigid(c.E, c.nu), R, sphere_mass(R, c.rho), v);
    EXPECT_NEAR(th.f_max, c.fmax, 0.01 * c.fmax);
    EXPECT_NEAR(th.delta_max, c.dmax, 0.01 * c.dmax);
    EXPECT_NEAR(th.t_c, c.tc, 0.01 * c.tc);
    for (const ContactModel& law : hertz_forms()) {
      const auto r = sphere_wall_impact(rigid_wall({c.E, c.nu, c.rho}, 1.0, 0.0), R, c.rho, {0, 0, -v},
                                        th.t_c / 1000, 1, {}, law);
      EXPECT_NEAR(r.peak_force_n, th.f_max, 0.02 * th.f_max) << form_name(law);
      EXPECT_NEAR(r.peak_overlap_m, th.delta_max, 0.02 * th.delta_max) << form_name(law);
      EXPECT_NEAR(r.contact_time_s, th.t_c, 0.02 * th.t_c) << form_name(law);
    }
  }
}

// Chung & Ooi test 3: Al oxide and cast iron spheres, R = 2.5 mm, 3.9 m/s, e from 0 to 1.
TEST(ChungOoi, Test3RestitutionSweep) {
  for (const MaterialSpec m : {MaterialSpec{3.8e11, 0.23, 4000}, MaterialSpec{1.0e11, 0.25, 7000}}) {
    const double R = 0.0025, v = 3.9;
    const auto th = hertz_theory(e_eff_rigid(m.E, m.nu), R, sphere_mass(R, m.rho), v);
    for (double e : {0.05, 0.2, 0.4, 0.6, 0.8, 1.0})
      for (const ContactModel& law : hertz_forms()) {
        const auto r = sphere_wall_impact(rigid_wall(m, e, 0.0), R, m.rho, {0, 0, -v}, th.t_c / 1000, 1, {}, law);
        EXPECT_NEAR(r.e_normal, e, 0.01 * e) << "E=" << m.E << " e=" << e << " " << form_name(law);
      }
  }
  const auto th = hertz_theory(e_eff_rigid(3.8e11, 0.23), 0.0025, sphere_mass(0.0025, 4000), 3.9);
  EXPECT_NEAR(th.f_max, 615, 0.01 * 615);
  EXPECT_NEAR(th.delta_max, 8.09e-6, 0.01 * 8.09e-6);
  EXPECT_NEAR(th.t_c, 6.10e-6, 0.01 * 6.10e-6);
  for (const ContactModel& law : hertz_forms()) {
    const auto r = sphere_wall_impact(rigid_wall({3.8e11, 0.23, 4000}, 1.0, 0.0), 0.0025, 4000, {0, 0, -3.9},
                                      th.t_c / 1000, 1, {}, law);
    EXPECT_NEAR(r.peak_force_n, th.f_max, 0.02 * th.f_max) << form_name(law);
    EXPECT_NEAR(r.peak_overlap_m, th.delta_max, 0.02 * th.delta_max) << form_name(law);
    EXPECT_NEAR(r.contact_time_s, th.t_c, 0.02 * th.t_c) << form_name(law);
  }
}

// Chung & Ooi test 4: oblique impact of an Al oxide sphere on an Al alloy plane, μ = 0.092,
// e = 0.98. In gross sliding (tan θ > 3.5 μ (1+e)) rigid-body theory gives the rebound spin
// ω' = 2.5 μ (1+e) v_n / R and tangential restitution e_t = 1 − μ (1+e) v_n / v_t.
TEST(ChungOoi, Test4ObliqueGrossSliding) {
  const MaterialSpec s{3.8e11, 0.23, 4000}, w{7.0e10, 0.33, 2700};
  const double R = 0.0025, v = 3.9, mu = 0.092, e = 0.98;
  const double Eeff = e_eff_rigid_pair(s.E, s.nu, w.E, w.nu);
  for (double theta_deg : {45.0, 60.0, 80.0}) {
    const double th_rad = theta_deg * std::numbers::pi / 180.0;
    const double vn = v * std::cos(th_rad), vt = v * std::sin(th_rad);
    ASSERT_GT(std::tan(th_rad), 3.5 * mu * (1 + e));
    const auto th = hertz_theory(Eeff, R, sphere_mass(R, s.rho), vn);
    const double omega_theory = 2.5 * mu * (1 + e) * vn / R;
    const double et_theory = 1.0 - mu * (1 + e) * vn / vt;
    for (const ContactModel& law : hertz_forms()) {
      const auto r = sphere_wall_impact(sphere_on_wall(s, w, e, mu), R, s.rho, {vt, 0, -vn}, th.t_c / 1000, 1, {},
                                        law);
      EXPECT_NEAR(std::fabs(r.w_after.y), omega_theory, 0.02 * omega_theory) << theta_deg << " " << form_name(law);
      EXPECT_NEAR(r.v_after.x / vt, et_theory, 0.02 * et_theory) << theta_deg << " " << form_name(law);
      EXPECT_NEAR(r.e_normal, e, 0.01 * e) << theta_deg << " " << form_name(law);
    }
    if (theta_deg == 45.0) {
      EXPECT_NEAR(omega_theory, 502, 2);
      EXPECT_NEAR(et_theory, 0.818, 0.001);
    }
  }
}

}  // namespace
