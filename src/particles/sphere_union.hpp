#pragma once
// Mass properties of a union of overlapping spheres (a clump): volume, centroid, inertia and
// principal axes, and the surface area. Overlaps are counted once, not summed.
//
// Volume and moments come from an adaptive octree over the bounding cube: a cell inside one
// sphere (all corners within it) is added exactly, a cell outside every sphere is dropped, the
// rest is split until `depth`; a remaining boundary cell is estimated from its 8 sub-cell
// centres. The bound is rigorous: the true union volume lies within `volume_bound_m3` of the
// estimate (the volume of the boundary cells), and typical errors are 100× smaller.
#include <vector>

#include "core/vec3.hpp"

namespace talus {

struct SphereShape {
  Vec3 centre_m;
  double radius_m = 0.0;
};

struct UnionProperties {
  double volume_m3 = 0.0;
  double volume_bound_m3 = 0.0;   ///< |true − estimate| <= this
  Vec3 centroid_m;
  /// Inertia per unit density about the centroid, ∫ (|r|² 1 − r rᵀ) dV, m^5 (row-major 3×3).
  double inertia_m5[3][3] = {};
  double inertia_bound_m5 = 0.0;  ///< bound on every entry's error
  Vec3 principal_m5;              ///< principal moments, ascending
  Vec3 axes[3];                   ///< principal axes (unit, right-handed), matching principal_m5
  double surface_m2 = 0.0;        ///< exposed area, from `surface_samples` points per sphere
};

UnionProperties union_properties(const std::vector<SphereShape>& spheres, int depth = 8,
                                 int surface_samples = 20000);

/// True when x lies inside at least one sphere.
bool inside_union(const std::vector<SphereShape>& spheres, const Vec3& x);

}  // namespace talus
