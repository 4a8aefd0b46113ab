#pragma once
// The no-overlap tests of placing particles at build time (listed ones and random insertion):
// a hash grid of the spheres placed so far, mesh triangles binned by their bounding boxes, and
// the analytic walls. Private to scenario/ (build.cpp, insertion.cpp).
#include <array>
#include <cstdint>
#include <numbers>
#include <unordered_map>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/mesh.hpp"
#include "geometry/wall.hpp"
#include "particles/particles.hpp"

namespace talus {

inline double sphere_mass(double r, double rho) { return rho * 4.0 / 3.0 * std::numbers::pi * r * r * r; }

/// The first wall a sphere overlaps (and by how much, in `depth`), or nullptr.
const Wall* first_overlapping_wall(const std::vector<Wall>& walls, const Vec3& x, double r, double* depth);

/// Hash grid of placed spheres for the no-overlap test at insertion. Lookups only: the result
/// does not depend on the map's iteration order.
class PlacementGrid {
 public:
  explicit PlacementGrid(double cell) : cell_(cell) {}
  bool overlaps(const Particles& p, const Vec3& x, double r) const;
  void insert(const Vec3& x, std::uint32_t k);

 private:
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> map_;
};

/// Mesh triangles binned by their bounding boxes, for the placement checks.
class TriangleGrid {
 public:
  TriangleGrid(const MeshSet& m, double cell);
  /// Depth of the deepest overlap of a sphere with a mesh triangle, and which mesh; 0 if none.
  double overlap(const Vec3& x, double r, std::size_t* mesh) const;

 private:
  const MeshSet& m_;
  double cell_;
  std::unordered_map<std::uint64_t, std::vector<std::uint32_t>> map_;
  std::vector<std::uint32_t> big_;
};

}  // namespace talus
