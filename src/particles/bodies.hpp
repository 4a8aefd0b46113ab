#pragma once
// Rigid clumps: the body layer over the spheres in Particles. A clump's spheres are ordinary
// entries of Particles (contact search and contact forces do not know about clumps, except
// that spheres of one body never form a pair); each carries its body index and its offset in
// the body frame. The body holds the rigid-body state: centre of mass, orientation (unit
// quaternion, body → world), angular momentum in the body frame (principal axes), and the
// principal moments. Forces on the spheres are summed into the body in a fixed order, then
// the body is integrated and sets its spheres' positions and velocities.
#include <cstdint>
#include <limits>
#include <vector>

#include "core/quat.hpp"
#include "core/vec3.hpp"

namespace talus {

inline constexpr std::uint32_t kNoBody = std::numeric_limits<std::uint32_t>::max();
/// The body of a ghost sphere, a copy of another rank's sphere (engine/decomposition.hpp): the
/// passes that move free spheres skip it as they skip clump spheres, and no body owns it.
inline constexpr std::uint32_t kGhostSphere = kNoBody - 1;
/// Whether a sphere's `body` names a body of this rank.
inline constexpr bool is_clump_sphere(std::uint32_t body) { return body < kGhostSphere; }

struct BodyInit {
  Vec3 position_m, velocity_mps;
  Vec3 angular_velocity_radps;  ///< world frame
  Quat orientation;
  double mass_kg = 0.0;
  Vec3 principal_inertia_kgm2;
  std::uint16_t shape = 0;  ///< index of the template/class, for output
};

struct Bodies {
  std::vector<Vec3> x, v;          // centre of mass m, velocity m/s
  std::vector<Quat> q;             // orientation, body → world
  std::vector<Vec3> pi;            // angular momentum in the body frame, kg m²/s
  std::vector<Vec3> inertia, inv_inertia;  // principal moments, kg m², and their inverses
  std::vector<double> mass, inv_mass;
  std::vector<std::uint32_t> tag;
  std::vector<std::uint16_t> shape;
  /// Spheres of body b: sphere_index[sphere_begin[b] .. sphere_begin[b + 1]), increasing
  /// (rebuilt whenever the spheres are re-sorted or removed).
  std::vector<std::uint32_t> sphere_begin, sphere_index;
  std::uint32_t next_tag = 0;

  std::size_t size() const { return x.size(); }
  std::uint32_t add(const BodyInit& b);
  /// World-frame angular velocity ω = R I⁻¹ π.
  Vec3 omega_world(std::size_t b) const;
  /// Reorder: new index k takes the body that was at perm[k].
  void permute(const std::vector<std::uint32_t>& perm);
  /// Remove bodies flagged in `remove`; returns old index → new index (kNoBody if removed).
  std::vector<std::uint32_t> remove_flagged(const std::vector<char>& remove);
  std::size_t memory_bytes() const;
};

}  // namespace talus
