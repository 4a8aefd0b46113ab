#pragma once
// Runout and deposition of the debris at the end of a flume run (docs/method.md has the
// definitions in words). Everything is measured from the toe (x = 0), x downstream; on the
// floor (x >= 0) height is z, on the slope (x < 0) it is the distance normal to the slope.
//
// - Particle size d: the mass-weighted mean equivalent-sphere diameter of the particles.
// - Thickness of a cell (bin_m × bin_m in x and y): the highest sphere top in it, in units of d
//   ("layers"). One layer of particles is about 1 d thick, two about 1.8 d in close packing,
//   so a cell is depositional when its thickness is at least `layers_threshold` (1.5).
// - Profile: per x bin, the thickness averaged over the y bins of the channel and its maximum.
// - Depositional area: the run of consecutive x bins in which some cell across reaches the
//   threshold, containing the bin of largest y-averaged thickness; `runout_m` is the downstream
//   edge of its last bin. No such bin: no depositional area (runout_m absent).
// - `max_runout_m`: the downstream extent (x + r) of the farthest particle at rest.
// - `floor_centroid_m`: the mass-weighted mean x of the particles at rest on the floor (x >= 0),
//   a continuous measure of where the deposit lies (runout_m moves in steps of one bin).
#include <optional>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "geometry/mesh.hpp"

namespace talus {

/// Along a user-given flow line over an STL terrain instead of the flume's axes: s is the
/// distance along the line (in plan view) from the toe's closest point on it, the lateral
/// coordinate the signed plan distance from the line (left of the flow positive), the height
/// the vertical distance above the highest terrain triangle under the point.
struct FlowLine {
  std::vector<Vec3> points_m;  ///< polyline, downstream order
  Vec3 toe_m;
  const TriangleMesh* terrain = nullptr;
};

struct DepositConfig {
  double bin_m = 0.05;
  double layers_threshold = 1.5;
  double rest_speed_mps = 0.01;   ///< a particle slower than this is at rest
  double slope_angle_deg = 45.0;
  double width_m = 0.4;           ///< channel width, centred on y = 0
  double x_min_m = -2.0, x_max_m = 3.0;  ///< range of x (or of s along a flow line)
  FlowLine flow;                          ///< used when it has two or more points
};

/// Height of the terrain under (x, y): the highest triangle hit by a vertical line; -inf where
/// there is none. Triangles binned in plan for the lookups.
class TerrainHeight {
 public:
  TerrainHeight(const TriangleMesh& m, double cell_m);
  double at(double x, double y) const;

 private:
  const TriangleMesh& m_;
  double cell_;
  double x0_ = 0, y0_ = 0;
  int nx_ = 0, ny_ = 0;
  std::vector<std::vector<std::uint32_t>> bins_;
};

/// One particle (a free sphere or a clump) as the analysis sees it.
struct DepositParticle {
  Vec3 centre_m;      ///< centre of mass
  double mass_kg = 0, speed_mps = 0;
  double equivalent_diameter_m = 0;
  std::vector<std::pair<Vec3, double>> spheres;  ///< its spheres (centre, radius)
};

struct DepositResult {
  double particle_size_m = 0;
  std::optional<double> runout_m;
  std::optional<double> max_runout_m;
  std::optional<double> floor_centroid_m;  ///< none when no particle rests on the floor
  double deposit_mass_kg = 0;     ///< mass of the particles whose centre lies in the depositional area
  double mass_on_slope_kg = 0, mass_on_floor_kg = 0;
  std::size_t particles_at_rest = 0;
  std::vector<double> x_m;                        ///< bin centres along x
  std::vector<double> mean_layers, max_layers;    ///< profile: thickness in layers
  std::vector<double> mean_height_m, max_height_m;
  std::vector<double> y_m;                        ///< bin centres across
  std::vector<std::vector<double>> map_layers;    ///< [x][y]
};

DepositResult analyse_deposit(const std::vector<DepositParticle>& particles, const DepositConfig& cfg);
std::string deposition_profile_csv(const DepositResult& r);
std::string deposition_map_csv(const DepositResult& r);

}  // namespace talus
