#pragma once
// The virtual camera's fields and the flow front (the camera itself, its keys and files, is
// run/camera.hpp). Particles are binned on a grid in the flume's own
// coordinates, as the paper plots its fields filmed through the tank's wall: s along the ground
// (from the toe; upstream, on the slope, s < 0 is the distance along the slope) and h normal
// to it (slope-normal on the slope, vertical on the floor), the slope side being x < 0 as in
// the deposit analysis (analysis/deposit.hpp). Per cell: the particle count, their mass, the
// mass-weighted mean velocity (along s and h), the mass-weighted mean speed, and the solid
// fraction of the slab the camera sees (cell area × the slab's depth across the flow). Seen from
// above (View::kTop) the second axis is y across the flume instead of h, every particle is
// seen, and the cell holds the solid thickness (particle volume per unit plan area, m) in
// place of the solid fraction. Contact forces are binned on the same grid (bin_contact_forces).
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"

namespace talus {

/// A particle as the camera sees it: one point per particle (a clump's centre of mass).
struct FieldParticle {
  Vec3 centre_m, velocity_mps;
  double mass_kg = 0.0, volume_m3 = 0.0;
  std::uint64_t tag = 0;  ///< the particle's identity across frames
};

struct FieldGrid {
  enum class View { kSide, kTop };
  View view = View::kSide;
  double slope_angle_deg = 45.0;
  double s_min_m = -2.0, s_max_m = 3.0;  ///< along the ground, from the toe
  double b_min_m = 0.0, b_max_m = 0.5;   ///< the second axis: h normal to the ground (side), y across (top)
  double cell_m = 0.02;                  ///< square cells, s × the second axis
  double y_min_m = -1e300, y_max_m = 1e300;  ///< side view, the slab seen: y in [y_min, y_max)
  int n_s() const;
  int n_b() const;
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

/// One frame: cells row-major, index = i_s · n_h + i_h (n_h counts the second axis in either view).
struct VelocityField {
  int n_s = 0, n_h = 0;
  std::vector<std::uint32_t> count;
  std::vector<double> mass_kg;
  std::vector<double> v_s_mps, v_h_mps;  ///< mass-weighted mean velocity (top: v_h is v_y), 0 in an empty cell
  std::vector<double> speed_mps;         ///< mass-weighted mean speed
  std::vector<double> solid_fraction;    ///< side: particle volume / (cell_m² × slab depth); top: volume / cell_m², m
  std::uint32_t outside = 0;             ///< particles in the slab but off the grid
};

VelocityField bin_velocity_field(const std::vector<FieldParticle>& ps, const FieldGrid& g);

/// A contact as the camera sees it: the two particles' centres (a clump's centre of mass; for
/// a wall contact both are the particle's), the contact point and the force on the first.
struct FieldContact {
  Vec3 centre_i_m, centre_j_m, point_m, normal, force_n;
  bool wall = false;
};

/// Contact forces on the camera's grid. Per cell, the contacts whose point lies in it (pairs
/// and walls; the slab by the point's y): their count, mean and largest normal force. Per
/// section (the grid's cell boundaries s = s_min + k·cell_m, k = 1 .. n_s − 1, normal to the
/// ground there), the thrust: the force along the ground that the particles upstream of it
/// exert on those downstream, through the pair contacts whose two centres it separates,
/// per unit width of the slab (N/m; compressive > 0). Side view only (the sections need h).
struct ForceField {
  int n_s = 0, n_h = 0;
  std::vector<std::uint32_t> count;
  std::vector<double> fn_mean_n, fn_max_n;
  std::vector<double> section_s_m, thrust_npm;
};
ForceField bin_contact_forces(const std::vector<FieldContact>& cs, const FieldGrid& g);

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
