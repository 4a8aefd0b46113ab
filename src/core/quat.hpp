#pragma once
// Unit quaternions for rigid-body orientation: q maps body-frame vectors to the world frame,
// x_world = q ⊗ x_body ⊗ q*. Plain aggregate, like Vec3, so arrays of it stay trivially copyable.
#include <cmath>

#include "core/vec3.hpp"

namespace talus {

struct Quat {
  double w = 1.0, x = 0.0, y = 0.0, z = 0.0;
};

constexpr Quat operator*(const Quat& a, const Quat& b) {
  return {a.w * b.w - a.x * b.x - a.y * b.y - a.z * b.z,
          a.w * b.x + a.x * b.w + a.y * b.z - a.z * b.y,
          a.w * b.y - a.x * b.z + a.y * b.w + a.z * b.x,
          a.w * b.z + a.x * b.y - a.y * b.x + a.z * b.w};
}
constexpr double norm2(const Quat& q) { return q.w * q.w + q.x * q.x + q.y * q.y + q.z * q.z; }
/// The inverse rotation of a unit quaternion.
constexpr Quat conj(const Quat& q) { return {q.w, -q.x, -q.y, -q.z}; }
inline Quat normalized(const Quat& q) {
  const double s = 1.0 / std::sqrt(norm2(q));
  return {q.w * s, q.x * s, q.y * s, q.z * s};
}

/// Rotation matrix of a unit quaternion, rows r0, r1, r2 (world = R · body).
struct Mat3 {
  Vec3 r0, r1, r2;
  constexpr Vec3 operator*(const Vec3& v) const { return {dot(r0, v), dot(r1, v), dot(r2, v)}; }
  /// Rᵀ v: world to body.
  constexpr Vec3 transpose_times(const Vec3& v) const { return r0 * v.x + r1 * v.y + r2 * v.z; }
};

constexpr Mat3 rotation_matrix(const Quat& q) {
  const double ww = q.w * q.w, xx = q.x * q.x, yy = q.y * q.y, zz = q.z * q.z;
  const double xy = q.x * q.y, xz = q.x * q.z, yz = q.y * q.z;
  const double wx = q.w * q.x, wy = q.w * q.y, wz = q.w * q.z;
  return {{ww + xx - yy - zz, 2 * (xy - wz), 2 * (xz + wy)},
          {2 * (xy + wz), ww - xx + yy - zz, 2 * (yz - wx)},
          {2 * (xz - wy), 2 * (yz + wx), ww - xx - yy + zz}};
}

inline Vec3 rotate(const Quat& q, const Vec3& v) { return rotation_matrix(q) * v; }

/// Quaternion of a rotation by `angle_rad` about a unit `axis`.
inline Quat axis_angle(const Vec3& axis, double angle_rad) {
  const double s = std::sin(0.5 * angle_rad);
  return {std::cos(0.5 * angle_rad), axis.x * s, axis.y * s, axis.z * s};
}

/// Quaternion of a rotation matrix whose columns are the body axes in world coordinates
/// (Shepperd's method: the largest of the four candidates keeps it well conditioned).
inline Quat from_rotation_matrix(const Mat3& m) {
  const double tr = m.r0.x + m.r1.y + m.r2.z;
  Quat q;
  if (tr > 0) {
    const double s = 2.0 * std::sqrt(1.0 + tr);
    q = {0.25 * s, (m.r2.y - m.r1.z) / s, (m.r0.z - m.r2.x) / s, (m.r1.x - m.r0.y) / s};
  } else if (m.r0.x > m.r1.y && m.r0.x > m.r2.z) {
    const double s = 2.0 * std::sqrt(1.0 + m.r0.x - m.r1.y - m.r2.z);
    q = {(m.r2.y - m.r1.z) / s, 0.25 * s, (m.r0.y + m.r1.x) / s, (m.r0.z + m.r2.x) / s};
  } else if (m.r1.y > m.r2.z) {
    const double s = 2.0 * std::sqrt(1.0 + m.r1.y - m.r0.x - m.r2.z);
    q = {(m.r0.z - m.r2.x) / s, (m.r0.y + m.r1.x) / s, 0.25 * s, (m.r1.z + m.r2.y) / s};
  } else {
    const double s = 2.0 * std::sqrt(1.0 + m.r2.z - m.r0.x - m.r1.y);
    q = {(m.r1.x - m.r0.y) / s, (m.r0.z + m.r2.x) / s, (m.r1.z + m.r2.y) / s, 0.25 * s};
  }
  return normalized(q);
}

/// Uniformly distributed random orientation from three uniforms in [0, 1) (Shoemake 1992).
inline Quat uniform_rotation(double u1, double u2, double u3) {
  constexpr double two_pi = 6.283185307179586;
  const double a = std::sqrt(1.0 - u1), b = std::sqrt(u1);
  return {a * std::sin(two_pi * u2), a * std::cos(two_pi * u2), b * std::sin(two_pi * u3),
          b * std::cos(two_pi * u3)};
}

}  // namespace talus
