#pragma once
// The rigid clumps' share of a step, after the contact pass and the spheres' gather: each
// body sums its spheres' forces and torques, kicks, and (fused with the next step's opening
// half) kicks, drifts, rotates and places its spheres. Rotation itself: rigid_body.hpp.
#include <vector>

#include "core/vec3.hpp"
#include "particles/bodies.hpp"
#include "particles/particles.hpp"

namespace talus {

/// What one body pass does: the closing kick over kick_dt (0: forces only), and with
/// drift_next the next step's opening half kick (half_dt), drift and rotation over dt.
struct BodyStep {
  Vec3 gravity_mps2;
  double kick_dt, half_dt, dt;
  bool drift_next;
  Vec3 domain_min_m, domain_max_m;
};

/// Sets body b's spheres from its state: x = X + R r, v = V + ω × R r, ω; and what the
/// neighbour check needs (largest squared displacement since the build, whether a sphere
/// left the domain or is not finite).
void place_spheres(const Bodies& bd, std::size_t b, Particles& p, const Vec3& lo, const Vec3& hi, double& disp2,
                   bool& left);

/// Every body's forces (F = M g + Σ F_s, T = Σ (T_s + (x_s − X) × F_s) over its spheres in CSR
/// order, kept in body_f, body_t), then the kicks, rotation and placement of `step`. A
/// worksharing loop: call it from every thread of a team (or outside one). Sets nonfinite
/// when a body's sum is not finite (that body is not moved).
void body_pass(Bodies& bd, Particles& p, std::vector<Vec3>& body_f, std::vector<Vec3>& body_t, const BodyStep& step,
               double& disp2, bool& left, bool& nonfinite);

/// The opening half kick, drift, rotation and placement of every body from the stored
/// body_f, body_t (the first step of a step() call). A thread team of its own when parallel.
void body_kick_drift(Bodies& bd, Particles& p, const std::vector<Vec3>& body_f, const std::vector<Vec3>& body_t,
                     const BodyStep& step, bool parallel, double& disp2, bool& left);

}  // namespace talus
