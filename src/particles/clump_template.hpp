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
  /// for a given template the one with the clump's extents. Its volume × density is the
  /// paper's mass rule (MassRule::Ellipsoid), whatever the clump's shape.
  Vec3 ellipsoid_semi_axes_m;
  /// > 0: the clump models a rounded box with half extents ellipsoid_semi_axes_m and edges
  /// rounded to this radius (generate_rounded_box_clump), which its shape report compares with.
  double box_rounding_m = 0.0;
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

/// An angular rock: equal spheres of radius ρ = `edge_radius_ratio` × the shortest half extent
/// (clumps.*.edge_radius_ratio) centred on a regular grid over the box of half extents
/// `half_extents_m` shrunk by that radius, so that the clump's extents are the
/// box's, its faces are flat where its spheres touch a plane (a face's spheres share their
/// outermost coordinate) and its edges and corners are rounded to that radius. The grid has at
/// most `count` spheres, spaced as evenly as the axes allow (one layer along an axis the
/// rounding fills). A rock that lies on such a face slides before it tips over its edge when its
/// support is wide enough: half the face's inner length over the height of its centre above it.
ClumpTemplate generate_rounded_box_clump(const std::string& name, const Vec3& half_extents_m,
                                         double edge_radius_ratio, int count);
/// The angular rock's sphere count when a scenario gives none: a core of 3 and a 4 × 3 × 2 grid
/// for the default ratios and rounding (volume 0.82 of its rounded box; 8 would be the corners).
inline constexpr int kRoundedBoxSphereCount = 27;
/// Volume, principal inertia per density (ascending) and surface of the rounded box (the box of
/// half extents h shrunk by ρ, swept by a ball of radius ρ).
double rounded_box_volume(const Vec3& h, double rho);
Vec3 rounded_box_inertia_per_density(const Vec3& h, double rho);
double rounded_box_surface(const Vec3& h, double rho);

/// LIGGGHTS' multisphere template format: one sphere per line, `x y z r`, `#` comments.
/// Throws InputError naming the file and line.
std::vector<SphereShape> read_multisphere_file(const std::string& path, const std::string& cited = "");
/// The same from a stream (`path` names it in messages).
std::vector<SphereShape> parse_multisphere(std::istream& in, const std::string& path);
/// More spheres than any rock needs: a file beyond it is not a template.
inline constexpr std::size_t kMaxMultisphereSpheres = 10000;

ShapeReport compare_to_ellipsoid(const ClumpTemplate& t);
/// The clump against the solid it models: its rounded box (box_rounding_m > 0) or its ellipsoid.
ShapeReport compare_to_reference(const ClumpTemplate& t);
/// "ellipsoid" or "rounded box": what compare_to_reference compared with.
const char* reference_name(const ClumpTemplate& t);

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
