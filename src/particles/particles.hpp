#pragma once
// Particle storage, structure of arrays. The hot arrays (kinematics, forces, radius, mass,
// material) are what the step touches; `tag` is the stable identity that survives the spatial
// re-sorting at every neighbour rebuild and is what output, history and tests key on.
//
// An entry is one sphere: a free sphere, or one sphere of a rigid clump (particles/bodies.hpp),
// marked by its body index. A clump sphere's mass is its body's (that is the mass contacts
// see, as in LIGGGHTS), its inv_mass and inv_inertia are 0 and the body moves it.
#include <cstdint>
#include <vector>

#include "core/vec3.hpp"
#include "particles/bodies.hpp"

namespace talus {

struct ParticleInit {
  Vec3 position_m;
  Vec3 velocity_mps;
  Vec3 angular_velocity_radps;
  double radius_m = 0.0;
  std::uint16_t material = 0;
  double density_kgpm3 = 0.0;
  bool rotation_locked = false;
};

struct Particles {
  std::vector<Vec3> x, v, w;     // position m, velocity m/s, angular velocity rad/s
  std::vector<Vec3> f, t;        // force N, torque N·m (gravity included in f)
  std::vector<Vec3> x_build;     // position at the last neighbour build
  std::vector<double> radius, mass, inv_mass, inertia, inv_inertia;
  std::vector<std::uint16_t> material;
  std::vector<std::uint32_t> tag;
  std::vector<std::uint32_t> body;  ///< kNoBody for a free sphere
  std::vector<Vec3> offset;         ///< clump sphere: centre in the body frame, m
  /// Bookkeeping that travels with each particle through removal and re-sorting: the
  /// neighbour list stores a particle's index here before a rebuild, to find its saved
  /// contact history afterwards with local (cache-friendly) lookups.
  std::vector<std::uint32_t> carry;

  std::size_t size() const { return x.size(); }
  std::size_t memory_bytes() const;
  std::uint32_t next_tag = 0;

  std::uint32_t add(const ParticleInit& p);
  /// A sphere of body `b` at `offset_m` (body frame); position and velocity are set by the body.
  std::uint32_t add_clump_sphere(double radius_m, std::uint16_t material, std::uint32_t b,
                                 const Vec3& offset_m, double body_mass_kg);
  /// `fn(array)` for every per-particle array (what clears, sizes or trims them all).
  template <class Fn>
  void for_each_array(Fn&& fn) {
    fn(x), fn(v), fn(w), fn(f), fn(t), fn(x_build), fn(offset);
    fn(radius), fn(mass), fn(inv_mass), fn(inertia), fn(inv_inertia);
    fn(material), fn(tag), fn(body), fn(carry);
  }
  /// Reorder every array: new index k takes the particle that was at perm[k]. Without
  /// keep_x_build x_build is left as it was (the caller sets it anew).
  void permute(const std::vector<std::uint32_t>& perm, bool keep_x_build = true);
  /// Remove the particles flagged in `remove` (same length as size()); keeps order.
  void remove_flagged(const std::vector<char>& remove);
};

/// A particle removed for leaving the domain (Simulation::losses, lost.csv).
struct ParticleLoss {
  double time_s;
  std::uint32_t tag;  ///< the clump's tag for a clump, else the sphere's
  bool clump;
  double mass_kg;
  Vec3 x_m, v_mps;    ///< centre of mass and its velocity when removed
};

}  // namespace talus
