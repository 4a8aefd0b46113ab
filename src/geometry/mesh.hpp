#pragma once
// Triangle-mesh walls: STL surfaces and the generated flume. A mesh has a reference geometry
// (at t = 0, after the scenario's scale/rotation/translation), a material, an optional rigid
// motion (translation and/or rotation about an axis with the angle a piecewise-linear function
// of time) and an optional removal time. MeshSet flattens all triangles into arrays the
// contact kernel reads, with their current positions.
#include <array>
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/triangle.hpp"

namespace talus {

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;
  std::size_t size() const { return triangles.size(); }
};

/// What looks broken in a mesh: non-finite or out-of-range vertices, zero-area triangles,
/// edges shared by more than two triangles. Empty when the mesh is fine.
std::vector<std::string> mesh_problems(const TriangleMesh& m);

/// Appends the rectangle origin + s e1 + t e2 (s, t in [0, 1]) as a grid of triangles no
/// longer than max_edge_m along either edge (two triangles per grid cell, shared vertices).
void append_rectangle(TriangleMesh& m, const Vec3& origin, const Vec3& e1, const Vec3& e2,
                      double max_edge_m);

/// Appends the planar convex quadrilateral p00 p10 p11 p01 (in order round its edge) as a
/// bilinear grid of triangles, fine enough that no grid edge is longer than max_edge_m.
void append_quad(TriangleMesh& m, const Vec3& p00, const Vec3& p10, const Vec3& p11,
                 const Vec3& p01, double max_edge_m);

/// Per triangle of m: 1 when all three of its vertices are flat interior vertices, i.e. every
/// triangle sharing the vertex lies in one plane (unit normals within 1e-12) and every edge at
/// the vertex belongs to exactly two triangles. Vertices must be shared (welded), as the STL
/// reader and the flume generator make them; an unwelded mesh has no flat interior triangles.
std::vector<std::uint8_t> flat_interior_triangles(const TriangleMesh& m);

/// Rotation of v by angle about a unit axis (Rodrigues).
Vec3 rotate_about(const Vec3& v, const Vec3& axis, double angle_rad);

struct MeshMotion {
  Vec3 velocity_mps;                 ///< translation, from t = 0
  Vec3 axis_point_m, axis_direction; ///< rotation axis at t = 0 (unit direction)
  std::vector<double> time_s, angle_rad;  ///< piecewise-linear angle(t), held outside the table
  bool rotates() const { return !time_s.empty(); }
  bool moves() const { return rotates() || norm2(velocity_mps) > 0.0; }
  double angle_at(double t) const;
  double angular_rate_at(double t) const;  ///< rad/s (the table's slope; 0 outside it)
};

struct MeshWall {
  std::string name;
  std::uint16_t material = 0;
  TriangleMesh mesh;  ///< reference geometry at t = 0
  MeshMotion motion;
  double remove_at_s = std::numeric_limits<double>::infinity();
  bool active = true;
};

/// All mesh triangles, flattened, at their current positions.
struct MeshSet {
  std::vector<MeshWall> meshes;
  std::vector<Vec3> a, b, c;              // per triangle, current
  std::vector<TriangleFrame> frame;       // per triangle, current: unit normal, plane, edge lines
  // Per triangle: 1 when every vertex is inside a flat region of its mesh (all triangles
  // round it coplanar, every edge at it shared by two). A sphere near such a triangle but not
  // above its face lies above a coplanar neighbour, whose face contact stands for the patch:
  // only the face can contribute (see flat_interior_triangles).
  std::vector<std::uint8_t> flat_interior;
  std::vector<std::uint16_t> mesh_of;     // per triangle
  std::vector<std::uint32_t> first;       // per mesh: its triangles [first[m], first[m+1])
  // Per mesh, current motion state.
  std::vector<Vec3> velocity, omega, pivot;
  std::vector<double> angle, reach;       // angle now; max vertex distance from the axis
  std::vector<Vec3> build_offset;         // translation at the last neighbour build
  std::vector<double> build_angle;

  std::size_t size() const { return a.size(); }
  bool empty() const { return a.empty(); }
  /// Builds the flat arrays at t = 0.
  void init();
  /// Moves the moving meshes to schedule time t (t < 0, even −inf: not started). Returns true
  /// if anything moved.
  bool update(double t);
  /// Upper bound of how far any vertex of any mesh moved since mark_build().
  double max_displacement_since_build() const;
  void mark_build();
  /// Velocity of mesh m's surface at point p.
  Vec3 velocity_at(std::uint16_t m, const Vec3& p) const {
    return velocity[m] + cross(omega[m], p - pivot[m]);
  }
};

}  // namespace talus
