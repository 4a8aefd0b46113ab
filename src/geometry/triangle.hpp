#pragma once
// The sphere-triangle geometry kernel: the closest point of a triangle to a sphere centre, and
// which feature it lies on (the face, an edge or a vertex). Mesh contacts need the feature to
// give a sphere one contact per smooth surface patch (geometry/mesh_patch.hpp).
#include <cstdint>

#include "core/vec3.hpp"

namespace talus {

enum class TriFeature : std::uint8_t { Face, Edge, Vertex };

struct TriPoint {
  Vec3 point;
  TriFeature feature;
};

/// Closest point of triangle (a, b, c) to p, by the Voronoi regions of its vertices, edges and
/// face (Ericson, Real-Time Collision Detection, 5.1.5), with the feature it lies on.
inline TriPoint closest_point_triangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = dot(ab, ap), d2 = dot(ac, ap);
  if (d1 <= 0.0 && d2 <= 0.0) return {a, TriFeature::Vertex};
  const Vec3 bp = p - b;
  const double d3 = dot(ab, bp), d4 = dot(ac, bp);
  if (d3 >= 0.0 && d4 <= d3) return {b, TriFeature::Vertex};
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return {a + ab * (d1 / (d1 - d3)), TriFeature::Edge};
  const Vec3 cp = p - c;
  const double d5 = dot(ab, cp), d6 = dot(ac, cp);
  if (d6 >= 0.0 && d5 <= d6) return {c, TriFeature::Vertex};
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return {a + ac * (d2 / (d2 - d6)), TriFeature::Edge};
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0)
    return {b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6))), TriFeature::Edge};
  const double denom = 1.0 / (va + vb + vc);
  return {a + ab * (vb * denom) + ac * (vc * denom), TriFeature::Face};
}

/// A triangle's plane and the lines of its three edges, as offsets a point is tested against
/// with one dot product each: h = dot(p, normal) − plane_offset is the signed distance from the
/// plane, s_e = dot(p, edge_normal[e]) − edge_offset[e] how far p lies beyond edge e (the
/// in-plane outward normal; edges a→b, b→c, c→a). 128 bytes, two cache lines.
struct TriangleFrame {
  Vec3 normal;
  double plane_offset = 0.0;
  Vec3 edge_normal[3];
  double edge_offset[3] = {0.0, 0.0, 0.0};

  /// Signed distance of p from the plane (positive on the normal's side).
  double height(const Vec3& p) const { return dot(p, normal) - plane_offset; }
  /// How far p lies beyond the farthest of the three edge lines (≤ 0: above the face).
  double beyond_edges(const Vec3& p) const {
    const double s0 = dot(p, edge_normal[0]) - edge_offset[0];
    const double s1 = dot(p, edge_normal[1]) - edge_offset[1];
    const double s2 = dot(p, edge_normal[2]) - edge_offset[2];
    return std::fmax(s0, std::fmax(s1, s2));
  }

  static TriangleFrame of(const Vec3& a, const Vec3& b, const Vec3& c) {
    TriangleFrame f;
    f.normal = normalized(cross(b - a, c - a));
    f.plane_offset = dot(a, f.normal);
    const Vec3 from[3] = {a, b, c}, to[3] = {b, c, a};
    for (int e = 0; e < 3; ++e) {
      f.edge_normal[e] = normalized(cross(to[e] - from[e], f.normal));
      f.edge_offset[e] = dot(from[e], f.edge_normal[e]);
    }
    return f;
  }
};

/// Whether triangle (a, b, c), with its frame f, comes closer than r to p; if so, the closest
/// point and its feature in q and the squared distance in d2. The common cases cost three dot
/// products after the plane's: a point above the face (the closest point is its projection),
/// and a point beyond one edge's line by sqrt(r² − h²) or more (the distance to the triangle is
/// at least that to the half-plane, so no contact). Only a point near an edge or vertex goes
/// through the Voronoi-region search. face_only: only a face point counts (a flat interior
/// triangle, whose edge and vertex points a coplanar neighbour's face point stands for).
inline bool closest_point_triangle_within(const Vec3& p, double r, const TriangleFrame& f, const Vec3& a,
                                          const Vec3& b, const Vec3& c, TriPoint& q, double& d2,
                                          bool face_only = false) {
  const double h = f.height(p);
  const double r2 = r * r;
  const double rho2 = r2 - h * h;  // room left in the plane
  if (rho2 <= 0.0) return false;
  const double s = f.beyond_edges(p);
  if (s <= 0.0) {
    q = {p - f.normal * h, TriFeature::Face};
    d2 = h * h;
    return true;
  }
  if (face_only || s * s >= rho2) return false;
  q = closest_point_triangle(p, a, b, c);
  d2 = norm2(p - q.point);
  return d2 < r2;
}

}  // namespace talus
