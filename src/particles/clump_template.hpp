#pragma once
// Rock shapes as rigid clumps of overlapping spheres. A template is stored in its body frame:
// centroid at the origin, principal axes along x, y, z with x the longest (smallest moment)
// and z the shortest. Classes of one template differ only by a scale factor, so the mass
// properties are computed once per template (volume ∝ s³, inertia ∝ s⁵).
#include <istream>
#include <optional>
#include <string>
#include <vector>

#include "core/quat.hpp"
#include "particles/bodies.hpp"
#include "particles/particles.hpp"
#include "particles/sphere_union.hpp"

namespace talus {

struct ClumpTemplate {
  std::string name;
  std::vector<SphereShape> spheres;  ///< body frame
  double volume_m3 = 0.0;            ///< union volume
  double volume_bound_m3 = 0.0;
  Vec3 inertia_per_density_m5;       ///< principal moments of the union (ascending)
  double inertia_bound_m5 = 0.0;
  double surface_m2 = 0.0;
  Vec3 extent_m;                     ///< full extents along the body axes
  /// The ellipsoid the rock is taken to be (semi-axes, body frame): the generating one, or
  /// for a given template the one with the clump's extents.
  Vec3 ellipsoid_semi_axes_m;
};

/// How far a clump is from its ellipsoid: ratios clump / ellipsoid.
struct ShapeReport {
  double volume_ratio = 0, surface_ratio = 0;
  Vec3 inertia_ratio;  ///< per unit density, per principal axis
  Vec3 extent_ratio;
  double overlap_iou = 0;  ///< volume of intersection over volume of union (grid estimate)
};

/// Moves `spheres` into the principal frame and computes the mass properties.
ClumpTemplate make_clump_template(std::string name, std::vector<SphereShape> spheres,
                                  std::optional<Vec3> ellipsoid_semi_axes_m = std::nullopt);

/// `count` overlapping spheres approximating the ellipsoid with these semi-axes: centres by
/// k-means over the ellipsoid's interior, each radius the distance to the ellipsoid's surface
/// (inscribed), then all radii scaled by one factor that maximises the volume overlap (IoU)
/// with the ellipsoid. Deterministic.
ClumpTemplate generate_ellipsoid_clump(const std::string& name, const Vec3& semi_axes_m, int count);

/// LIGGGHTS' multisphere template format: one sphere per line, `x y z r`, `#` comments.
/// Throws InputError naming the file and line.
std::vector<SphereShape> read_multisphere_file(const std::string& path, const std::string& cited = "");
/// The same from a stream (`path` names it in messages).
std::vector<SphereShape> parse_multisphere(std::istream& in, const std::string& path);
/// More spheres than any rock needs: a file beyond it is not a template.
inline constexpr std::size_t kMaxMultisphereSpheres = 10000;

ShapeReport compare_to_ellipsoid(const ClumpTemplate& t);

/// Where a clump's mass comes from: the paper's rule (its ellipsoid's volume × density) or the
/// clump's own union volume × density. Either way the inertia is the union's, scaled to the mass.
enum class MassRule { Ellipsoid, Union };
double clump_mass_kg(const ClumpTemplate& t, double scale, double density_kgpm3, MassRule rule);

struct ClumpPlacement {
  Vec3 position_m, velocity_mps, angular_velocity_radps;  ///< centre of mass; ω in world frame
  Quat orientation;
  double scale = 1.0;   ///< the template's lengths × scale
  double mass_kg = 0.0;
  std::uint16_t material = 0;
  std::uint16_t shape = 0;
};
/// Adds the body and its spheres; returns the body's tag.
std::uint32_t add_clump(const ClumpTemplate& t, const ClumpPlacement& c, Particles& p, Bodies& b);

/// Volume, inertia per density (principal, ascending) and surface of an ellipsoid.
double ellipsoid_volume(const Vec3& semi_axes);
Vec3 ellipsoid_inertia_per_density(const Vec3& semi_axes);
double ellipsoid_surface(const Vec3& semi_axes);
/// Distance from a point inside the ellipsoid (centred, axis-aligned) to its surface.
double distance_to_ellipsoid_surface(const Vec3& semi_axes, const Vec3& p);

}  // namespace talus
