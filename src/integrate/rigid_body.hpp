#pragma once
// Rigid-body rotation for clumps: a symplectic splitting of the free rigid body (Dullweber,
// Leimkuhler & McLachlan 1997; "NO_SQUISH", Miller et al. 2002). The free rotation over dt is
// the composition R1(dt/2) R2(dt/2) R3(dt) R2(dt/2) R1(dt/2), each Rk an exact rotation about
// principal axis k, so the world angular momentum is conserved to round-off, the energy error
// stays bounded (no drift), the quaternion stays unit, and an asymmetric top tumbles right
// (including the flip about the intermediate axis). Torques enter as kicks of the angular
// momentum, exactly like forces in velocity Verlet.
#include <cmath>

#include "core/quat.hpp"

namespace talus {

namespace detail {
// sin and cos of the small angles of one step to full double precision without a libm call
// (|φ| < 0.01: the next Taylor term is below 1e-22); larger angles use the library.
inline void sin_cos(double phi, double& s, double& c) {
  if (std::fabs(phi) < 1e-2) {
    const double p2 = phi * phi;
    s = phi * (1.0 - p2 / 6.0 * (1.0 - p2 / 20.0 * (1.0 - p2 / 42.0 * (1.0 - p2 / 72.0))));
    c = 1.0 - p2 / 2.0 * (1.0 - p2 / 12.0 * (1.0 - p2 / 30.0 * (1.0 - p2 / 56.0)));
  } else {
    s = std::sin(phi);
    c = std::cos(phi);
  }
}

/// Exact rotation about principal axis k for time h: π turns by −φ about k, q by +φ.
inline void rotate_about_axis(int k, double h, Quat& q, Vec3& pi, const Vec3& inv_inertia) {
  const double phi = h * pi[k] * inv_inertia[k];
  if (phi == 0.0) return;
  double s, c;
  sin_cos(phi, s, c);
  const int a = (k + 1) % 3, b = (k + 2) % 3;
  const double pa = pi[a], pb = pi[b];
  pi[a] = c * pa + s * pb;
  pi[b] = c * pb - s * pa;
  double sh, ch;
  sin_cos(0.5 * phi, sh, ch);
  Quat r{ch, 0.0, 0.0, 0.0};
  (k == 0 ? r.x : (k == 1 ? r.y : r.z)) = sh;
  q = q * r;
}
}  // namespace detail

/// Free rotation over dt (no torque): updates orientation and body angular momentum.
inline void rotate_free(Quat& q, Vec3& pi, const Vec3& inv_inertia, double dt) {
  detail::rotate_about_axis(0, 0.5 * dt, q, pi, inv_inertia);
  detail::rotate_about_axis(1, 0.5 * dt, q, pi, inv_inertia);
  detail::rotate_about_axis(2, dt, q, pi, inv_inertia);
  detail::rotate_about_axis(1, 0.5 * dt, q, pi, inv_inertia);
  detail::rotate_about_axis(0, 0.5 * dt, q, pi, inv_inertia);
  q = normalized(q);
}

}  // namespace talus
