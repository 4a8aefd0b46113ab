#pragma once
// Rigid-body rotation for clumps: a symplectic splitting of the free rigid body (Dullweber,
// Leimkuhler & McLachlan 1997; "NO_SQUISH", Miller et al. 2002). The free rotation over dt is
// the composition R1(dt/2) R2(dt/2) R3(dt) R2(dt/2) R1(dt/2), each Rk an exact rotation about
// principal axis k, so the world angular momentum is conserved to round-off, the energy error
// stays bounded (no drift), the quaternion stays unit, and an asymmetric top tumbles right
// (including the flip about the intermediate axis). Torques enter as kicks of the angular
// momentum, exactly like forces in velocity Verlet.
#include <algorithm>
#include <cmath>
#include <cstddef>

#include "core/quat.hpp"

namespace talus {

namespace detail {
// sin and cos of the small angles of one step to full double precision without a libm call,
// by two Taylor series (p2 = φ²): the short one for |φ| < 1e-3 (any DEM step: the dropped
// terms are below 1e-24 relative), the long one for |φ| < 1e-2 (the next term below 1e-22).
// Multiplications by the reciprocals: a division by a constant is not turned into one without
// fast-math, and ten dependent divisions per call dominated the body update. Shared with the
// vectorised rotation (rigid_body.cpp), which needs the same bits.
[[gnu::always_inline]] inline void sin_cos_short(double phi, double p2, double& s, double& c) {
  constexpr double i6 = 1.0 / 6, i20 = 1.0 / 20, i12 = 1.0 / 12, i30 = 1.0 / 30;
  s = phi * (1.0 - p2 * i6 * (1.0 - p2 * i20));
  c = 1.0 - p2 * 0.5 * (1.0 - p2 * i12 * (1.0 - p2 * i30));
}
[[gnu::always_inline]] inline void sin_cos_long(double phi, double p2, double& s, double& c) {
  constexpr double i6 = 1.0 / 6, i20 = 1.0 / 20, i42 = 1.0 / 42, i72 = 1.0 / 72;
  constexpr double i2 = 0.5, i12 = 1.0 / 12, i30 = 1.0 / 30, i56 = 1.0 / 56;
  s = phi * (1.0 - p2 * i6 * (1.0 - p2 * i20 * (1.0 - p2 * i42 * (1.0 - p2 * i72))));
  c = 1.0 - p2 * i2 * (1.0 - p2 * i12 * (1.0 - p2 * i30 * (1.0 - p2 * i56)));
}
inline void sin_cos(double phi, double& s, double& c) {
  const double p2 = phi * phi;
  if (p2 < 1e-6) {
    sin_cos_short(phi, p2, s, c);
  } else if (std::fabs(phi) < 1e-2) {
    sin_cos_long(phi, p2, s, c);
  } else {
    s = std::sin(phi);
    c = std::cos(phi);
  }
}

/// The rotation by φ about principal axis K, from sh and ch (sin and cos of φ/2): π turns by
/// −φ about K, q by +φ. Shared with the vectorised rotation (rigid_body.cpp). In scalars: q r with r = (cos φ/2, sin φ/2 e_K) has two non-zero parts, and the general
/// product (sixteen multiplications, half of them by zero, which IEEE arithmetic may not drop)
/// gave the same values the eight below do (each component is one sum of two products, and
/// the added ±0 change nothing), bitwise.
template <int K>
[[gnu::always_inline]] inline void turn_about_axis(double sh, double ch, double& qw, double& qx, double& qy,
                                                   double& qz, double (&pi)[3]) {
  const double s = 2.0 * sh * ch, c = (ch - sh) * (ch + sh);  // the full angle's, by double angles
  constexpr int a = (K + 1) % 3, b = (K + 2) % 3;
  const double pa = pi[a], pb = pi[b];
  pi[a] = c * pa + s * pb;
  pi[b] = c * pb - s * pa;
  const double w = qw, x = qx, y = qy, z = qz;
  if constexpr (K == 0) {  // q (ch, sh i): q i = (−x, w, z, −y)
    qw = w * ch - x * sh, qx = w * sh + x * ch, qy = y * ch + z * sh, qz = z * ch - y * sh;
  } else if constexpr (K == 1) {  // q j = (−y, −z, w, x)
    qw = w * ch - y * sh, qx = x * ch - z * sh, qy = w * sh + y * ch, qz = x * sh + z * ch;
  } else {  // q k = (−z, y, −x, w)
    qw = w * ch - z * sh, qx = x * ch + y * sh, qy = y * ch - x * sh, qz = w * sh + z * ch;
  }
}

/// Exact rotation about principal axis K for time h, by φ = h π_K / I_K (none when φ is 0).
template <int K>
inline void rotate_about_axis(double h, double& qw, double& qx, double& qy, double& qz, double (&pi)[3],
                              const double (&inv_inertia)[3]) {
  const double phi = h * pi[K] * inv_inertia[K];
  if (phi == 0.0) return;
  double sh, ch;  // of φ/2
  sin_cos(0.5 * phi, sh, ch);
  turn_about_axis<K>(sh, ch, qw, qx, qy, qz, pi);
}
}  // namespace detail

/// Free rotation over dt (no torque): updates orientation and body angular momentum.
#if defined(__GNUC__) && !defined(__clang__)
__attribute__((optimize("no-tree-slp-vectorize")))  // see place_spheres (integrate/body_pass.cpp)
#endif
inline void rotate_free(Quat& q, Vec3& pi, const Vec3& inv_inertia, double dt) {
  double qw = q.w, qx = q.x, qy = q.y, qz = q.z;
  double p[3] = {pi.x, pi.y, pi.z};
  const double ii[3] = {inv_inertia.x, inv_inertia.y, inv_inertia.z};
  detail::rotate_about_axis<0>(0.5 * dt, qw, qx, qy, qz, p, ii);
  detail::rotate_about_axis<1>(0.5 * dt, qw, qx, qy, qz, p, ii);
  detail::rotate_about_axis<2>(dt, qw, qx, qy, qz, p, ii);
  detail::rotate_about_axis<1>(0.5 * dt, qw, qx, qy, qz, p, ii);
  detail::rotate_about_axis<0>(0.5 * dt, qw, qx, qy, qz, p, ii);
  // Back onto the unit sphere: one Newton step for 1/|q| (|q|² − 1 is round-off, ~1e-16, so
  // this is exact to round-off) without a square root or a division.
  const double k = 0.5 * (3.0 - (qw * qw + qx * qx + qy * qy + qz * qz));
  q = {qw * k, qx * k, qy * k, qz * k};
  pi = {p[0], p[1], p[2]};
}

/// rotate_free for bodies [0, n) of the arrays, the same bits, in vectorised blocks of 16 (the
/// five rotations of one body are a long dependency chain; across bodies they are independent).
/// A body spinning fast enough to need the library's sin and cos takes the scalar path, and so
/// do all bodies on a CPU without AVX-512 (the baseline build of the block is slower).
void rotate_free_many(Quat* q, Vec3* pi, const Vec3* inv_inertia, std::size_t n, double dt);

}  // namespace talus
