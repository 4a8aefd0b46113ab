#pragma once
// Velocity Verlet (kick-drift-kick) at fixed dt, for spheres: second order, time-reversible,
// and its energy error stays bounded for conservative forces (the gas test checks this).
#include "particles/particles.hpp"

namespace talus {

/// v += ½ dt F/m, ω += ½ dt T/I. A locked rotation has inv_inertia = 0.
inline void half_kick(Particles& p, std::size_t k, double half_dt) {
  p.v[k] += p.f[k] * (half_dt * p.inv_mass[k]);
  p.w[k] += p.t[k] * (half_dt * p.inv_inertia[k]);
}

inline void drift(Particles& p, std::size_t k, double dt) { p.x[k] += p.v[k] * dt; }

}  // namespace talus
