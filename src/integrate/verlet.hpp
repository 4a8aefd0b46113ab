#pragma once
// Velocity Verlet (kick-drift-kick) at fixed dt, for free spheres (clumps: rigid_body.hpp): second order, time-reversible,
// and its energy error stays bounded for conservative forces (the gas test checks this).
// The opening kick and the drift are one pass (kick_drift); the closing kick is fused into the
// force gather (engine/forces.cpp) to save a pass over the particles, and inside one
// step() call so is the next step's opening kick and drift (kick_drift_spheres).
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
  bool all_ranks = false;  ///< already combined over a decomposed run's ranks
};

/// One particle's opening half kick and drift; accumulates what the neighbour check needs.
/// Shared by kick_drift and the gather's scalar loop (engine/forces.cpp).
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

/// The gather's closing half kick and the next step's opening half kick and drift of the free
/// spheres of [k_begin, k_end) (kick, then kick_drift_one), gravity m g added to f first: a
/// sphere's x, y, z as one 4-lane vector (core/lanes.hpp), each lane the scalar formulas'
/// operations in their order, so the same bits in about a third of the instructions (this
/// loop was a fifth of a sphere step). Accumulates the largest squared displacement, whether
/// a sphere left the domain, and finite_check, a sum that is non-finite when a force or torque
/// component is (lane-wise here).
void kick_drift_spheres(std::size_t k_begin, std::size_t k_end, const std::uint32_t* __restrict body,
                        const double* __restrict mass, const double* __restrict inv_mass,
                        const double* __restrict inv_inertia, Vec3* fo, Vec3* to, Vec3* v, Vec3* w, Vec3* x,
                        const Vec3* xb, const Vec3& g, double half_dt, double dt, const Vec3& lo, const Vec3& hi,
                        double& disp2, bool& left, double& finite_check);

}  // namespace talus
