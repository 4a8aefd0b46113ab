#include "particles/clump_template.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <numbers>
#include <sstream>

#include "core/error.hpp"
#include "core/input_file.hpp"

namespace talus {

double ellipsoid_volume(const Vec3& e) { return 4.0 / 3.0 * std::numbers::pi * e.x * e.y * e.z; }

Vec3 ellipsoid_inertia_per_density(const Vec3& e) {
  const double v = ellipsoid_volume(e);
  Vec3 m{v * (e.y * e.y + e.z * e.z) / 5.0, v * (e.x * e.x + e.z * e.z) / 5.0,
         v * (e.x * e.x + e.y * e.y) / 5.0};
  // ascending, like UnionProperties::principal_m5
  double a[3] = {m.x, m.y, m.z};
  std::sort(a, a + 3);
  return {a[0], a[1], a[2]};
}

double ellipsoid_surface(const Vec3& e) {
  // Midpoint rule in θ and φ: the integrand is smooth and periodic in φ, so 800 × 1600 points
  // give ~1e-6 relative.
  const int nt = 800, np = 1600;
  const double a2 = e.x * e.x, b2 = e.y * e.y, c2 = e.z * e.z;
  double s = 0;
  for (int i = 0; i < nt; ++i) {
    const double th = std::numbers::pi * (i + 0.5) / nt;
    const double st = std::sin(th), ct = std::cos(th);
    for (int j = 0; j < np; ++j) {
      const double ph = 2.0 * std::numbers::pi * (j + 0.5) / np;
      const double cp = std::cos(ph), sp = std::sin(ph);
      s += st * std::sqrt(b2 * c2 * st * st * cp * cp + a2 * c2 * st * st * sp * sp + a2 * b2 * ct * ct);
    }
  }
  return s * (std::numbers::pi / nt) * (2.0 * std::numbers::pi / np);
}

double distance_to_ellipsoid_surface(const Vec3& e, const Vec3& p) {
  // Closest point x_i = e_i² y_i / (t + e_i²), t the root of Σ (e_i y_i / (t + e_i²))² = 1 in
  // (−e_min², 0] for an interior point (Eberly's formulation), found by bisection. Solved
  // for u = t + e_min² so that a root near −e_min² keeps its precision.
  int amin = 0;
  for (int a = 1; a < 3; ++a)
    if (e[a] < e[amin]) amin = a;
  const double emin = e[amin];
  Vec3 y;
  for (int a = 0; a < 3; ++a) y[a] = std::max(std::fabs(p[a]), 1e-300);
  auto den = [&](int a, double u) { return a == amin ? u : u + (e[a] * e[a] - emin * emin); };
  auto F = [&](double u) {
    double s = 0;
    for (int a = 0; a < 3; ++a) {
      const double q = e[a] * y[a] / den(a, u);
      s += q * q;
    }
    return s - 1.0;
  };
  double lo = emin * y[amin], hi = emin * emin;
  if (F(hi) > 0) return 0.0;  // outside or on the surface
  for (int it = 0; it < 2000; ++it) {
    const double mid = 0.5 * (lo + hi);
    if (mid <= lo || mid >= hi) break;
    (F(mid) > 0 ? lo : hi) = mid;
  }
  const double u = 0.5 * (lo + hi);
  Vec3 x;
  for (int a = 0; a < 3; ++a) x[a] = e[a] * e[a] * y[a] / den(a, u);
  return norm(x - y);
}

namespace {

bool inside_ellipsoid(const Vec3& e, const Vec3& p) {
  const double q = p.x * p.x / (e.x * e.x) + p.y * p.y / (e.y * e.y) + p.z * p.z / (e.z * e.z);
  return q <= 1.0;
}

/// The rounded box (half extents h, rounding ρ): within ρ of the inner box.
bool inside_rounded_box(const Vec3& h, double rho, const Vec3& p) {
  double d2 = 0;
  for (int a = 0; a < 3; ++a) {
    const double d = std::fabs(p[a]) - (h[a] - rho);
    if (d > 0) d2 += d * d;
  }
  return d2 <= rho * rho;
}

/// Intersection over union of the clump and a solid (inside(p), within the box ±e) on an n³
/// grid over both.
template <class Inside>
double grid_iou(const std::vector<SphereShape>& s, const Vec3& e, int n, Inside&& inside) {
  Vec3 lo = -e, hi = e;
  for (const SphereShape& q : s) {
    const Vec3 r{q.radius_m, q.radius_m, q.radius_m};
    lo = cmin(lo, q.centre_m - r);
    hi = cmax(hi, q.centre_m + r);
  }
  const Vec3 step = (hi - lo) * (1.0 / n);
  long both = 0, either = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 p = lo + Vec3{(i + 0.5) * step.x, (j + 0.5) * step.y, (k + 0.5) * step.z};
        const bool a = inside(p), b = inside_union(s, p);
        both += a && b;
        either += a || b;
      }
  return either ? static_cast<double>(both) / static_cast<double>(either) : 0.0;
}

double grid_iou(const std::vector<SphereShape>& s, const Vec3& e, int n) {
  return grid_iou(s, e, n, [&](const Vec3& p) { return inside_ellipsoid(e, p); });
}

}  // namespace

ClumpTemplate make_clump_template(std::string name, std::vector<SphereShape> spheres,
                                  std::optional<Vec3> ellipsoid) {
  ClumpTemplate t;
  t.name = std::move(name);
  const UnionProperties u = union_properties(spheres);
  for (SphereShape& s : spheres) {
    const Vec3 r = s.centre_m - u.centroid_m;
    s.centre_m = {dot(u.axes[0], r), dot(u.axes[1], r), dot(u.axes[2], r)};
  }
  t.spheres = std::move(spheres);
  t.volume_m3 = u.volume_m3;
  t.volume_bound_m3 = u.volume_bound_m3;
  t.inertia_per_density_m5 = u.principal_m5;
  t.inertia_bound_m5 = u.inertia_bound_m5;
  t.surface_m2 = u.surface_m2;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const SphereShape& s : t.spheres) {
    const Vec3 r{s.radius_m, s.radius_m, s.radius_m};
    lo = cmin(lo, s.centre_m - r);
    hi = cmax(hi, s.centre_m + r);
  }
  t.extent_m = hi - lo;
  t.ellipsoid_semi_axes_m = ellipsoid.value_or(t.extent_m * 0.5);
  return t;
}

ClumpTemplate generate_ellipsoid_clump(const std::string& name, const Vec3& e, int count) {
  // Candidate centres on the ellipsoid's medial surface, the focal ellipse in the plane of the
  // two longer axes: a sphere centred there touching the surface is a maximal inscribed sphere.
  // Greedy cover: each step adds the candidate covering the most not yet covered interior.
  const double fa = (e.x * e.x - e.z * e.z) / e.x, fb = (e.y * e.y - e.z * e.z) / e.y;
  std::vector<Vec3> cand;
  std::vector<double> cand_r;
  const int m = 41;
  for (int i = 0; i < m; ++i)
    for (int j = 0; j < m; ++j) {
      const Vec3 p{fa * (2.0 * i / (m - 1) - 1.0), fb * (2.0 * j / (m - 1) - 1.0), 0.0};
      if (p.x * p.x / (fa * fa) + (fb > 0 ? p.y * p.y / (fb * fb) : 0.0) > 1.0 + 1e-12) continue;
      cand.push_back(p);
      cand_r.push_back(distance_to_ellipsoid_surface(e, p));
    }
  const int g = 30;
  std::vector<Vec3> pts;
  for (int i = 0; i < g; ++i)
    for (int j = 0; j < g; ++j)
      for (int k = 0; k < g; ++k) {
        const Vec3 p{e.x * (2.0 * (i + 0.5) / g - 1.0), e.y * (2.0 * (j + 0.5) / g - 1.0),
                     e.z * (2.0 * (k + 0.5) / g - 1.0)};
        if (inside_ellipsoid(e, p)) pts.push_back(p);
      }
  std::vector<char> covered(pts.size(), 0);
  std::vector<Vec3> c;
  std::vector<double> r0;
  for (int k = 0; k < count; ++k) {
    std::size_t best = 0;
    long best_gain = -1;
    for (std::size_t q = 0; q < cand.size(); ++q) {
      long gain = 0;
      const double r2 = cand_r[q] * cand_r[q];
      for (std::size_t s = 0; s < pts.size(); ++s)
        gain += !covered[s] && norm2(pts[s] - cand[q]) <= r2;
      if (gain > best_gain) best_gain = gain, best = q;
    }
    c.push_back(cand[best]);
    r0.push_back(cand_r[best]);
    const double r2 = cand_r[best] * cand_r[best];
    for (std::size_t s = 0; s < pts.size(); ++s)
      if (norm2(pts[s] - cand[best]) <= r2) covered[s] = 1;
  }
  auto spheres_for = [&](double f) {
    std::vector<SphereShape> s(count);
    for (int k = 0; k < count; ++k) s[k] = {c[k], f * r0[k]};
    return s;
  };
  // Golden-section search of the common radius factor for the best IoU.
  double a = 0.95, b = 1.5;
  const double phi = 0.5 * (std::sqrt(5.0) - 1.0);
  double x1 = b - phi * (b - a), x2 = a + phi * (b - a);
  double f1 = grid_iou(spheres_for(x1), e, 40), f2 = grid_iou(spheres_for(x2), e, 40);
  for (int it = 0; it < 25; ++it) {
    if (f1 >= f2) {
      b = x2, x2 = x1, f2 = f1;
      x1 = b - phi * (b - a);
      f1 = grid_iou(spheres_for(x1), e, 40);
    } else {
      a = x1, x1 = x2, f1 = f2;
      x2 = a + phi * (b - a);
      f2 = grid_iou(spheres_for(x2), e, 40);
    }
  }
  return make_clump_template(name, spheres_for(0.5 * (a + b)), e);
}

double rounded_box_volume(const Vec3& h, double rho) {
  const Vec3 l = (h - Vec3{rho, rho, rho}) * 2.0;  // the inner box's edges
  return l.x * l.y * l.z + 2.0 * rho * (l.x * l.y + l.y * l.z + l.x * l.z) +
         std::numbers::pi * rho * rho * (l.x + l.y + l.z) + 4.0 / 3.0 * std::numbers::pi * rho * rho * rho;
}

double rounded_box_surface(const Vec3& h, double rho) {
  const Vec3 l = (h - Vec3{rho, rho, rho}) * 2.0;
  return 2.0 * (l.x * l.y + l.y * l.z + l.x * l.z) + 2.0 * std::numbers::pi * rho * (l.x + l.y + l.z) +
         4.0 * std::numbers::pi * rho * rho;
}

Vec3 rounded_box_inertia_per_density(const Vec3& h, double rho) {
  // Midpoint rule over the octant [0, h] (the solid is symmetric in each axis), 200³ cells:
  // the rounded edges and corners converge as the cell size, to ~1e-4 relative.
  const int n = 200;
  double s2[3] = {0, 0, 0};  // ∫ x_a² dV over the octant
  const Vec3 step = h * (1.0 / n);
  const double dv = step.x * step.y * step.z;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j)
      for (int k = 0; k < n; ++k) {
        const Vec3 p{(i + 0.5) * step.x, (j + 0.5) * step.y, (k + 0.5) * step.z};
        if (!inside_rounded_box(h, rho, p)) continue;
        for (int a = 0; a < 3; ++a) s2[a] += p[a] * p[a] * dv;
      }
  double m[3] = {8.0 * (s2[1] + s2[2]), 8.0 * (s2[0] + s2[2]), 8.0 * (s2[0] + s2[1])};
  std::sort(m, m + 3);
  return {m[0], m[1], m[2]};
}

ClumpTemplate generate_rounded_box_clump(const std::string& name, const Vec3& h, double edge_radius_ratio, int count) {
  // The core: spheres as thick as the shortest axis along the longest (x), filling the middle
  // that the surface grid leaves hollow; each touches the two largest faces at one point, in
  // their plane, and lies within the rounded box.
  const double rc = std::min({h.x, h.y, h.z});
  const double rho = edge_radius_ratio * rc;
  const double core_len = 2.0 * (h.x - rc);
  const int n_core = core_len > 0 ? 1 + static_cast<int>(std::ceil(core_len / rc)) : 1;
  std::vector<SphereShape> spheres;
  const bool with_core = rho < rc && n_core + 8 <= count;  // full rounding needs no core
  if (with_core)
    for (int k = 0; k < n_core; ++k)
      spheres.push_back({{n_core == 1 ? 0.0 : -0.5 * core_len + core_len * k / (n_core - 1), 0.0, 0.0}, rc});
  // The surface grid: per axis n_a = 1 + round(L_a / s) spheres of radius ρ over the inner box's
  // edge L_a (at least 2 where L_a > 0, to reach both faces), for the largest grid within what
  // is left of `count`, the spacing scanned from the longest inner edge down.
  const Vec3 inner = (h - Vec3{rho, rho, rho}) * 2.0;
  const double longest = std::max({inner.x, inner.y, inner.z});
  const int budget = count - static_cast<int>(spheres.size());
  auto grid_for = [&](double sp, int* n) {
    for (int a = 0; a < 3; ++a)
      n[a] = inner[a] > 1e-12 * longest ? std::max(2, 1 + static_cast<int>(std::lround(inner[a] / sp))) : 1;
    return n[0] * n[1] * n[2];
  };
  int best[3];
  grid_for(longest > 0 ? 2.0 * longest : 1.0, best);  // the coarsest: the inner box's corners
  for (int q = 0; q <= 4000 && longest > 0; ++q) {
    int n[3];
    const int total = grid_for(longest / (1.0 + q * 0.01), n);
    if (total > budget) break;
    if (total > best[0] * best[1] * best[2]) std::copy(n, n + 3, best);
  }
  auto coord = [&](int a, int k) { return best[a] == 1 ? 0.0 : -0.5 * inner[a] + inner[a] * k / (best[a] - 1); };
  for (int i = 0; i < best[0]; ++i)
    for (int j = 0; j < best[1]; ++j)
      for (int k = 0; k < best[2]; ++k) spheres.push_back({{coord(0, i), coord(1, j), coord(2, k)}, rho});
  ClumpTemplate t = make_clump_template(name, std::move(spheres), h);
  t.box_rounding_m = rho;
  return t;
}

std::vector<SphereShape> read_multisphere_file(const std::string& path, const std::string& cited) {
  static constexpr InputFileKind kMultisphere{"a multisphere template file", 16 * kMiB, "a template is a few spheres, one line each"};
  const std::string text = read_input_file(path, kMultisphere, cited);
  TextStream in(text);
  return parse_multisphere(in, path);
}

std::vector<SphereShape> parse_multisphere(std::istream& in, const std::string& path) {
  std::vector<SphereShape> out;
  std::string line;
  int ln = 0;
  while (std::getline(in, line)) {
    ++ln;
    if (const auto h = line.find('#'); h != std::string::npos) line.resize(h);
    std::istringstream ss(line);
    double v[4];
    int got = 0;
    while (got < 4 && ss >> v[got]) ++got;
    if (got == 0 && ss.eof()) continue;  // blank or comment
    std::string rest;
    if (got != 4 || (ss >> rest))
      throw InputError(fmt::format(
          "error: {}:{}: expected four numbers \"x y z r\" (LIGGGHTS multisphere format), got \"{}\"",
          path, ln, line));
    if (!(v[3] > 0) || !std::isfinite(v[0] + v[1] + v[2] + v[3]))
      throw InputError(fmt::format("error: {}:{}: sphere radius must be a finite number > 0, got {}",
                                   path, ln, v[3]));
    out.push_back({{v[0], v[1], v[2]}, v[3]});
    if (out.size() > kMaxMultisphereSpheres)
      throw InputError(fmt::format("error: {}:{}: more than {} spheres in one template", path, ln, kMaxMultisphereSpheres));
  }
  if (out.empty())
    throw InputError(fmt::format("error: {}: the multisphere template file has no spheres", path));
  return out;
}

ShapeReport compare_to_ellipsoid(const ClumpTemplate& t) {
  const Vec3& e = t.ellipsoid_semi_axes_m;
  ShapeReport r;
  r.volume_ratio = t.volume_m3 / ellipsoid_volume(e);
  r.surface_ratio = t.surface_m2 / ellipsoid_surface(e);
  const Vec3 ie = ellipsoid_inertia_per_density(e);
  for (int a = 0; a < 3; ++a) {
    r.inertia_ratio[a] = t.inertia_per_density_m5[a] / ie[a];
    r.extent_ratio[a] = t.extent_m[a] / (2.0 * e[a]);
  }
  r.overlap_iou = grid_iou(t.spheres, e, 64);
  return r;
}

ShapeReport compare_to_reference(const ClumpTemplate& t) {
  if (t.box_rounding_m <= 0.0) return compare_to_ellipsoid(t);
  const Vec3& h = t.ellipsoid_semi_axes_m;
  const double rho = t.box_rounding_m;
  ShapeReport r;
  r.volume_ratio = t.volume_m3 / rounded_box_volume(h, rho);
  r.surface_ratio = t.surface_m2 / rounded_box_surface(h, rho);
  const Vec3 ib = rounded_box_inertia_per_density(h, rho);
  for (int a = 0; a < 3; ++a) {
    r.inertia_ratio[a] = t.inertia_per_density_m5[a] / ib[a];
    r.extent_ratio[a] = t.extent_m[a] / (2.0 * h[a]);
  }
  r.overlap_iou = grid_iou(t.spheres, h, 64, [&](const Vec3& p) { return inside_rounded_box(h, rho, p); });
  return r;
}

const char* reference_name(const ClumpTemplate& t) { return t.box_rounding_m > 0.0 ? "rounded box" : "ellipsoid"; }

double clump_mass_kg(const ClumpTemplate& t, double scale, double rho, MassRule rule) {
  const double v = rule == MassRule::Ellipsoid ? ellipsoid_volume(t.ellipsoid_semi_axes_m) : t.volume_m3;
  return rho * v * scale * scale * scale;
}

std::uint32_t add_clump(const ClumpTemplate& t, const ClumpPlacement& c, Particles& p, Bodies& b) {
  const double s = c.scale;
  // Union inertia per unit density × the density that gives this mass.
  const double rho_eff = c.mass_kg / (t.volume_m3 * s * s * s);
  const double s5 = s * s * s * s * s;
  BodyInit bi{c.position_m, c.velocity_mps, c.angular_velocity_radps, c.orientation, c.mass_kg,
              t.inertia_per_density_m5 * (rho_eff * s5), c.shape};
  const std::uint32_t index = static_cast<std::uint32_t>(b.size());
  const std::uint32_t tag = b.add(bi);
  const Mat3 R = rotation_matrix(b.q.back());
  for (const SphereShape& sp : t.spheres) {
    p.add_clump_sphere(sp.radius_m * s, c.material, index, sp.centre_m * s, c.mass_kg);
    p.x.back() = c.position_m + R * (sp.centre_m * s);
    p.x_build.back() = p.x.back();
  }
  return tag;
}

}  // namespace talus
