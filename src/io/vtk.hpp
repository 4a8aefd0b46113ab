#pragma once
// VTK XML PolyData (.vtp, raw appended binary) per frame and a .pvd time series that ParaView
// opens as one animated dataset.
#include <string>
#include <vector>

#include "geometry/mesh.hpp"
#include "geometry/wall.hpp"
#include "particles/bodies.hpp"
#include "particles/particles.hpp"

namespace talus {

/// Particles as points with velocity, angular_velocity, radius, id (tag), contact_count (by
/// current index) and material arrays. Returns the file content.
std::string vtp_particles(const Particles& p, const Bodies& bodies,
                          const std::vector<std::uint32_t>& contact_counts);
/// Clumps as points at their centres of mass: velocity, angular_velocity, orientation_wxyz
/// (body → world quaternion), mass, id, class, sphere_count. The spheres' file carries clump_id.
std::string vtp_clumps(const Bodies& bodies);
/// One line per clump, the same fields (the state at the end of a run).
std::string clumps_csv(const Bodies& bodies);
/// Every particle that left the domain: when, where, how fast, and through which face.
std::string lost_csv(const std::vector<ParticleLoss>& losses, const Vec3& domain_min_m,
                     const Vec3& domain_max_m);
/// The domain face a removed particle went through ("x+", "z-", ...): the one it is farthest past.
std::string exit_face(const Vec3& x, const Vec3& lo, const Vec3& hi);
/// Rectangle walls as quads (planes are infinite and left out) and mesh triangles at their
/// current positions, with `active` and `wall` (the wall's index; meshes follow the walls).
std::string vtp_walls(const std::vector<Wall>& walls, const MeshSet& meshes);

/// A contact as a force-chain line: from the first particle's centre to the contact point and
/// on to the partner's centre (a wall contact stops at the point).
struct ContactLine {
  Vec3 centre_i_m, point_m, centre_j_m, normal, force_n;  ///< force on the first particle
  bool wall = false;
};
/// Lines (polylines of 2 or 3 points) with cell data force_n (vector), normal_force_n,
/// tangential_force_n, force_magnitude_n and wall (1 for a particle-wall contact).
std::string vtp_contact_lines(const std::vector<ContactLine>& lines);

struct PvdEntry {
  double time_s;
  std::string file;
};
template <class Ar>
void transfer(Ar& ar, PvdEntry& e) {
  ar(e.time_s), ar(e.file);
}
std::string pvd_collection(const std::vector<PvdEntry>& entries);

}  // namespace talus
