// Clump geometry: union mass properties against closed forms, the ellipsoid generator's
// convergence, the LIGGGHTS multisphere reader.
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <numbers>

#include "core/error.hpp"
#include "particles/clump_template.hpp"

using namespace talus;

namespace {

// Solid of revolution about z: ∫ f(z) dz by 20-point Gauss-Legendre on [a, b], exact for the
// polynomial integrands below (degree <= 39).
template <class F>
double gauss(double a, double b, F f) {
  static const double x[10] = {0.0765265211334973, 0.2277858511416451, 0.3737060887154195,
                               0.5108670019508271, 0.6360536807265150, 0.7463319064601508,
                               0.8391169718222188, 0.9122344282513259, 0.9639719272779138,
                               0.9931285991850949};
  static const double w[10] = {0.1527533871307258, 0.1491729864726037, 0.1420961093183820,
                               0.1316886384491766, 0.1181945319615184, 0.1019301198172404,
                               0.0832767415767048, 0.0626720483341091, 0.0406014298003869,
                               0.0176140071391521};
  const double m = 0.5 * (a + b), h = 0.5 * (b - a);
  double s = 0;
  for (int k = 0; k < 10; ++k) s += w[k] * (f(m + h * x[k]) + f(m - h * x[k]));
  return s * h;
}

struct Exact {
  double volume, centroid_z, axial, transverse;  // inertia per unit density about the centroid
};

// Union of spheres (r1 at z = 0) and (r2 at z = d), overlapping, neither inside the other.
Exact two_spheres(double r1, double r2, double d) {
  const double zp = (d * d + r1 * r1 - r2 * r2) / (2 * d);  // plane of the intersection circle
  auto rho2 = [&](double z) { return z <= zp ? r1 * r1 - z * z : r2 * r2 - (z - d) * (z - d); };
  auto integrate = [&](auto f) { return gauss(-r1, zp, f) + gauss(zp, d + r2, f); };
  const double pi = std::numbers::pi;
  const double v = integrate([&](double z) { return pi * rho2(z); });
  const double zc = integrate([&](double z) { return pi * rho2(z) * z; }) / v;
  const double axial = integrate([&](double z) { return 0.5 * pi * rho2(z) * rho2(z); });
  // A disc of radius ρ at height z about a transverse axis through the origin: π ρ² (ρ²/4 + z²).
  const double tr0 = integrate([&](double z) { return pi * rho2(z) * (0.25 * rho2(z) + z * z); });
  return {v, zc, axial, tr0 - v * zc * zc};
}

TEST(SphereUnion, TwoOverlappingSpheresMatchClosedForm) {
  for (const auto& [r1, r2, d] : {std::tuple{1.0, 1.0, 1.0}, std::tuple{1.0, 0.6, 1.2},
                                  std::tuple{0.55, 0.38, 0.32}}) {
    const Exact ex = two_spheres(r1, r2, d);
    const UnionProperties u = union_properties({{{0, 0, 0}, r1}, {{0, 0, d}, r2}});
    // The bound is rigorous; the estimate is far better than the bound.
    EXPECT_LE(std::fabs(u.volume_m3 - ex.volume), u.volume_bound_m3);
    EXPECT_LT(u.volume_bound_m3, 0.08 * ex.volume);
    EXPECT_NEAR(u.volume_m3, ex.volume, 2e-3 * ex.volume) << r1 << " " << r2 << " " << d;
    EXPECT_NEAR(u.centroid_m.z, ex.centroid_z, 2e-3 * d);
    EXPECT_NEAR(u.centroid_m.x, 0.0, 1e-9);
    // Principal moments ascending: the axial one is the smallest for two spheres on a line.
    EXPECT_LE(std::fabs(u.principal_m5.x - ex.axial), u.inertia_bound_m5);
    EXPECT_NEAR(u.principal_m5.x, ex.axial, 3e-3 * ex.axial);
    EXPECT_NEAR(u.principal_m5.y, ex.transverse, 3e-3 * ex.transverse);
    EXPECT_NEAR(u.principal_m5.z, ex.transverse, 3e-3 * ex.transverse);
    EXPECT_NEAR(std::fabs(u.axes[0].z), 1.0, 1e-6);
  }
}

TEST(SphereUnion, DisjointSpheresAddAndSurfaceIsExposedArea) {
  const UnionProperties u = union_properties({{{0, 0, 0}, 1.0}, {{3, 0, 0}, 0.5}});
  const double v = 4.0 / 3.0 * std::numbers::pi * (1.0 + 0.125);
  EXPECT_NEAR(u.volume_m3, v, 2e-3 * v);
  EXPECT_NEAR(u.surface_m2, 4 * std::numbers::pi * 1.25, 1e-9);
  // Two unit spheres at distance 1: each loses a cap of height 1/2, area 2π r h = π.
  const UnionProperties w = union_properties({{{0, 0, 0}, 1.0}, {{1, 0, 0}, 1.0}});
  EXPECT_NEAR(w.surface_m2, 2 * (4 * std::numbers::pi - std::numbers::pi), 2e-3 * 6 * std::numbers::pi);
}

TEST(Ellipsoid, ReferenceFormulas) {
  EXPECT_NEAR(ellipsoid_surface({1, 1, 1}), 4 * std::numbers::pi, 1e-5);
  // Prolate spheroid a = 2, b = c = 1: S = 2π b² (1 + a/(b e) asin e), e² = 1 − b²/a².
  const double e = std::sqrt(1 - 0.25);
  EXPECT_NEAR(ellipsoid_surface({2, 1, 1}), 2 * std::numbers::pi * (1 + 2 / e * std::asin(e)), 2e-5);
  EXPECT_NEAR(distance_to_ellipsoid_surface({1, 0.75, 0.55}, {0, 0, 0}), 0.55, 1e-12);
  EXPECT_NEAR(distance_to_ellipsoid_surface({1, 0.75, 0.55}, {0.5, 0, 0}),
              distance_to_ellipsoid_surface({1, 0.75, 0.55}, {-0.5, 0, 0}), 1e-12);
  EXPECT_NEAR(distance_to_ellipsoid_surface({2, 2, 2}, {0.3, 0.4, 0}), 1.5, 1e-9);
}

TEST(ClumpGenerator, ConvergesToEllipsoidWithSphereCount) {
  const Vec3 e{1.0, 0.75, 0.55};
  double prev_err = 1e9, prev_iou = 0;
  for (int n : {2, 6, 15, 40}) {
    const ClumpTemplate t = generate_ellipsoid_clump("rock", e, n);
    const ShapeReport r = compare_to_ellipsoid(t);
    double err = 0;
    for (int a = 0; a < 3; ++a) err = std::max(err, std::fabs(r.inertia_ratio[a] - 1.0));
    EXPECT_EQ(t.spheres.size(), static_cast<std::size_t>(n));
    EXPECT_LT(err, prev_err + 0.01) << n;  // (almost) monotone
    EXPECT_GT(r.overlap_iou, prev_iou) << n;
    prev_err = err;
    prev_iou = r.overlap_iou;
    // Body frame: centroid at the origin, x the long axis.
    EXPECT_GE(t.extent_m.x, t.extent_m.y);
    EXPECT_GE(t.extent_m.y, t.extent_m.z);
  }
  EXPECT_LT(prev_err, 0.02);  // 40 spheres: inertia within 2 % of the ellipsoid's
  EXPECT_GT(prev_iou, 0.97);
}

TEST(RoundedBox, ReferenceFormulasAtTheirLimits) {
  const Vec3 h{1.0, 0.75, 0.55};
  // No rounding: the box; full rounding of a cube: the ball.
  EXPECT_NEAR(rounded_box_volume(h, 0.0), 8 * 1.0 * 0.75 * 0.55, 1e-12);
  EXPECT_NEAR(rounded_box_surface(h, 0.0), 8 * (1.0 * 0.75 + 0.75 * 0.55 + 1.0 * 0.55), 1e-12);
  EXPECT_NEAR(rounded_box_volume({0.5, 0.5, 0.5}, 0.5), 4.0 / 3.0 * std::numbers::pi * 0.125, 1e-12);
  EXPECT_NEAR(rounded_box_surface({0.5, 0.5, 0.5}, 0.5), std::numbers::pi, 1e-12);
  const double v = rounded_box_volume(h, 0.0);
  const Vec3 box = rounded_box_inertia_per_density(h, 0.0);  // V (b² + c²) / 3, ascending
  EXPECT_NEAR(box.x, v * (0.75 * 0.75 + 0.55 * 0.55) / 3, 1e-3 * box.x);
  EXPECT_NEAR(box.z, v * (1.0 + 0.75 * 0.75) / 3, 1e-3 * box.z);
  const Vec3 ball = rounded_box_inertia_per_density({0.5, 0.5, 0.5}, 0.5);  // 2/5 V r²
  EXPECT_NEAR(ball.x, 0.4 * (std::numbers::pi / 6) * 0.25, 2e-3 * ball.x);
}

TEST(RoundedBox, ACoreAndAGridWithTheBoxsExtentsAndFlatFaces) {
  const Vec3 h{1.0, 0.75, 0.55};
  const double rho = 0.5 * 0.55;
  const ClumpTemplate t = generate_rounded_box_clump("angular", h, 0.5, 27);
  ASSERT_EQ(t.spheres.size(), 27u);  // a core of 3 along x, a surface grid of 4 × 3 × 2
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(t.extent_m[a], 2 * h[a], 1e-12) << a;
  double zmin = 1e300;
  int grid = 0;
  for (const SphereShape& s : t.spheres) {
    zmin = std::min(zmin, s.centre_m.z - s.radius_m);
    grid += s.radius_m == rho;
  }
  EXPECT_EQ(grid, 24);
  int on_bottom = 0;
  for (const SphereShape& s : t.spheres) on_bottom += std::fabs(s.centre_m.z - s.radius_m - zmin) < 1e-12;
  EXPECT_EQ(on_bottom, 15);  // a flat face: the grid's 4 × 3 points and the core's 3, in one plane
  const ShapeReport r = compare_to_reference(t);
  EXPECT_STREQ(reference_name(t), "rounded box");
  EXPECT_GT(r.overlap_iou, 0.8);
  EXPECT_GT(r.volume_ratio, 0.8);
  EXPECT_LT(r.volume_ratio, 1.0);  // between the spheres the faces dip: never more than the box
  for (int a = 0; a < 3; ++a) {
    EXPECT_GT(r.inertia_ratio[a], 0.7) << a;  // the mass missing is at the edges and corners
    EXPECT_LT(r.inertia_ratio[a], r.volume_ratio) << a;
  }
  // The count is a ceiling: fewer spheres, a coarser grid within it; 8 are the inner box's corners.
  EXPECT_LE(generate_rounded_box_clump("c", h, 0.5, 20).spheres.size(), 20u);
  EXPECT_EQ(generate_rounded_box_clump("c", h, 0.5, 8).spheres.size(), 8u);
}

TEST(Multisphere, ReadsPeerTemplateAndNamesBadLines) {
  const auto s = read_multisphere_file(TALUS_SOURCE_DIR "/examples/data/clump_ellipsoid.multisphere");
  ASSERT_EQ(s.size(), 6u);
  EXPECT_DOUBLE_EQ(s[4].centre_m.x, 0.62);
  EXPECT_DOUBLE_EQ(s[4].radius_m, 0.38);
  const ClumpTemplate t = make_clump_template("peer", s);
  // The peer's README: extents exactly 2a : 1.5a : 1.1a.
  EXPECT_NEAR(t.extent_m.x, 2.0, 1e-12);
  EXPECT_NEAR(t.extent_m.y, 1.5, 1e-12);
  EXPECT_NEAR(t.extent_m.z, 1.1, 1e-12);

  const std::string bad = testing::TempDir() + "bad.multisphere";
  std::ofstream(bad) << "# comment\n0 0 0 1\n0.5 0 0\n";
  try {
    read_multisphere_file(bad);
    FAIL() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(bad + ":3: expected four numbers"), std::string::npos) << e.what();
  }
  std::ofstream(bad) << "0 0 0 -1\n";
  EXPECT_THROW(read_multisphere_file(bad), InputError);
  std::ofstream(bad) << "# nothing\n";
  EXPECT_THROW(read_multisphere_file(bad), InputError);
  EXPECT_THROW(read_multisphere_file(bad + ".missing"), InputError);
}

}  // namespace
