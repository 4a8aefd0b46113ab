#pragma once
// The rigid clumps' share of a step, after the contact pass and the spheres' gather: each
// body sums its spheres' forces and torques, kicks, and (fused with the next step's opening
// half) kicks, drifts, rotates and places its spheres. Rotation itself: rigid_body.hpp.
#include <algorithm>
#include <vector>

#include "core/vec3.hpp"
#include "integrate/rigid_body.hpp"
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

/// Bodies [b0, b1)'s forces and torques from their spheres' (F = M g + Σ F_s, T = Σ (T_s +
/// (x_s − X) × F_s), in CSR order) into f_out, t_out: a sphere's x, y and z as one 4-lane
/// vector, the same operations in the same order as the scalar sums (integrate/body_pass.cpp).
void sum_body_forces(const Bodies& bd, const Particles& p, const Vec3& g, std::size_t b0, std::size_t b1, Vec3* f_out,
                     Vec3* t_out);

/// Bodies [b_begin, b_end)'s forces (F = M g + Σ F_s, T = Σ (T_s + (x_s − X) × F_s) over their
/// spheres in CSR order, kept in body_f, body_t), then the kicks, rotation and placement of
/// `step`: one thread's block of the body pass (each body's arithmetic is its own, so any
/// split gives the same bits). Raises disp2 and left (this thread's), sets nonfinite when a
/// body's sum is not finite (that body is not moved).
/// Inline: it runs inside the caller's thread team, where the compiler keeps its arrays in
/// registers (an out-of-line call took 1.15x the time of the loop, bench/JOURNAL.md).
inline void body_pass(Bodies& bd, Particles& p, std::vector<Vec3>& body_f, std::vector<Vec3>& body_t, const BodyStep& step,
                      std::size_t b_begin, std::size_t b_end, double& disp2, bool& left, bool& nonfinite) {
  const Vec3 g = step.gravity_mps2;
  const double kick_dt = step.kick_dt, half = step.half_dt, dt = step.dt;
  const bool drift_next = step.drift_next;
  // Runs of 64 bodies, each through three short loops while its bodies are in cache: forces
  // and kicks, the free rotations (vectorised, the same bits as one body at a time), the
  // placement of the spheres (a short loop body lets the CPU overlap one body's work with
  // the next body's). Drifted: new positions. Not drifted (the end of a step() call): the
  // spheres take the body's full-step velocity, like free spheres; positions are unchanged.
  // The bodies' arrays as locals: through the references every store would make the compiler
  // reload the vectors' pointers.
  Vec3* __restrict bx = bd.x.data();
  Vec3* __restrict bv = bd.v.data();
  Vec3* __restrict bpi = bd.pi.data();
  const Quat* __restrict bq = bd.q.data();
  const double* __restrict binv_mass = bd.inv_mass.data();
  Vec3* __restrict bf = body_f.data();
  Vec3* __restrict bt = body_t.data();
  constexpr std::size_t kRun = 64;
  bool bad = false;
  for (std::size_t b0 = b_begin; b0 < b_end; b0 += kRun) {
    const std::size_t b1 = std::min(b_end, b0 + kRun);
    sum_body_forces(bd, p, g, b0, b1, bf, bt);
    for (std::size_t b = b0; b < b1; ++b) {
      const Vec3 F = bf[b], T = bt[b];
      if (!(is_finite(F) && is_finite(T))) {
        bad = true;
        continue;
      }
      if (kick_dt == 0.0) continue;
      // The torque in the body frame once for both kicks (q does not change between them).
      const Vec3 Tb = rotation_matrix(bq[b]).transpose_times(T);
      const double im = binv_mass[b];
      bv[b] += F * (kick_dt * im);
      bpi[b] += Tb * kick_dt;
      if (!drift_next) continue;
      bv[b] += F * (half * im);
      bpi[b] += Tb * half;
      bx[b] += bv[b] * dt;
    }
    if (kick_dt == 0.0) continue;
    if (drift_next) rotate_free_many(&bd.q[b0], &bd.pi[b0], &bd.inv_inertia[b0], b1 - b0, dt);
    for (std::size_t b = b0; b < b1; ++b) place_spheres(bd, b, p, step.domain_min_m, step.domain_max_m, disp2, left);
  }
  if (bad) {
#pragma omp atomic write
    nonfinite = true;
  }
}


/// The opening half kick, drift, rotation and placement of every body from the stored
/// body_f, body_t (the first step of a step() call). A thread team of its own when parallel.
void body_kick_drift(Bodies& bd, Particles& p, const std::vector<Vec3>& body_f, const std::vector<Vec3>& body_t,
                     const BodyStep& step, bool parallel, double& disp2, bool& left);

}  // namespace talus
