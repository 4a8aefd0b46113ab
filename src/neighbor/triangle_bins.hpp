#pragma once
// Mesh triangles binned in a uniform grid: each triangle goes into every cell its bounding box,
// grown by the interaction reach, overlaps, so the triangles a sphere centre can touch are
// those of the one cell it lies in. Static meshes are binned once per run (their grid does not
// follow the particles); moving meshes at every neighbour build.
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "geometry/mesh.hpp"

namespace talus {

class TriangleBins {
 public:
  /// Bins `tris` (indices into `m`) on a grid of cells of about `cell` over their grown boxes.
  void build(const MeshSet& m, const std::vector<std::uint32_t>& tris, double cell, double reach) {
    start_.clear();
    list_.clear();
    reach_ = reach;
    built_ = true;
    if (tris.empty()) return;
    Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
    for (std::uint32_t t : tris) {
      lo = cmin(lo, cmin(cmin(m.a[t], m.b[t]), m.c[t]));
      hi = cmax(hi, cmax(cmax(m.a[t], m.b[t]), m.c[t]));
    }
    const Vec3 g{reach, reach, reach};
    lo_ = lo - g;
    const Vec3 ext = hi + g - lo_;
    // A huge terrain with small particles: coarser cells rather than a grid that fills memory.
    // Counted in double: a hostile scene's cells overflow int64 (found by fuzz_scenario_build).
    for (;;) {
      double cells = 1.0;
      for (int a = 0; a < 3; ++a) cells *= std::floor(ext[a] / cell) + 1.0;
      if (cells <= static_cast<double>(std::int64_t{1} << 23)) break;
      cell *= 1.5;
      if (!std::isfinite(cell)) {  // a scene beyond double's range: one cell holds it all
        cell = std::numeric_limits<double>::max();
        break;
      }
    }
    for (int a = 0; a < 3; ++a) {
      const double n = std::floor(ext[a] / cell) + 1.0;
      dims_[a] = n >= 1.0 && n <= static_cast<double>(std::int64_t{1} << 23) ? static_cast<std::int64_t>(n) : 1;
    }
    inv_cell_ = 1.0 / cell;
    const std::size_t ncell = static_cast<std::size_t>(dims_[0] * dims_[1] * dims_[2]);
    start_.assign(ncell + 1, 0);
    auto span = [&](std::uint32_t t, auto&& f) {
      const Vec3 tlo = cmin(cmin(m.a[t], m.b[t]), m.c[t]) - g - lo_;
      const Vec3 thi = cmax(cmax(m.a[t], m.b[t]), m.c[t]) + g - lo_;
      std::int64_t l[3], h[3];
      // The cell of a coordinate, clamped to the grid before the conversion (NaN to the first).
      auto cell_of = [&](double u, int a) {
        const auto last = static_cast<double>(dims_[a] - 1);
        return u > 0.0 ? (u < last ? static_cast<std::int64_t>(u) : dims_[a] - 1) : std::int64_t{0};
      };
      for (int a = 0; a < 3; ++a) {
        l[a] = cell_of(tlo[a] * inv_cell_, a);
        h[a] = cell_of(thi[a] * inv_cell_, a);
      }
      for (std::int64_t z = l[2]; z <= h[2]; ++z)
        for (std::int64_t y = l[1]; y <= h[1]; ++y)
          for (std::int64_t x = l[0]; x <= h[0]; ++x) f(static_cast<std::size_t>((z * dims_[1] + y) * dims_[0] + x));
    };
    for (std::uint32_t t : tris) span(t, [&](std::size_t c) { ++start_[c + 1]; });
    for (std::size_t c = 0; c < ncell; ++c) start_[c + 1] += start_[c];
    list_.resize(start_[ncell]);
    std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
    for (std::uint32_t t : tris) span(t, [&](std::size_t c) { list_[fill[c]++] = t; });
  }
  bool built() const { return built_; }
  double reach() const { return reach_; }
  /// Calls f(t) for the triangles of the cell containing x.
  template <class F>
  void for_cell(const Vec3& x, F&& f) const {
    if (list_.empty()) return;
    std::int64_t i[3];
    for (int a = 0; a < 3; ++a) {
      const double u = (x[a] - lo_[a]) * inv_cell_;
      if (!(u >= 0.0) || u >= static_cast<double>(dims_[a])) return;  // outside: nothing in reach
      i[a] = static_cast<std::int64_t>(u);
    }
    const std::size_t c = static_cast<std::size_t>((i[2] * dims_[1] + i[1]) * dims_[0] + i[0]);
    for (std::uint32_t q = start_[c]; q < start_[c + 1]; ++q) f(list_[q]);
  }
  std::size_t memory_bytes() const { return (start_.capacity() + list_.capacity()) * sizeof(std::uint32_t); }

 private:
  Vec3 lo_;
  double inv_cell_ = 1.0, reach_ = 0.0;
  std::array<std::int64_t, 3> dims_{};
  std::vector<std::uint32_t> start_, list_;
  bool built_ = false;
};

}  // namespace talus
