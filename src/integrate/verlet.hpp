#pragma once
// Velocity Verlet (kick-drift-kick) at fixed dt, for free spheres (clumps: rigid_body.hpp): second order, time-reversible,
// and its energy error stays bounded for conservative forces (the gas test checks this).
// The opening kick and the drift are one pass (kick_drift); the closing kick is fused into the
// force gather (Simulation::gather_forces) to save a pass over the particles, using kick().
#include <algorithm>

#include "particles/particles.hpp"

namespace talus {

/// v += h F/m, ω += h T/I. A locked rotation has inv_inertia = 0.
inline void kick(Vec3& v, Vec3& w, const Vec3& f, const Vec3& t, double inv_mass,
                 double inv_inertia, double h) {
  v += f * (h * inv_mass);
  w += t * (h * inv_inertia);
}

struct DriftReport {
  double max_displacement2_m2 = 0.0;  ///< since the last neighbour build, squared
  bool left_domain = false;
};

/// One particle's opening half kick and drift; accumulates what the neighbour check needs.
/// Shared by kick_drift and the fused pass in Simulation::gather_forces.
inline void kick_drift_one(Vec3& x, Vec3& v, Vec3& w, const Vec3& f, const Vec3& t,
                           double inv_mass, double inv_inertia, const Vec3& x_build,
                           double half_dt, double dt, const Vec3& lo, const Vec3& hi,
                           double& disp2, bool& left) {
  kick(v, w, f, t, inv_mass, inv_inertia, half_dt);
  x += v * dt;
  disp2 = std::max(disp2, norm2(x - x_build));
  left = left || !inside_box(x, lo, hi);
}

/// Opening half kick and drift of every particle, with what the neighbour check needs.
inline DriftReport kick_drift(Particles& p, double half_dt, double dt, const Vec3& lo,
                              const Vec3& hi, std::size_t min_parallel) {
  const std::size_t n = p.size();
  Vec3* __restrict xs = p.x.data();
  Vec3* __restrict vs = p.v.data();
  Vec3* __restrict ws = p.w.data();
  const Vec3* __restrict fs = p.f.data();
  const Vec3* __restrict ts = p.t.data();
  const Vec3* __restrict xb = p.x_build.data();
  const double* __restrict im = p.inv_mass.data();
  const double* __restrict ii = p.inv_inertia.data();
  const std::uint32_t* __restrict body = p.body.data();
  double disp2 = 0.0;
  bool left = false;
#pragma omp parallel for schedule(static) reduction(max : disp2) reduction(|| : left) \
    if (n >= min_parallel)
  for (std::size_t k = 0; k < n; ++k)
    if (body[k] == kNoBody)  // clump spheres move with their body
      kick_drift_one(xs[k], vs[k], ws[k], fs[k], ts[k], im[k], ii[k], xb[k], half_dt, dt, lo, hi,
                     disp2, left);
  return {disp2, left};
}

}  // namespace talus
