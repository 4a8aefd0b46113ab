#include "scenario/placement.hpp"

#include <cmath>

#include "geometry/triangle.hpp"

namespace talus {
namespace {

// The cell of x in a grid of `cell`, clamped to ±1e15 (NaN to the low end) before the
// conversion, which is undefined beyond int64: a position of 1e300 or inf from an extreme
// region lands in an edge cell, not in undefined behaviour.
std::array<std::int64_t, 3> cell_coords(const Vec3& x, double cell) {
  auto c = [&](double v) {
    const double q = std::floor(v / cell);
    return static_cast<std::int64_t>(q < 1e15 ? (q > -1e15 ? q : -1e15) : 1e15);
  };
  return {c(x.x), c(x.y), c(x.z)};
}

std::uint64_t cell_key(std::int64_t a, std::int64_t b, std::int64_t c) {
  return (static_cast<std::uint64_t>(a & 0x1fffff) << 42) | (static_cast<std::uint64_t>(b & 0x1fffff) << 21) |
         static_cast<std::uint64_t>(c & 0x1fffff);
}

}  // namespace

const Wall* first_overlapping_wall(const std::vector<Wall>& walls, const Vec3& x, double r,
                                   double* depth) {
  for (const Wall& w : walls) {
    const double d = closest_point(w, x).distance;
    if (d < r) {
      *depth = r - d;
      return &w;
    }
  }
  return nullptr;
}

bool PlacementGrid::overlaps(const Particles& p, const Vec3& x, double r) const {
  const auto c = cell_coords(x, cell_);
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx) {
        auto it = map_.find(cell_key(c[0] + dx, c[1] + dy, c[2] + dz));
        if (it == map_.end()) continue;
        for (std::uint32_t k : it->second) {
          const double s = r + p.radius[k];
          if (norm2(p.x[k] - x) < s * s) return true;
        }
      }
  return false;
}

void PlacementGrid::insert(const Vec3& x, std::uint32_t k) {
  const auto c = cell_coords(x, cell_);
  map_[cell_key(c[0], c[1], c[2])].push_back(k);
}

TriangleGrid::TriangleGrid(const MeshSet& m, double cell) : m_(m), cell_(cell) {
  for (std::uint32_t t = 0; t < m.size(); ++t) {
    const Vec3 lo = cmin(cmin(m.a[t], m.b[t]), m.c[t]), hi = cmax(cmax(m.a[t], m.b[t]), m.c[t]);
    const auto l = cell_coords(lo, cell_), h = cell_coords(hi, cell_);
    if (static_cast<double>(h[0] - l[0] + 1) * static_cast<double>(h[1] - l[1] + 1) *
            static_cast<double>(h[2] - l[2] + 1) > 1e6) {
      big_.push_back(t);  // huge triangles are tested always
      continue;
    }
    for (auto z = l[2]; z <= h[2]; ++z)
      for (auto y = l[1]; y <= h[1]; ++y)
        for (auto x = l[0]; x <= h[0]; ++x) map_[cell_key(x, y, z)].push_back(t);
  }
}

double TriangleGrid::overlap(const Vec3& x, double r, std::size_t* mesh) const {
  double worst = 0;
  auto test = [&](std::uint32_t t) {
    const double d = norm(x - closest_point_triangle(x, m_.a[t], m_.b[t], m_.c[t]).point);
    if (d < r && r - d > worst) {
      worst = r - d;
      *mesh = m_.mesh_of[t];
    }
  };
  for (std::uint32_t t : big_) test(t);
  const auto l = cell_coords(x - Vec3{r, r, r}, cell_), h = cell_coords(x + Vec3{r, r, r}, cell_);
  // A sphere far larger than the cells (or a position beyond them): every triangle, once,
  // rather than a walk over more cells than there are triangles.
  const double span = static_cast<double>(h[0] - l[0] + 1) * static_cast<double>(h[1] - l[1] + 1) *
                      static_cast<double>(h[2] - l[2] + 1);
  if (!(span <= static_cast<double>(map_.size()) + 64.0)) {
    for (std::uint32_t t = 0; t < m_.size(); ++t) test(t);
    return worst;
  }
  for (auto z = l[2]; z <= h[2]; ++z)
    for (auto y = l[1]; y <= h[1]; ++y)
      for (auto xx = l[0]; xx <= h[0]; ++xx) {
        auto it = map_.find(cell_key(xx, y, z));
        if (it == map_.end()) continue;
        for (std::uint32_t t : it->second) test(t);
      }
  return worst;
}

}  // namespace talus
