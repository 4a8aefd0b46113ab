#pragma once
// Velocity Verlet (kick-drift-kick) at fixed dt, for spheres: second order, time-reversible,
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
  double disp2 = 0.0;
  bool left = false;
#pragma omp parallel for schedule(static) reduction(max : disp2) reduction(|| : left) \
    if (n >= min_parallel)
  for (std::size_t k = 0; k < n; ++k) {
    kick(vs[k], ws[k], fs[k], ts[k], im[k], ii[k], half_dt);
    xs[k] += vs[k] * dt;
    const Vec3 x = xs[k];
    disp2 = std::max(disp2, norm2(x - xb[k]));
    left = left || x.x < lo.x || x.y < lo.y || x.z < lo.z || x.x > hi.x || x.y > hi.y || x.z > hi.z;
  }
  return {disp2, left};
}

}  // namespace talus
