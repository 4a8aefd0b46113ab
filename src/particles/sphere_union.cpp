#include "particles/sphere_union.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>

namespace talus {
namespace {

struct Moments {
  double v = 0, bound = 0;
  Vec3 s;            // ∫ x dV
  double m[3][3]{};  // ∫ x xᵀ dV
  void add_box(const Vec3& lo, double h) {
    const double vol = h * h * h;
    const Vec3 c = lo + Vec3{0.5 * h, 0.5 * h, 0.5 * h};
    v += vol;
    s += c * vol;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) m[i][j] += vol * (c[i] * c[j] + (i == j ? h * h / 12.0 : 0.0));
  }
};

class Octree {
 public:
  Octree(const std::vector<SphereShape>& s, int depth) : s_(s), depth_(depth) {}
  Moments run(const Vec3& lo, double h) {
    std::vector<std::uint16_t> all(s_.size());
    for (std::size_t k = 0; k < all.size(); ++k) all[k] = static_cast<std::uint16_t>(k);
    visit(lo, h, 0, all);
    return m_;
  }

 private:
  void visit(const Vec3& lo, double h, int level, const std::vector<std::uint16_t>& cand) {
    std::vector<std::uint16_t> here;
    here.reserve(cand.size());
    for (std::uint16_t k : cand) {
      const SphereShape& sp = s_[k];
      double near2 = 0, far2 = 0;
      for (int a = 0; a < 3; ++a) {
        const double c = sp.centre_m[a], l = lo[a], u = lo[a] + h;
        const double dn = c < l ? l - c : (c > u ? c - u : 0.0);
        const double df = std::max(std::fabs(c - l), std::fabs(c - u));
        near2 += dn * dn;
        far2 += df * df;
      }
      const double r2 = sp.radius_m * sp.radius_m;
      if (far2 <= r2) {  // the whole cell is inside this sphere
        m_.add_box(lo, h);
        return;
      }
      if (near2 < r2) here.push_back(k);
    }
    if (here.empty()) return;
    const double hh = 0.5 * h;
    if (level == depth_) {
      // Boundary cell: estimate from its eight sub-cell centres; the error is at most the cell.
      m_.bound += h * h * h;
      for (int c = 0; c < 8; ++c) {
        const Vec3 sub = lo + Vec3{(c & 1) * hh, ((c >> 1) & 1) * hh, ((c >> 2) & 1) * hh};
        const Vec3 mid = sub + Vec3{0.5 * hh, 0.5 * hh, 0.5 * hh};
        for (std::uint16_t k : here)
          if (norm2(mid - s_[k].centre_m) <= s_[k].radius_m * s_[k].radius_m) {
            m_.add_box(sub, hh);
            break;
          }
      }
      return;
    }
    for (int c = 0; c < 8; ++c)
      visit(lo + Vec3{(c & 1) * hh, ((c >> 1) & 1) * hh, ((c >> 2) & 1) * hh}, hh, level + 1, here);
  }
  const std::vector<SphereShape>& s_;
  int depth_;
  Moments m_;
};

}  // namespace

bool inside_union(const std::vector<SphereShape>& spheres, const Vec3& x) {
  for (const SphereShape& s : spheres)
    if (norm2(x - s.centre_m) <= s.radius_m * s.radius_m) return true;
  return false;
}

UnionProperties union_properties(const std::vector<SphereShape>& spheres, int depth,
                                 int surface_samples) {
  UnionProperties u;
  if (spheres.empty()) return u;
  Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
  for (const SphereShape& s : spheres) {
    const Vec3 r{s.radius_m, s.radius_m, s.radius_m};
    lo = cmin(lo, s.centre_m - r);
    hi = cmax(hi, s.centre_m + r);
  }
  const Vec3 ext = hi - lo;
  const double h = std::max({ext.x, ext.y, ext.z}) * (1.0 + 1e-9);
  // A cube centred on the bounding box: symmetric shapes get symmetric cells.
  const Vec3 cube_lo = (lo + hi) * 0.5 - Vec3{0.5 * h, 0.5 * h, 0.5 * h};
  const Moments m = Octree(spheres, depth).run(cube_lo, h);

  u.volume_m3 = m.v;
  u.volume_bound_m3 = m.bound;
  u.centroid_m = m.s * (1.0 / m.v);
  const Vec3& c = u.centroid_m;
  double cov[3][3];  // ∫ r rᵀ dV about the centroid
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) cov[i][j] = m.m[i][j] - m.v * c[i] * c[j];
  const double tr = cov[0][0] + cov[1][1] + cov[2][2];
  Eigen::Matrix3d inertia;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) {
      u.inertia_m5[i][j] = (i == j ? tr : 0.0) - cov[i][j];
      inertia(i, j) = u.inertia_m5[i][j];
    }
  // The boundary cells lie within the union's reach from the centroid.
  double reach2 = 0;
  for (const SphereShape& s : spheres) {
    const double d = norm(s.centre_m - c) + s.radius_m;
    reach2 = std::max(reach2, d * d);
  }
  u.inertia_bound_m5 = 2.0 * m.bound * reach2;

  Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(inertia);
  const Eigen::Vector3d ev = eig.eigenvalues();
  Eigen::Matrix3d vec = eig.eigenvectors();
  if (vec.determinant() < 0) vec.col(2) = -vec.col(2);
  for (int k = 0; k < 3; ++k) {
    u.principal_m5[k] = ev(k);
    u.axes[k] = {vec(0, k), vec(1, k), vec(2, k)};
  }

  // Exposed area: Fibonacci points on each sphere, kept when no other sphere covers them.
  const double golden = std::numbers::pi * (3.0 - std::sqrt(5.0));
  for (std::size_t k = 0; k < spheres.size(); ++k) {
    const SphereShape& s = spheres[k];
    int exposed = 0;
    for (int q = 0; q < surface_samples; ++q) {
      const double z = 1.0 - (2.0 * q + 1.0) / surface_samples;
      const double rho = std::sqrt(1.0 - z * z), phi = golden * q;
      const Vec3 p = s.centre_m + Vec3{rho * std::cos(phi), rho * std::sin(phi), z} * s.radius_m;
      bool covered = false;
      for (std::size_t j = 0; j < spheres.size() && !covered; ++j)
        covered = j != k && norm2(p - spheres[j].centre_m) < spheres[j].radius_m * spheres[j].radius_m;
      exposed += covered ? 0 : 1;
    }
    u.surface_m2 += 4.0 * std::numbers::pi * s.radius_m * s.radius_m * exposed / surface_samples;
  }
  return u;
}

}  // namespace talus
