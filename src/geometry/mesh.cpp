#include "geometry/mesh.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/error.hpp"

namespace talus {

std::vector<std::string> mesh_problems(const TriangleMesh& m) {
  std::vector<std::string> out;
  if (m.triangles.empty()) {
    out.push_back("it has no triangles");
    return out;
  }
  for (std::size_t k = 0; k < m.vertices.size(); ++k)
    if (!is_finite(m.vertices[k])) {
      out.push_back(fmt::format("vertex {} is not a finite number", k));
      return out;
    }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  std::size_t degenerate = 0, first_degenerate = 0;
  for (std::size_t t = 0; t < m.triangles.size(); ++t) {
    const auto& tri = m.triangles[t];
    for (auto v : tri)
      if (v >= m.vertices.size()) {
        out.push_back(fmt::format("triangle {} refers to vertex {}, which does not exist", t + 1, v));
        return out;
      }
    const Vec3 n = cross(m.vertices[tri[1]] - m.vertices[tri[0]], m.vertices[tri[2]] - m.vertices[tri[0]]);
    const double l = std::max({norm(m.vertices[tri[1]] - m.vertices[tri[0]]),
                               norm(m.vertices[tri[2]] - m.vertices[tri[0]]),
                               norm(m.vertices[tri[2]] - m.vertices[tri[1]])});
    if (!(norm(n) > 1e-12 * l * l) || l == 0.0) {
      if (degenerate++ == 0) first_degenerate = t + 1;
      continue;
    }
    for (int e = 0; e < 3; ++e) {
      std::uint32_t u = tri[e], v = tri[(e + 1) % 3];
      if (u > v) std::swap(u, v);
      ++edges[{u, v}];
    }
  }
  if (degenerate)
    out.push_back(fmt::format("{} triangle(s) have zero area (the first is triangle {})", degenerate,
                              first_degenerate));
  std::size_t shared3 = 0;
  for (const auto& [e, n] : edges) shared3 += n > 2;
  if (shared3)
    out.push_back(fmt::format("{} edge(s) are shared by more than two triangles (not a manifold "
                              "surface: duplicated or overlapping triangles?)", shared3));
  return out;
}

std::vector<std::uint8_t> flat_interior_triangles(const TriangleMesh& m) {
  const std::size_t nv = m.vertices.size(), nt = m.triangles.size();
  std::vector<Vec3> n(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = m.triangles[t];
    n[t] = normalized(cross(m.vertices[tri[1]] - m.vertices[tri[0]], m.vertices[tri[2]] - m.vertices[tri[0]]));
  }
  std::map<std::pair<std::uint32_t, std::uint32_t>, int> edges;
  for (const auto& tri : m.triangles)
    for (int e = 0; e < 3; ++e) ++edges[std::minmax(tri[e], tri[(e + 1) % 3])];
  // A vertex is flat while every triangle at it is coplanar with the first one seen and every
  // edge at it is shared by two triangles.
  std::vector<std::uint8_t> flat(nv, 1);
  std::vector<std::uint32_t> first(nv, std::numeric_limits<std::uint32_t>::max());
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = m.triangles[t];
    for (int e = 0; e < 3; ++e) {
      const std::uint32_t v = tri[e];
      if (first[v] == std::numeric_limits<std::uint32_t>::max()) first[v] = static_cast<std::uint32_t>(t);
      if (!(dot(n[t], n[first[v]]) >= 1.0 - 1e-12)) flat[v] = 0;
      if (edges[std::minmax(v, tri[(e + 1) % 3])] != 2 || edges[std::minmax(v, tri[(e + 2) % 3])] != 2) flat[v] = 0;
    }
  }
  std::vector<std::uint8_t> out(nt);
  for (std::size_t t = 0; t < nt; ++t) {
    const auto& tri = m.triangles[t];
    out[t] = flat[tri[0]] && flat[tri[1]] && flat[tri[2]];
  }
  return out;
}

void append_rectangle(TriangleMesh& m, const Vec3& o, const Vec3& e1, const Vec3& e2, double h) {
  // Counted in doubles first: a board of 1e9 m (or an edge length of 1e-300) is refused, not
  // converted to an int it does not fit or allocated.
  const double c1 = std::ceil(norm(e1) / h - 1e-9), c2 = std::ceil(norm(e2) / h - 1e-9);
  constexpr double kMaxTriangles = 4e6;
  if (!(std::max(c1, 1.0) * std::max(c2, 1.0) * 2.0 <= kMaxTriangles))
    throw InputError(fmt::format("error: a board of {:.4g} × {:.4g} m cut into triangles of edges up to {:.4g} m "
                                 "would be {:.3g} triangles (at most {:.0g}): check the flume's sizes (flume.*_m)",
                                 norm(e1), norm(e2), h, 2.0 * c1 * c2, kMaxTriangles));
  const int n1 = std::max(1, static_cast<int>(c1));
  const int n2 = std::max(1, static_cast<int>(c2));
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int j = 0; j <= n2; ++j)
    for (int i = 0; i <= n1; ++i)
      m.vertices.push_back(o + e1 * (static_cast<double>(i) / n1) + e2 * (static_cast<double>(j) / n2));
  auto id = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (n1 + 1) + i); };
  for (int j = 0; j < n2; ++j)
    for (int i = 0; i < n1; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

void append_quad(TriangleMesh& m, const Vec3& p00, const Vec3& p10, const Vec3& p11,
                 const Vec3& p01, double h) {
  const auto cells = [h](double a, double b) {
    return std::max(1, static_cast<int>(std::ceil(std::max(a, b) / h - 1e-9)));
  };
  const int n1 = cells(norm(p10 - p00), norm(p11 - p01));
  const int n2 = cells(norm(p01 - p00), norm(p11 - p10));
  const auto base = static_cast<std::uint32_t>(m.vertices.size());
  for (int j = 0; j <= n2; ++j)
    for (int i = 0; i <= n1; ++i) {
      const double s = static_cast<double>(i) / n1, t = static_cast<double>(j) / n2;
      m.vertices.push_back(p00 * ((1 - s) * (1 - t)) + p10 * (s * (1 - t)) + p11 * (s * t) +
                           p01 * ((1 - s) * t));
    }
  auto id = [&](int i, int j) { return base + static_cast<std::uint32_t>(j * (n1 + 1) + i); };
  for (int j = 0; j < n2; ++j)
    for (int i = 0; i < n1; ++i) {
      m.triangles.push_back({id(i, j), id(i + 1, j), id(i + 1, j + 1)});
      m.triangles.push_back({id(i, j), id(i + 1, j + 1), id(i, j + 1)});
    }
}

Vec3 rotate_about(const Vec3& v, const Vec3& k, double ang) {
  const double c = std::cos(ang), s = std::sin(ang);
  return v * c + cross(k, v) * s + k * (dot(k, v) * (1.0 - c));
}

double MeshMotion::angle_at(double t) const {
  if (time_s.empty()) return 0.0;
  if (t <= time_s.front()) return angle_rad.front();
  if (t >= time_s.back()) return angle_rad.back();
  const auto it = std::upper_bound(time_s.begin(), time_s.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - time_s.begin());
  const double f = (t - time_s[k - 1]) / (time_s[k] - time_s[k - 1]);
  return angle_rad[k - 1] + f * (angle_rad[k] - angle_rad[k - 1]);
}

double MeshMotion::angular_rate_at(double t) const {
  if (time_s.size() < 2 || t < time_s.front() || t >= time_s.back()) return 0.0;
  const auto it = std::upper_bound(time_s.begin(), time_s.end(), t);
  const std::size_t k = static_cast<std::size_t>(it - time_s.begin());
  return (angle_rad[k] - angle_rad[k - 1]) / (time_s[k] - time_s[k - 1]);
}

void MeshSet::init() {
  a.clear(), b.clear(), c.clear(), frame.clear(), flat_interior.clear(), mesh_of.clear(), first.clear();
  const std::size_t nm = meshes.size();
  velocity.assign(nm, {});
  omega.assign(nm, {});
  pivot.assign(nm, {});
  angle.assign(nm, 0.0);
  reach.assign(nm, 0.0);
  build_offset.assign(nm, {});
  build_angle.assign(nm, 0.0);
  for (std::size_t m = 0; m < nm; ++m) {
    first.push_back(static_cast<std::uint32_t>(a.size()));
    const MeshWall& w = meshes[m];
    const std::vector<std::uint8_t> flat = flat_interior_triangles(w.mesh);
    flat_interior.insert(flat_interior.end(), flat.begin(), flat.end());
    for (const auto& t : w.mesh.triangles) {
      a.push_back(w.mesh.vertices[t[0]]);
      b.push_back(w.mesh.vertices[t[1]]);
      c.push_back(w.mesh.vertices[t[2]]);
      frame.push_back(TriangleFrame::of(a.back(), b.back(), c.back()));
      mesh_of.push_back(static_cast<std::uint16_t>(m));
    }
    pivot[m] = w.motion.axis_point_m;
    if (w.motion.rotates())
      for (const Vec3& v : w.mesh.vertices) {
        const Vec3 r = v - w.motion.axis_point_m;
        reach[m] = std::max(reach[m], norm(r - w.motion.axis_direction * dot(r, w.motion.axis_direction)));
      }
  }
  first.push_back(static_cast<std::uint32_t>(a.size()));
  update(0.0);
}

bool MeshSet::update(double t) {
  bool moved = false;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    const MeshWall& w = meshes[m];
    if (!w.motion.moves()) continue;
    const MeshMotion& mo = w.motion;
    // Before t = 0 (a schedule held, t = −inf) a mesh rests where it starts.
    const bool started = t >= 0.0;
    const Vec3 shift = started ? mo.velocity_mps * t : Vec3{};
    const double ang = mo.angle_at(t);
    velocity[m] = started ? mo.velocity_mps : Vec3{};
    omega[m] = mo.axis_direction * mo.angular_rate_at(t);
    pivot[m] = mo.axis_point_m + shift;
    if (t != 0.0 && ang == angle[m] && norm2(velocity[m]) == 0.0) continue;  // at rest
    angle[m] = ang;
    moved = true;
    auto place = [&](const Vec3& v0) {
      return mo.axis_point_m + rotate_about(v0 - mo.axis_point_m, mo.axis_direction, ang) + shift;
    };
    std::uint32_t k = first[m];
    for (const auto& tri : w.mesh.triangles) {
      a[k] = place(w.mesh.vertices[tri[0]]);
      b[k] = place(w.mesh.vertices[tri[1]]);
      c[k] = place(w.mesh.vertices[tri[2]]);
      frame[k] = TriangleFrame::of(a[k], b[k], c[k]);
      ++k;
    }
  }
  return moved;
}

double MeshSet::max_displacement_since_build() const {
  double d = 0.0;
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    if (!meshes[m].motion.moves()) continue;
    // Chord <= arc: the rotation moves no vertex further than reach × |Δangle|.
    d = std::max(d, norm(pivot[m] - meshes[m].motion.axis_point_m - build_offset[m]) +
                        reach[m] * std::fabs(angle[m] - build_angle[m]));
  }
  return d;
}

void MeshSet::mark_build() {
  for (std::size_t m = 0; m < meshes.size(); ++m) {
    build_offset[m] = pivot[m] - meshes[m].motion.axis_point_m;
    build_angle[m] = angle[m];
  }
}

}  // namespace talus
