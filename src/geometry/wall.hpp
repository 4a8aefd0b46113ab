#pragma once
// Walls and the sphere-wall geometry kernel. Every wall type answers one question — the
// closest point of the wall to a sphere centre — so a triangle (issue 4) is one more case of
// closest_point(); the contact law and the contact list never see the wall type.
#include <algorithm>
#include <cstdint>
#include <limits>
#include <string>

#include "core/vec3.hpp"

namespace talus {

enum class WallType : std::uint8_t { Plane, Rectangle };

struct Wall {
  WallType type = WallType::Plane;
  std::string name;
  std::uint16_t material = 0;
  Vec3 point;    ///< plane: any point on it; rectangle: the corner `origin`
  Vec3 normal;   ///< unit; plane: the side particles live on
  Vec3 u1, u2;   ///< rectangle: unit edge directions (orthogonal)
  double len1 = 0.0, len2 = 0.0;  ///< rectangle edge lengths, m
  Vec3 velocity_mps;              ///< rigid translation velocity (moving walls come later)
  double remove_at_s = std::numeric_limits<double>::infinity();
  bool active = true;
};

struct WallPoint {
  Vec3 normal;      ///< unit, from the wall towards the sphere centre
  double distance;  ///< centre-to-wall distance along normal (plane: signed)
};

/// A rectangle's closest point to c, as the offset from it to c.
inline Vec3 rectangle_offset(const Wall& w, const Vec3& c) {
  const Vec3 q = c - w.point;
  const double s = std::clamp(dot(q, w.u1), 0.0, w.len1);
  const double t = std::clamp(dot(q, w.u2), 0.0, w.len2);
  return q - s * w.u1 - t * w.u2;
}

/// Closest point query. A plane is one-sided (a centre behind it gives a negative distance,
/// i.e. an overlap larger than the radius, which the engine reports as a fault); a rectangle
/// is two-sided and includes its edges and corners, so a sphere hitting the edge of a board
/// is pushed along the edge normal.
inline WallPoint closest_point(const Wall& w, const Vec3& c) {
  if (w.type == WallType::Plane) return {w.normal, dot(c - w.point, w.normal)};
  const Vec3 d = rectangle_offset(w, c);
  const double dist = norm(d);
  if (dist > 1e-12) return {d * (1.0 / dist), dist};
  return {w.normal, 0.0};
}

/// Whether the centre c is closer than `cut` to the wall (a plane: on its side, or behind it):
/// closest_point's distance without its square root and division, for the neighbour build's
/// candidate test. At the bound itself the two can differ in the last bit, which no result
/// sees: a candidate that far away cannot touch before the next build.
inline bool closer_than(const Wall& w, const Vec3& c, double cut) {
  switch (w.type) {
    case WallType::Plane:
      return dot(c - w.point, w.normal) < cut;
    case WallType::Rectangle:
      return norm2(rectangle_offset(w, c)) < cut * cut;
  }
  return closest_point(w, c).distance < cut;  // a type with no fast case here
}

}  // namespace talus
