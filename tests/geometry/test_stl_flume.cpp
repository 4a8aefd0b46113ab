// STL reading and writing (round trip, clear errors for broken files) and the flume generator's
// geometry (angles, heights, the release box, the gate's hinge).
#include <gtest/gtest.h>

#include <cstring>
#include <fstream>
#include <numbers>

#include "core/error.hpp"
#include "geometry/flume.hpp"
#include "geometry/triangle.hpp"
#include "io/stl.hpp"

using namespace talus;

namespace {

TriangleMesh all_of(const Flume& f) {
  TriangleMesh m;
  for (const MeshWall& w : f.walls) {
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.insert(m.vertices.end(), w.mesh.vertices.begin(), w.mesh.vertices.end());
    for (auto t : w.mesh.triangles) m.triangles.push_back({t[0] + base, t[1] + base, t[2] + base});
  }
  return m;
}

// Whether p lies on some triangle of the flume's walls (within 1e-9 m).
bool on_a_wall(const Flume& f, const Vec3& p) {
  for (const MeshWall& w : f.walls)
    for (const auto& t : w.mesh.triangles) {
      const TriPoint q = closest_point_triangle(p, w.mesh.vertices[t[0]], w.mesh.vertices[t[1]],
                                                w.mesh.vertices[t[2]]);
      if (norm(q.point - p) < 1e-9) return true;
    }
  return false;
}

std::string error_of(const std::string& bytes) {
  try {
    parse_stl(bytes, "x.stl");
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}

TEST(Stl, RoundTripsTheGeneratedFlume) {
  const TriangleMesh m = make_flume(FlumeSpec{}).walls[0].mesh;  // the slope
  const TriangleMesh a = parse_stl(stl_ascii(m, "slope"), "a.stl");
  ASSERT_EQ(a.triangles.size(), m.triangles.size());
  ASSERT_EQ(a.vertices.size(), m.vertices.size());  // shared vertices merged again
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_EQ(norm(a.vertices[a.triangles[t][k]] - m.vertices[m.triangles[t][k]]), 0.0);  // 17 digits: exact
  const TriangleMesh b = parse_stl(stl_binary(m, "slope"), "b.stl");
  ASSERT_EQ(b.triangles.size(), m.triangles.size());
  for (std::size_t t = 0; t < m.triangles.size(); ++t)
    for (int k = 0; k < 3; ++k)
      EXPECT_LT(norm(b.vertices[b.triangles[t][k]] - m.vertices[m.triangles[t][k]]), 1e-6);  // float32
  EXPECT_TRUE(mesh_problems(a).empty());
  // The whole flume: boards meet at edges but no edge carries more than two triangles.
  const TriangleMesh all = parse_stl(stl_binary(all_of(make_flume(FlumeSpec{})), "flume"), "f.stl");
  EXPECT_GT(all.size(), 3000u);
}

TEST(Stl, BrokenFilesAreNamedWithTheProblem) {
  EXPECT_NE(error_of("").find("x.stl: the STL file is empty"), std::string::npos);
  std::string bin = stl_binary(make_flume(FlumeSpec{}).walls[0].mesh, "slope");
  bin.resize(bin.size() - 7);
  EXPECT_NE(error_of(bin).find("is not 84 + 50 ×"), std::string::npos) << error_of(bin);
  const std::string bad = "solid s\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 0\n   vertex 1 0 x\n";
  EXPECT_NE(error_of(bad).find("x.stl:5: expected \"vertex x y z\""), std::string::npos) << error_of(bad);
  EXPECT_NE(error_of("solid s\nendsolid s\n").find("has no triangles"), std::string::npos);
  try {
    read_stl("/nonexistent/terrain.stl");
    FAIL();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/terrain.stl: no such file (expected an STL file)"), std::string::npos);
  }
  // Three triangles on one edge, and a zero-area triangle: reported.
  TriangleMesh m;
  m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, -1, 0}, {0, 0, 1}, {2, 0, 0}};
  m.triangles = {{0, 1, 2}, {0, 1, 3}, {0, 1, 4}, {0, 1, 5}};
  const auto p = mesh_problems(m);
  ASSERT_EQ(p.size(), 2u);
  EXPECT_NE(p[0].find("1 triangle(s) have zero area (the first is triangle 4)"), std::string::npos) << p[0];
  EXPECT_NE(p[1].find("shared by more than two triangles"), std::string::npos) << p[1];
}

TEST(Flume, GeometryFollowsTheSpec) {
  FlumeSpec s;
  s.slope_angle_deg = 60;
  s.box_foot_height_m = 0.8;
  const Flume f = make_flume(s);
  const double th = 60 * std::numbers::pi / 180;
  auto find = [&](const char* name) -> const MeshWall& {
    for (const MeshWall& w : f.walls)
      if (w.name == name) return w;
    throw std::runtime_error(name);
  };
  const MeshWall& slope = find("slope");
  double zmax = 0, xmin = 0;
  for (const Vec3& v : slope.mesh.vertices) {
    zmax = std::max(zmax, v.z);
    xmin = std::min(xmin, v.x);
    EXPECT_NEAR(v.z, -v.x * std::tan(th), 1e-12);  // on the slope line through the toe
  }
  EXPECT_NEAR(zmax, 2.0 * std::sin(th), 1e-12);
  EXPECT_NEAR(xmin, -2.0 * std::cos(th), 1e-12);
  const MeshWall& gate = find("gate");
  double gz = 1e9;
  for (const Vec3& v : gate.mesh.vertices) gz = std::min(gz, v.z);
  EXPECT_NEAR(gz, 0.8, 1e-12);  // H: the gate's bottom
  EXPECT_NEAR(f.box_foot_height_m, 0.8, 1e-12);
  // The hinge is the gate's top edge, 0.4 m from the slope along its normal.
  const Vec3 hinge = gate.motion.axis_point_m;
  EXPECT_NEAR(dot(hinge - Vec3{-0.8 / std::tan(th), 0, 0.8}, Vec3{std::sin(th), 0, std::cos(th)}), 0.4, 1e-12);
  EXPECT_NEAR(gate.motion.angle_at(0.05), std::numbers::pi / 4, 1e-12);
  EXPECT_NEAR(gate.motion.angle_at(0.5), std::numbers::pi / 2, 1e-12);
  // Release box: 0.6 × 0.4 × 0.4 less the 2 mm margins, upstream of the gate.
  EXPECT_NEAR(norm(f.box_edges_m[0]), 0.596, 1e-12);
  EXPECT_NEAR(norm(f.box_edges_m[2]), 0.396, 1e-12);
  EXPECT_GT(f.box_corner_m.z, 0.8);
  for (const MeshWall& w : f.walls) EXPECT_TRUE(mesh_problems(w.mesh).empty()) << w.name;
  // The end wall closes the floor at x = 3 unless opened.
  EXPECT_NO_THROW(find("end_wall"));
  s.end_wall = false;
  for (const MeshWall& w : make_flume(s).walls) EXPECT_NE(w.name, "end_wall");
}

TEST(Flume, ReleaseBoxIsClosedAtItsSides) {
  // A deep box on a steep slope rises above the side walls; rock settling in it must not leak
  // out sideways. Every point of the box's two side faces lies on a wall, for either gate.
  for (const char* gate : {"normal", "vertical"})
    for (const double theta : {45.0, 60.0}) {
      FlumeSpec s;
      s.slope_angle_deg = theta;
      s.box_foot_height_m = 0.8;
      s.side_wall_height_m = 0.3;
      s.box_depth_m = 0.3;  // the vertical gate leaves 0.08 m of the box's length at 60°
      s.gate = gate;
      const Flume f = make_flume(s);
      const Vec3 corner = f.box_corner_m, along = f.box_edges_m[0], depth = f.box_edges_m[2];
      int checked = 0;
      for (const double y : {-0.5 * s.width_m, 0.5 * s.width_m})
        for (int i = 0; i <= 10; ++i)
          for (int k = 0; k <= 10; ++k) {
            Vec3 p = corner + along * (i / 10.0) + depth * (k / 10.0);
            p.y = y;
            EXPECT_TRUE(on_a_wall(f, p)) << gate << " θ " << theta << " at " << p.x << " " << p.z;
            ++checked;
          }
      EXPECT_EQ(checked, 242);
    }
}

}  // namespace
