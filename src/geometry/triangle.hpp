#pragma once
// The sphere-triangle geometry kernel: the closest point of a triangle to a sphere centre, and
// which feature it lies on (the face, an edge or a vertex). Mesh contacts need the feature to
// give a sphere one contact per smooth surface patch (see Simulation::contact_forces).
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

}  // namespace talus
