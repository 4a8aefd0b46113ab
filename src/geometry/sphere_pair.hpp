#pragma once
// Two touching spheres: the unit normal, the overlap and the lever arms to the contact point.
// One definition for the contact pass's scalar path and its vectorised blocks.
#include <cmath>

#include "core/vec3.hpp"

namespace talus {

/// R* = r_i r_j / (r_i + r_j), the pair's effective radius: the one definition (the neighbour
/// list stores it per pair, the energy and the laws read it from there).
inline double effective_radius(double ri, double rj) { return ri * rj / (ri + rj); }

struct SpherePairGeometry {
  Vec3 normal;        ///< unit, from j towards i
  double overlap_m;   ///< δ = r_i + r_j − |d|
  double arm_i_m;     ///< from i's centre to the contact point: −a_i n, a_i = r_i − δ/2
  double arm_j_m;     ///< from j's centre: +a_j n, a_j = r_j − δ/2
};

/// From d = x_i − x_j and its squared length (> 0, below (r_i + r_j)²).
[[gnu::always_inline]] inline SpherePairGeometry sphere_pair_geometry(const Vec3& d, double dist2, double ri,
                                                                      double rj) {
  const double dist = std::sqrt(dist2);
  const double inv = 1.0 / dist;  // n = d / |d|, component by component (as d * (1 / |d|))
  const double delta = (ri + rj) - dist;
  SpherePairGeometry s;
  s.normal.x = d.x * inv, s.normal.y = d.y * inv, s.normal.z = d.z * inv;
  s.overlap_m = delta, s.arm_i_m = ri - 0.5 * delta, s.arm_j_m = rj - 0.5 * delta;
  return s;
}

}  // namespace talus
