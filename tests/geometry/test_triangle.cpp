// The sphere-triangle kernel's shortcuts against the plain Voronoi-region search: the frame's
// quick face and half-plane tests decide contact exactly as the full search does, and the
// flat-interior flags mark only triangles whose every vertex sits inside a flat region.
#include <gtest/gtest.h>

#include <random>

#include "geometry/mesh.hpp"
#include "geometry/triangle.hpp"

using namespace talus;

namespace {

Vec3 random_vec(std::mt19937_64& g, double s) {
  std::uniform_real_distribution<double> u(-s, s);
  return {u(g), u(g), u(g)};
}

TEST(Triangle, QuickTestsDecideAsTheVoronoiSearch) {
  std::mt19937_64 g(20261215);
  std::uniform_real_distribution<double> ur(0.001, 0.03);
  int faces = 0, edges = 0, misses = 0;
  for (int n = 0; n < 200000; ++n) {
    const Vec3 a = random_vec(g, 0.05), b = random_vec(g, 0.05), c = random_vec(g, 0.05);
    if (norm(cross(b - a, c - a)) < 1e-5) continue;  // nearly degenerate: not what meshes hold
    const TriangleFrame f = TriangleFrame::of(a, b, c);
    const Vec3 p = random_vec(g, 0.06);
    const double r = ur(g);
    const TriPoint ref = closest_point_triangle(p, a, b, c);
    const double ref_d2 = norm2(p - ref.point);
    TriPoint q;
    double d2 = -1.0;
    const bool within = closest_point_triangle_within(p, r, f, a, b, c, q, d2);
    // The decision may differ only where the distance equals r to round-off.
    if (std::fabs(ref_d2 - r * r) > 1e-12 * r * r) ASSERT_EQ(within, ref_d2 < r * r) << n;
    if (!within) {
      ++misses;
      continue;
    }
    EXPECT_LT(norm(q.point - ref.point), 1e-12) << n;
    EXPECT_NEAR(d2, ref_d2, 1e-12 * r * r) << n;
    if (ref.feature == TriFeature::Face) {
      EXPECT_EQ(q.feature, TriFeature::Face) << n;
      ++faces;
    } else {
      ++edges;
    }
  }
  // Every branch was exercised.
  EXPECT_GT(faces, 1000);
  EXPECT_GT(edges, 1000);
  EXPECT_GT(misses, 1000);
}

TEST(Triangle, FaceOnlyKeepsFacePointsAndNothingElse) {
  const Vec3 a{0, 0, 0}, b{1, 0, 0}, c{0, 1, 0};
  const TriangleFrame f = TriangleFrame::of(a, b, c);
  TriPoint q;
  double d2;
  EXPECT_TRUE(closest_point_triangle_within({0.2, 0.2, 0.05}, 0.1, f, a, b, c, q, d2, true));
  EXPECT_EQ(q.feature, TriFeature::Face);
  EXPECT_NEAR(d2, 0.0025, 1e-15);
  // Beyond edge a-b by 0.02, within reach of the edge: a contact, but not a face one.
  EXPECT_TRUE(closest_point_triangle_within({0.5, -0.02, 0.05}, 0.1, f, a, b, c, q, d2, false));
  EXPECT_EQ(q.feature, TriFeature::Edge);
  EXPECT_FALSE(closest_point_triangle_within({0.5, -0.02, 0.05}, 0.1, f, a, b, c, q, d2, true));
}

int count(const std::vector<std::uint8_t>& v) {
  int n = 0;
  for (auto x : v) n += x;
  return n;
}

TEST(Mesh, FlatInteriorTrianglesAreAwayFromBordersAndFolds) {
  // A 4 × 4 grid: only the 2 × 2 middle cells have all their vertices inside the square.
  TriangleMesh sq;
  append_rectangle(sq, {0, 0, 0}, {0.4, 0, 0}, {0, 0.4, 0}, 0.1);
  const auto flat = flat_interior_triangles(sq);
  ASSERT_EQ(flat.size(), 32u);
  EXPECT_EQ(count(flat), 8);
  for (std::size_t t = 0; t < flat.size(); ++t) {
    bool inside = true;
    for (auto v : sq.triangles[t]) {
      const Vec3 x = sq.vertices[v];
      inside = inside && x.x > 1e-9 && x.x < 0.4 - 1e-9 && x.y > 1e-9 && x.y < 0.4 - 1e-9;
    }
    EXPECT_EQ(flat[t] != 0, inside) << t;
  }
  // Folded along x = 0.2 (a roof): the triangles with a vertex on the ridge are not flat.
  TriangleMesh roof = sq;
  for (Vec3& x : roof.vertices) x.z = 0.1 * std::fabs(x.x - 0.2);
  const auto froof = flat_interior_triangles(roof);
  for (std::size_t t = 0; t < froof.size(); ++t) {
    bool on_ridge = false;
    for (auto v : roof.triangles[t]) on_ridge = on_ridge || std::fabs(roof.vertices[v].x - 0.2) < 1e-9;
    if (on_ridge) EXPECT_EQ(froof[t], 0) << t;
  }
  EXPECT_EQ(count(froof), 0);  // every middle cell touches the ridge
  // Unwelded (each triangle its own vertices): no vertex is known to be interior.
  TriangleMesh loose;
  for (const auto& tri : sq.triangles) {
    const auto base = static_cast<std::uint32_t>(loose.vertices.size());
    for (auto v : tri) loose.vertices.push_back(sq.vertices[v]);
    loose.triangles.push_back({base, base + 1, base + 2});
  }
  EXPECT_EQ(count(flat_interior_triangles(loose)), 0);
}

}  // namespace
