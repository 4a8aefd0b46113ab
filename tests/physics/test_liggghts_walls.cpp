// The `liggghts` form at a wall, against LIGGGHTS 3.8 itself: one sphere (r = 10 mm, 2700
// kg/m³, E = 5e7 Pa, ν = 0.32) striking a plane obliquely without gravity, e = 0.64, μ = 0.325,
// dt = 1e-6 s, 3000 steps; LIGGGHTS' numbers recorded from bench/liggghts_walls/run.sh (pair
// gran hertz, tangential history, fix wall/gran primitive zplane). The three cases are in the
// regimes where the lever arm counts: the contact sticking (v_t / v_n = 1), sliding throughout
// (3), and a back-spinning sphere. With the arm to the surface (r − δ) instead of LIGGGHTS'
// r − δ/2 the spin after differs in the fourth digit; here they agree to rounding.
#include <gtest/gtest.h>

#include "helpers.hpp"

using namespace talus;
using namespace talus::test;

namespace {

struct Oblique {
  double vt_mps, w0_radps;                      // in
  double x_m, vx_mps, vz_mps, wy_radps;         // LIGGGHTS' after 3000 steps
};

// bench/liggghts_walls/run.sh, LIGGGHTS-PUBLIC 3.8.0 (Debian 3.8.0+repack1-9+b2), 2026-12-21.
constexpr Oblique kLiggghts[] = {
    {1.0, 0.0, 0.0022652307409524049, 0.67418257714276342, 0.63998933024446358, 80.255040824276961},
    {3.0, 0.0, 0.0078705166647512967, 2.4269905528527476, 0.63998933024446358, 141.25714347413484},
    {0.5, -80.0, 0.00059414725251785933, 0.075675287891076928, 0.63998933024446358, 24.476197708729877},
};

template <class Tangential>
Particles strike(const Oblique& c) {
  Particles p;
  p.add(sphere({0, 0, 0.0105}, 0.01, 2700, {c.vt_mps, 0, -1.0}, {0, c.w0_radps, 0}));
  Simulation sim(config(1e-6), one_material({}, 0.64, 0.325), HertzMindlin<Tangential>{},
                 {plane({0, 0, 0}, {0, 0, 1})}, std::move(p));
  sim.step(3000);
  return sim.particles();
}

TEST(LiggghtsWalls, ObliqueImpactGivesLiggghtsNumbers) {
  for (const Oblique& c : kLiggghts) {
    const Particles q = strike<TangentialLiggghts>(c);
    const double tol = 1e-12;
    EXPECT_NEAR(q.x[0].x, c.x_m, tol * c.x_m) << c.vt_mps;
    EXPECT_NEAR(q.v[0].x, c.vx_mps, tol * c.vx_mps) << c.vt_mps;
    EXPECT_NEAR(q.v[0].z, c.vz_mps, tol * c.vz_mps) << c.vt_mps;
    EXPECT_NEAR(q.w[0].y, c.wy_radps, tol * c.wy_radps) << c.vt_mps;
  }
}

// Where each form puts a wall contact's point (the end of its lever arm, which the snapshots'
// forces report): `coulomb` on the surface, `liggghts` in the middle of the overlap.
template <class Tangential>
double contact_point_z(double overlap_m) {
  Particles p;
  p.add(sphere({0, 0, 0.01 - overlap_m}, 0.01, 2700));
  Simulation sim(config(1e-6), one_material({}, 0.64, 0.325), HertzMindlin<Tangential>{},
                 {plane({0, 0, 0}, {0, 0, 1})}, std::move(p));
  sim.step(1);  // the contact found and touching
  const std::vector<ContactForce> c = sim.contact_force_list();
  EXPECT_EQ(c.size(), 1u);
  const double overlap_now = 0.01 - sim.particles().x[0].z;
  return c.empty() ? 1.0 : c[0].point_m.z / overlap_now;  // in overlaps below the surface
}

TEST(LiggghtsWalls, EachFormPutsTheWallContactPointWhereItsArmEnds) {
  EXPECT_NEAR(contact_point_z<TangentialCoulomb>(1e-4), 0.0, 1e-9);
  EXPECT_NEAR(contact_point_z<TangentialLiggghts>(1e-4), -0.5, 1e-9);
}

}  // namespace
