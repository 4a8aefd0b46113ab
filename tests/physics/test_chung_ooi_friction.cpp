// Chung & Ooi (2011) tests 5-8: impacts whose outcome friction sets (inputs in
// shared/VERIFICATION.md), against rigid-body impact theory with Coulomb friction
// (docs/method.md derives it). The "coulomb" tangential form must give theory within 2 % where
// the contact slides throughout, and a tangential impulse within μ times the normal one in
// every impact; "liggghts" is run on the same cases and its deviation printed,
// not asserted (it is kept to reproduce LIGGGHTS, which breaks Coulomb's law at e < 1). In the
// rolling regime (the contact point stops) rigid-body theory and a compliant tangential spring
// part ways; what each form gives there is printed, and docs/method.md records it.
#include <gtest/gtest.h>

#include <cstdio>
#include <limits>
#include <numbers>

#include "physics/impact_rig.hpp"

using namespace talus;
using namespace talus::test;

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

/// A body in rigid-body impact theory; a plane has infinite mass and inertia and radius 0.
struct Body {
  double m, r, inertia;
  Vec3 v, w;
};
Body solid_sphere(double r, double rho, Vec3 v, Vec3 w) {
  const double m = sphere_mass(r, rho);
  return {m, r, 0.4 * m * r * r, v, w};
}
Body plane_body() { return {kInf, 0.0, kInf, {}, {}}; }

struct Rebound {
  Body a, b;
  bool slides;     ///< the contact slides throughout
  double slip_mps;  ///< |u_t| before, the contact point's tangential slip speed
  double threshold_mps;  ///< sliding when slip exceeds this
};

/// Body a hits body b, n the unit normal from b towards a; restitution e on the normal
/// relative velocity, Coulomb friction μ on the tangential impulse. The impulse on a is
/// J = J_n n + J_t with J_n = (1 + e) m* v_n; a tangential J_t changes the contact point's slip
/// by k J_t, k = 1/m_a + 1/m_b + r_a²/I_a + r_b²/I_b (3.5 / m* for solid spheres), so the
/// contact slides throughout when |u_t| > μ J_n k (then J_t = −μ J_n û_t) and otherwise stops
/// slipping (J_t = −u_t / k).
Rebound rigid_impact(Body a, Body b, Vec3 n, double e, double mu) {
  const Vec3 u = (a.v + cross(a.w, -a.r * n)) - (b.v + cross(b.w, b.r * n));
  const double vn = -dot(u, n);
  const Vec3 ut = u + vn * n;
  const double inv_m = 1.0 / a.m + 1.0 / b.m;
  const double k = inv_m + a.r * a.r / a.inertia + b.r * b.r / b.inertia;
  const double jn = (1.0 + e) * vn / inv_m;
  const double slip = norm(ut);
  const bool slides = slip > mu * jn * k;
  const Vec3 jt = slides ? ut * (-mu * jn / slip) : ut * (-1.0 / k);
  const Vec3 j = jn * n + jt;
  Rebound out{a, b, slides, slip, mu * jn * k};
  out.a.v += j * (1.0 / a.m);
  out.a.w += cross(-a.r * n, j) * (1.0 / a.inertia);
  out.b.v -= j * (1.0 / b.m);
  out.b.w += cross(b.r * n, -j) * (1.0 / b.inertia);
  return out;
}

/// |J_t| / (μ |J_n|) of the impulse a body took, from its velocity change: Coulomb's law at
/// every instant bounds it by 1 whatever the regime.
double coulomb_ratio(Vec3 dv, Vec3 n, double mu) {
  const double dvn = dot(dv, n);
  return norm(dv - dvn * n) / (mu * std::fabs(dvn));
}

/// Relative error of a measured value against theory.
double rel(double measured, double theory) { return std::fabs(measured - theory) / std::fabs(theory); }

constexpr double kTolerance = 0.02;  // the bound in gross sliding

const MaterialSpec kAluminium{7.0e10, 0.33, 2700};

/// Two aluminium spheres a (at −x) and b colliding along x with both forms: the rebound of each
/// against rigid-body theory (printed; asserted within 2 % for `coulomb` in gross sliding) and
/// Coulomb's bound on the impulse (asserted for `coulomb`). Prints sphere b's tangential values.
void check_two_spheres(const char* test, const Body& a, const Body& b, double w0, double e, double mu, double dt) {
  const Rebound th = rigid_impact(a, b, {-1, 0, 0}, e, mu);
  for (const ContactModel& law : hertz_forms()) {
    const auto r = two_sphere_impact(sphere_on_wall(kAluminium, kAluminium, e, mu), kAluminium.rho,
                                     {a.r, a.v, a.w}, {b.r, b.v, b.w}, dt, law);
    const double cr = coulomb_ratio(r.v_after - a.v, {1, 0, 0}, mu);
    std::printf("%s %-8s ω0 %5.1f %s v2_t' %.5f (theory %.5f, %+.2f %%) ω2' %.4f (theory %.4f, %+.2f %%) "
                "|J_t|/μJ_n %.3f\n",
                test, form_name(law).c_str(), w0, th.slides ? "sliding" : "rolling", r.v2_after.y, th.b.v.y,
                100 * (r.v2_after.y - th.b.v.y) / th.b.v.y, r.w2_after.z, th.b.w.z,
                100 * (r.w2_after.z - th.b.w.z) / th.b.w.z, cr);
    if (form_name(law) == "coulomb") EXPECT_LE(cr, 1.0 + 1e-3) << test << " ω0 " << w0;
    if (th.slides && form_name(law) == "coulomb") {
      EXPECT_LT(rel(r.v_after.y, th.a.v.y), kTolerance) << test << " ω0 " << w0;
      EXPECT_LT(rel(r.w_after.z, th.a.w.z), kTolerance) << test << " ω0 " << w0;
      EXPECT_LT(rel(r.v2_after.y, th.b.v.y), kTolerance) << test << " ω0 " << w0;
      EXPECT_LT(rel(r.w2_after.z, th.b.w.z), kTolerance) << test << " ω0 " << w0;
    }
    EXPECT_NEAR(r.e_normal, e, 0.01 * e) << test << " ω0 " << w0 << " " << form_name(law);
  }
}

}  // namespace

// Test 5: a small sphere (R = 10 µm) hits a plane of the same material at v_n = 5 m/s with
// tangential speeds v_t = v_n tan θ, no spin; μ = 0.3 and e = 1 (elastic, as Chung & Ooi).
// Sliding throughout for tan θ > 3.5 μ (1 + e) = 2.1: v_t' / v_t = 1 − μ (1 + e) v_n / v_t
// and ω' = 2.5 μ (1 + e) v_n / R; below, rigid theory's contact point stops: v_t' = 5/7 v_t.
TEST(ChungOoiFriction, Test5ObliqueSmallSphere) {
  struct M {
    const char* name;
    MaterialSpec m;
  };
  const double R = 1e-5, vn = 5.0, mu = 0.3, e = 1.0;
  for (const M& c : {M{"steel", {2.08e11, 0.30, 7850}}, M{"polyethylene", {1.0e9, 0.40, 1400}}}) {
    const double e_eff = c.m.E / (2.0 * (1.0 - c.m.nu * c.m.nu));
    const double dt = hertz_theory(e_eff, R, sphere_mass(R, c.m.rho), vn).t_c / 1000;
    // The torque's lever arm is R − δ, not R: the spin lags rigid theory by up to δ_max / R
    // (3.5 % for polyethylene, 0.6 % for steel).
    const double arm_loss = hertz_theory(e_eff, R, sphere_mass(R, c.m.rho), vn).delta_max / R;
    for (double theta_deg : {10.0, 30.0, 50.0, 60.0, 70.0, 80.0, 85.0}) {
      const double vt = vn * std::tan(theta_deg * std::numbers::pi / 180.0);
      const Rebound th = rigid_impact(solid_sphere(R, c.m.rho, {vt, 0, -vn}, {}), plane_body(), {0, 0, 1}, e, mu);
      for (const ContactModel& law : hertz_forms()) {
        const auto r = sphere_wall_impact(sphere_on_wall(c.m, c.m, e, mu), R, c.m.rho, {vt, 0, -vn}, dt, 1, {}, law);
        const double et = r.v_after.x / vt, et_th = th.a.v.x / vt;
        std::printf("test5 %-12s %-8s θ %4.0f° %s v_t'/v_t %.4f (theory %.4f, %+.2f %%) ω' %.4g (theory %.4g)\n",
                    c.name, form_name(law).c_str(), theta_deg, th.slides ? "sliding" : "rolling", et, et_th,
                    100 * (et - et_th) / et_th, r.w_after.y, th.a.w.y);
        if (th.slides && form_name(law) == "coulomb") {
          EXPECT_LT(rel(et, et_th), kTolerance) << c.name << " θ " << theta_deg;
          // The rebound angle from the normal, tan β' = v_t' / v_n'.
          EXPECT_LT(rel(std::atan2(r.v_after.x, r.v_after.z), std::atan2(th.a.v.x, th.a.v.z)), kTolerance)
              << c.name << " θ " << theta_deg;
          EXPECT_LT(r.w_after.y, th.a.w.y * (1 + kTolerance)) << c.name << " θ " << theta_deg;
          EXPECT_GT(r.w_after.y, th.a.w.y * (1 - kTolerance - arm_loss)) << c.name << " θ " << theta_deg;
        }
        if (form_name(law) == "coulomb")
          EXPECT_LE(coulomb_ratio(r.v_after - Vec3{vt, 0, -vn}, {0, 0, 1}, mu), 1.0 + 1e-3) << c.name << " θ " << theta_deg;
        EXPECT_NEAR(r.e_normal, e, 1e-3) << c.name << " θ " << theta_deg << " " << form_name(law);
      }
    }
  }
}

// Test 6: an aluminium sphere (R = 0.1 m) spinning at ω0 about a horizontal axis, no
// tangential velocity, hits a rigid plane at v_n = 0.2 m/s; μ = 0.4, e = 0.5. Sliding
// throughout for R ω0 > 3.5 μ (1 + e) v_n (ω0 > 4.2 rad/s): v_t' = μ (1 + e) v_n = 0.12 m/s
// and ω' = ω0 − 2.5 μ (1 + e) v_n / R; below, v_t' = 2/7 R ω0 and ω' = 2/7 ω0.
TEST(ChungOoiFriction, Test6SpinningSphereOnPlane) {
  const double R = 0.1, vn = 0.2, mu = 0.4, e = 0.5;
  const MaterialSpec rigid{kInf, 0.3, 0.0};
  const double e_eff = kAluminium.E / (1 - kAluminium.nu * kAluminium.nu);
  const double dt = hertz_theory(e_eff, R, sphere_mass(R, kAluminium.rho), vn).t_c / 1000;
  for (double w0 : {0.25, 0.5, 1.0, 2.0, 3.0, 4.0, 6.0, 10.0, 20.0, 50.0}) {
    const Rebound th =
        rigid_impact(solid_sphere(R, kAluminium.rho, {0, 0, -vn}, {0, w0, 0}), plane_body(), {0, 0, 1}, e, mu);
    for (const ContactModel& law : hertz_forms()) {
      const auto r = sphere_wall_impact(sphere_on_wall(kAluminium, rigid, e, mu), R, kAluminium.rho, {0, 0, -vn}, dt, 1,
                                        {0, w0, 0}, law);
      const double cr = coulomb_ratio(r.v_after - Vec3{0, 0, -vn}, {0, 0, 1}, mu);
      std::printf("test6 %-8s ω0 %5.1f %s v_t' %.5f (theory %.5f, %+.2f %%) ω' %.4f (theory %.4f, %+.2f %%) "
                  "|J_t|/μJ_n %.3f\n",
                  form_name(law).c_str(), w0, th.slides ? "sliding" : "rolling", r.v_after.x, th.a.v.x,
                  100 * (r.v_after.x - th.a.v.x) / th.a.v.x, r.w_after.y, th.a.w.y,
                  100 * (r.w_after.y - th.a.w.y) / th.a.w.y, cr);
      if (form_name(law) == "coulomb") EXPECT_LE(cr, 1.0 + 1e-3) << "ω0 " << w0;
      // The rolling limit: at small spin the contact sticks throughout and everything scales
      // with ω0; the compliant contact's rebound is then 0.96-0.97 of rigid theory's 2/7 R ω0
      // (its spin 1.08-1.10 of 2/7 ω0), asserted within 4 % below 1 rad/s.
      if (w0 <= 1.0 && form_name(law) == "coulomb") EXPECT_LT(rel(r.v_after.x, th.a.v.x), 0.04) << "ω0 " << w0;
      if (th.slides && form_name(law) == "coulomb") {
        EXPECT_LT(rel(r.v_after.x, th.a.v.x), kTolerance) << "ω0 " << w0;
        EXPECT_LT(rel(r.w_after.y, th.a.w.y), kTolerance) << "ω0 " << w0;
      }
      EXPECT_NEAR(r.e_normal, e, 0.01 * e) << "ω0 " << w0 << " " << form_name(law);
    }
  }
}

// Test 7: two equal aluminium spheres (R = 0.1 m) head-on at ±0.2 m/s, both spinning with the
// same angular velocity ω0 about z (the same vector: their surfaces at the contact move in
// opposite directions, slip 2 R ω0). μ = 0.4, e = 0.5. Sliding throughout for
// 2 R ω0 > 3.5 μ (1 + e) · 0.4 m/s (ω0 > 4.2 rad/s).
TEST(ChungOoiFriction, Test7EqualSpheresSpinning) {
  const double R = 0.1, v = 0.2, mu = 0.4, e = 0.5;
  const double e_eff = kAluminium.E / (2 * (1 - kAluminium.nu * kAluminium.nu));
  const double m = sphere_mass(R, kAluminium.rho);
  const double dt = hertz_theory(e_eff, R / 2, m / 2, 2 * v).t_c / 1000;
  for (double w0 : {1.0, 3.0, 6.0, 10.0, 20.0, 50.0}) {
    const Body a = solid_sphere(R, kAluminium.rho, {v, 0, 0}, {0, 0, w0});
    const Body b = solid_sphere(R, kAluminium.rho, {-v, 0, 0}, {0, 0, w0});
    check_two_spheres("test7", a, b, w0, e, mu, dt);
  }
}

// Test 8: an aluminium sphere of R = 0.1 m spinning at ω0 about z hits one of half its radius
// (R = 0.05 m, 1/8 of its mass, no spin) head-on at ±0.2 m/s; μ = 0.4, e = 0.5. m* = m1 / 9;
// sliding throughout for R1 ω0 > 3.5 μ (1 + e) · 0.4 m/s (ω0 > 8.4 rad/s).
TEST(ChungOoiFriction, Test8UnequalSpheres) {
  const double R1 = 0.1, R2 = 0.05, v = 0.2, mu = 0.4, e = 0.5;
  const double e_eff = kAluminium.E / (2 * (1 - kAluminium.nu * kAluminium.nu));
  const double m1 = sphere_mass(R1, kAluminium.rho), m2 = sphere_mass(R2, kAluminium.rho);
  const double dt = hertz_theory(e_eff, R1 * R2 / (R1 + R2), m1 * m2 / (m1 + m2), 2 * v).t_c / 1000;
  for (double w0 : {2.0, 5.0, 12.0, 20.0, 50.0}) {
    const Body a = solid_sphere(R1, kAluminium.rho, {v, 0, 0}, {0, 0, w0});
    const Body b = solid_sphere(R2, kAluminium.rho, {-v, 0, 0}, {});
    check_two_spheres("test8", a, b, w0, e, mu, dt);
  }
}

// The theory itself, on cases with known answers: a sliding sphere on a plane keeps
// v_t' = μ (1 + e) v_n whatever its spin, and a sticking one ends rolling (u_t' = 0).
TEST(ChungOoiFriction, RigidImpactTheoryKnownCases) {
  const Rebound slide = rigid_impact(solid_sphere(0.1, 2700, {0, 0, -0.2}, {0, 50, 0}), plane_body(), {0, 0, 1}, 0.5, 0.4);
  EXPECT_TRUE(slide.slides);
  EXPECT_NEAR(slide.a.v.x, 0.4 * 1.5 * 0.2, 1e-12);
  EXPECT_NEAR(slide.a.w.y, 50 - 2.5 * 0.4 * 1.5 * 0.2 / 0.1, 1e-12);
  EXPECT_NEAR(slide.a.v.z, 0.5 * 0.2, 1e-12);
  const Rebound roll = rigid_impact(solid_sphere(0.1, 2700, {0, 0, -0.2}, {0, 2, 0}), plane_body(), {0, 0, 1}, 0.5, 0.4);
  EXPECT_FALSE(roll.slides);
  EXPECT_NEAR(roll.a.v.x, 2.0 / 7.0 * 0.1 * 2, 1e-12);
  EXPECT_NEAR(roll.a.w.y, 2.0 / 7.0 * 2, 1e-12);
  // Two bodies: momentum is conserved.
  const Rebound two = rigid_impact(solid_sphere(0.1, 2700, {0.2, 0, 0}, {0, 0, 30}),
                                   solid_sphere(0.05, 2700, {-0.2, 0, 0}, {}), {-1, 0, 0}, 0.5, 0.4);
  const Vec3 p0 = two.a.m * Vec3{0.2, 0, 0} + two.b.m * Vec3{-0.2, 0, 0};
  const Vec3 p1 = two.a.m * two.a.v + two.b.m * two.b.v;
  EXPECT_NEAR(norm(p1 - p0), 0.0, 1e-12);
}
