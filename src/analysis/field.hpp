#pragma once
// The virtual camera's velocity field and the flow front (issue 19, first part; the camera's
// scenario keys and its file come next). Particles are binned on a grid in the flume's own
// coordinates, as the paper plots its fields filmed through the tank's wall: s along the ground
// (from the toe; upstream, on the slope, s < 0 is the distance along the slope) and h normal
// to it (slope-normal on the slope, vertical on the floor), the slope side being x < 0 as in
// the deposit analysis (analysis/deposit.hpp). Per cell: the particle count, their mass, the
// mass-weighted mean velocity (along s and h), the mass-weighted mean speed, and the solid
// fraction of the slab the camera sees (cell area × the slab's depth across the flow).
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace talus {

/// A particle as the camera sees it: one point per particle (a clump's centre of mass).
struct FieldParticle {
  Vec3 centre_m, velocity_mps;
  double mass_kg = 0.0, volume_m3 = 0.0;
};

struct FieldGrid {
  double slope_angle_deg = 45.0;
  double s_min_m = -2.0, s_max_m = 3.0;  ///< along the ground, from the toe
  double h_max_m = 0.5;                  ///< normal to the ground, from it
  double cell_m = 0.02;                  ///< square cells, s × h
  double y_min_m = -1e300, y_max_m = 1e300;  ///< the slab seen: particles with y in [y_min, y_max)
};

/// Where a point lies in the flume's coordinates, and a velocity's components there.
struct GroundCoordinates {
  double s_m, h_m;
};
struct GroundVelocity {
  double s_mps, h_mps;
};
GroundCoordinates ground_coordinates(const Vec3& x, double slope_angle_deg);
/// v at x: its components along and normal to the ground there.
GroundVelocity ground_components(const Vec3& x, const Vec3& v, double slope_angle_deg);

/// One frame: cells row-major, index = i_s · n_h + i_h.
struct VelocityField {
  int n_s = 0, n_h = 0;
  std::vector<std::uint32_t> count;
  std::vector<double> mass_kg;
  std::vector<double> v_s_mps, v_h_mps;  ///< mass-weighted mean velocity, 0 in an empty cell
  std::vector<double> speed_mps;         ///< mass-weighted mean speed
  std::vector<double> solid_fraction;    ///< particle volume / (cell_m² × slab depth)
  std::uint32_t outside = 0;             ///< particles in the slab but off the grid
};

VelocityField bin_velocity_field(const std::vector<FieldParticle>& ps, const FieldGrid& g);

/// The front of a flow at one instant, in the flume's coordinates (s along the ground).
struct FlowFront {
  double farthest_s_m = 0.0;  ///< the farthest particle's centre
  double mass_front_s_m = 0.0;  ///< the farthest centre of the continuous mass
  std::vector<double> thickness_m;  ///< per station: the highest centre within half a bin of it, 0 if none
};

/// The continuous mass: from the particle at the mass's median s, downstream through centres
/// no farther apart along s than `gap_m` (two particle sizes, say); rocks beyond a larger gap
/// have left it. Thickness at each station of `stations_s_m` over a bin of `bin_m`.
FlowFront measure_front(const std::vector<FieldParticle>& ps, double slope_angle_deg, double gap_m,
                        const std::vector<double>& stations_s_m, double bin_m);

}  // namespace talus
