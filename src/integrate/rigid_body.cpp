#include "integrate/rigid_body.hpp"

#include <bit>
#include <cstdint>

#include "core/simd.hpp"

namespace talus {

namespace {

constexpr int kLanes = 16;

// m ? a : b on the bits: both sides are computed, so GCC neither sinks either into a branch
// nor has to if-convert floating-point work (which it will not do under trapping math).
[[gnu::always_inline]] inline double pick(bool m, double a, double b) {
  const std::uint64_t mask = std::uint64_t{0} - static_cast<std::uint64_t>(m);
  return std::bit_cast<double>((std::bit_cast<std::uint64_t>(a) & mask) | (std::bit_cast<std::uint64_t>(b) & ~mask));
}

// rotate_about_axis for one lane of a block: the same operations in the same order, its
// branches as bit selects (both Taylor series computed, the angle zero kept as no rotation); an
// angle that would need the library's sin and cos sets `big`, and that lane is redone by the
// scalar function.
// kShortOnly: every angle of the block is known to take the short series (rotate_free_many),
// so the long one and the choice are left out; the result is what the choice would give.
template <bool kShortOnly, int K>
[[gnu::always_inline]] inline void rotate_lane(double h, double& qw, double& qx, double& qy, double& qz,
                                               double (&pi)[3], const double (&ii)[3], std::uint64_t& big) {
  const double phi = h * pi[K] * ii[K];
  const double x = 0.5 * phi;
  const double p2 = x * x;
  double sh, ch;
  if constexpr (kShortOnly) {
    detail::sin_cos_short(x, p2, sh, ch);
  } else {
    double s1, c1, s2, c2;
    detail::sin_cos_short(x, p2, s1, c1);
    detail::sin_cos_long(x, p2, s2, c2);
    const bool short_series = p2 < 1e-6;  // detail::sin_cos's choice, without its branches
    big = big | static_cast<std::uint64_t>(!(short_series | (std::fabs(x) < 1e-2)));
    sh = pick(short_series, s1, s2), ch = pick(short_series, c1, c2);
  }
  double nw = qw, nx = qx, ny = qy, nz = qz, np[3] = {pi[0], pi[1], pi[2]};
  detail::turn_about_axis<K>(sh, ch, nw, nx, ny, nz, np);
  const bool turn = phi != 0.0;  // a zero angle is no rotation (the scalar path returns)
  qw = pick(turn, nw, qw), qx = pick(turn, nx, qx), qy = pick(turn, ny, qy), qz = pick(turn, nz, qz);
  for (int k = 0; k < 3; ++k) pi[k] = pick(turn, np[k], pi[k]);
}

// A block of bodies in structure-of-arrays form (a struct, as ContactBlock: GCC 12 did not
// vectorise the AVX-512 clone when the arrays came as separate reference parameters).
struct RotationLanes {
  double qw[kLanes], qx[kLanes], qy[kLanes], qz[kLanes], p0[kLanes], p1[kLanes], p2[kLanes];
  double i0[kLanes], i1[kLanes], i2[kLanes];
  std::uint64_t big[kLanes];  // 64-bit like the lanes' doubles (a byte here kept AVX-512 from vectorising)
};

template <bool kShortOnly>
[[gnu::always_inline]] inline void rotate_block(RotationLanes& r, int n, double dt) {
#pragma omp simd
  for (int k = 0; k < n; ++k) {
    double w = r.qw[k], x = r.qx[k], y = r.qy[k], z = r.qz[k];
    double p[3] = {r.p0[k], r.p1[k], r.p2[k]};
    const double ii[3] = {r.i0[k], r.i1[k], r.i2[k]};
    std::uint64_t b = 0;
    rotate_lane<kShortOnly, 0>(0.5 * dt, w, x, y, z, p, ii, b);
    rotate_lane<kShortOnly, 1>(0.5 * dt, w, x, y, z, p, ii, b);
    rotate_lane<kShortOnly, 2>(dt, w, x, y, z, p, ii, b);
    rotate_lane<kShortOnly, 1>(0.5 * dt, w, x, y, z, p, ii, b);
    rotate_lane<kShortOnly, 0>(0.5 * dt, w, x, y, z, p, ii, b);
    const double kq = 0.5 * (3.0 - (w * w + x * x + y * y + z * z));
    r.qw[k] = w * kq, r.qx[k] = x * kq, r.qy[k] = y * kq, r.qz[k] = z * kq;
    r.p0[k] = p[0], r.p1[k] = p[1], r.p2[k] = p[2];
    r.big[k] = b;
  }
}

#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v4", "default")))
#endif
void rotate_lanes(RotationLanes& r, int n, double dt) {
  rotate_block<false>(r, n, dt);
}

#if defined(__GNUC__) && defined(__x86_64__)
__attribute__((target_clones("arch=x86-64-v4", "default")))
#endif
void rotate_lanes_short(RotationLanes& r, int n, double dt) {
  rotate_block<true>(r, n, dt);
}

// Whether every angle of the block's five turns takes the short series: each turn's angle is
// at most dt |π| |1/I| (a turn keeps |π|, to round-off, which the 1e-6 margin covers; |1/I|,
// the norm of the three, bounds the largest), and its half is what the series is taken of.
// Anything not finite compares false: the general lanes.
bool short_angles_only(const RotationLanes& r, int n, double dt) {
  bool all = true;
  for (int k = 0; k < n; ++k) {
    const double pi2 = r.p0[k] * r.p0[k] + r.p1[k] * r.p1[k] + r.p2[k] * r.p2[k];
    const double ii2 = r.i0[k] * r.i0[k] + r.i1[k] * r.i1[k] + r.i2[k] * r.i2[k];
    all = all & (0.25 * dt * dt * pi2 * ii2 < 1e-6 * (1.0 - 1e-6));
  }
  return all;
}

}  // namespace

void rotate_free_many(Quat* q, Vec3* pi, const Vec3* inv_inertia, std::size_t n, double dt) {
  if (!cpu_has_avx512()) {  // the baseline clone took 1.9 times the scalar loop's time
    for (std::size_t b = 0; b < n; ++b) rotate_free(q[b], pi[b], inv_inertia[b], dt);
    return;
  }
  RotationLanes r;
  for (std::size_t first = 0; first < n; first += kLanes) {
    const int m = static_cast<int>(std::min<std::size_t>(kLanes, n - first));
    for (int k = 0; k < m; ++k) {
      const Quat& a = q[first + k];
      const Vec3& b = pi[first + k];
      const Vec3& c = inv_inertia[first + k];
      r.qw[k] = a.w, r.qx[k] = a.x, r.qy[k] = a.y, r.qz[k] = a.z;
      r.p0[k] = b.x, r.p1[k] = b.y, r.p2[k] = b.z;
      r.i0[k] = c.x, r.i1[k] = c.y, r.i2[k] = c.z;
    }
    if (short_angles_only(r, m, dt)) rotate_lanes_short(r, m, dt);  // the usual case: a DEM step's angles are small
    else rotate_lanes(r, m, dt);
    for (int k = 0; k < m; ++k) {
      const std::size_t b = first + k;
      if (r.big[k]) {  // a fast spin: the library's sin and cos, from the unchanged state
        rotate_free(q[b], pi[b], inv_inertia[b], dt);
        continue;
      }
      q[b] = {r.qw[k], r.qx[k], r.qy[k], r.qz[k]};
      pi[b] = {r.p0[k], r.p1[k], r.p2[k]};
    }
  }
}

}  // namespace talus
