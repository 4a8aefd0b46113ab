#pragma once
// A scenario as plain structs: parsed from TOML once, validated (every problem collected), then
// turned into runtime objects by build.hpp. `resolved` is the TOML with --set overrides and
// defaults applied: exactly what the run used, echoed into the output folder. Defaults are not
// written here: extract() fills every field from the file or from the schema's declaration
// (schema.hpp, default_number and friends).
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "core/vec3.hpp"
#include "geometry/flume.hpp"

namespace talus {

struct MaterialDef {
  std::string name;
  double youngs_modulus_pa = 0, poisson_ratio = 0;
  std::optional<double> density_kgpm3;
};

struct PairDef {
  std::string a, b;
  double restitution = 0, friction = 0, rolling_friction = 0;  // set by extract()
  double rolling_damping = 0, rolling_stiffness = 0;
};

struct WallDef {
  std::string type, name, material;
  Vec3 point_m, normal, origin_m, edge1_m, edge2_m;
  double remove_at_s = 0;
  bool removable = false;
  std::string where;  ///< "file:line" for messages
};

struct MeshDef {
  std::string file, name, material;  ///< file resolved against the scenario's folder
  double scale = 1.0;
  Vec3 rotate_deg, translate_m, velocity_mps;
  Vec3 axis_point_m, axis;
  std::vector<double> table_t_s, table_angle_deg;  ///< from a rate or a table
  std::optional<double> remove_at_s;
  std::string where;
};

struct ParticleDef {
  Vec3 position_m, velocity_mps, angular_velocity_radps;
  double radius_m = 0;
  std::string material;
  bool rotation_locked = false;
  bool from_csv = false;  ///< a row of particles.csv (else an entry of particles.list)
  std::string where;
};

struct ClumpDef {
  std::string name, shape;
  Vec3 axis_ratios;
  int sphere_count = 0;
  double edge_radius_ratio = 0.5;    ///< rounded_box: the rounding over the shortest half extent
  std::string file;                  ///< resolved path (multisphere)
  std::vector<double> spheres;       ///< x y z r ... (spheres)
  bool mass_by_union = false;
  std::string where;
};

struct InsertDef {
  std::string material;
  bool release_box = false;          ///< region = "release_box" (filled in by build)
  std::string clump;                 ///< empty: spheres
  std::vector<double> class_sizes_m, class_masses_kg;
  bool random_orientation = false;
  Vec3 corner_m;
  Vec3 edges_m[3];
  std::optional<std::int64_t> count;
  std::optional<double> mass_kg;
  std::vector<double> radii_m;      ///< discrete classes (one entry for a fixed radius)
  std::vector<double> fractions;
  bool fractions_by_mass = false;
  std::optional<double> radius_min_m, radius_max_m;  ///< uniform distribution instead
  Vec3 velocity_mps;
  std::uint64_t seed = 0;
  std::int64_t max_attempts = 0;
  std::string where;
};

struct Scenario {
  std::string file;     ///< path as given
  /// run/runner.hpp scenario_hash as loaded, before the build writes its derived values into
  /// `resolved` (a study plans runs without building them; summary.json records this one).
  std::uint64_t loaded_hash = 0;
  std::string title;
  double dt_s = 0, end_time_s = 0, output_interval_s = 0;
  struct Run {
    bool flume = false;  ///< run.mode = "flume"
    double settle_ke_per_particle_j = 0, settle_max_s = 0, rest_ke_per_particle_j = 0, rest_duration_s = 0,
           max_time_s = 0, check_interval_s = 0;
    bool rest_by_deposit = false;  ///< run.rest_rule = "deposit"
    double rest_deposit_tolerance_m = 0;
  } run;
  std::optional<double> expected_max_speed_mps;
  Vec3 gravity_mps2;
  std::string contact_model;
  std::string tangential;  ///< physics.tangential: a form's name (contact/tangential.hpp)
  std::string rolling_model;  ///< physics.rolling_model: a model's name (contact/rolling.hpp)
  double linear_stiffness_length_m = 0;
  Vec3 domain_min_m, domain_max_m;
  std::optional<double> skin_m;
  double max_overlap_ratio = 0;
  bool write_vtk = false;
  std::vector<MaterialDef> materials;
  std::vector<PairDef> pairs;
  std::vector<WallDef> walls;
  std::vector<MeshDef> meshes;
  std::optional<FlumeSpec> flume;
  std::string flume_material;
  bool write_flume_geometry = false;
  struct Analysis {
    bool enabled = false;  ///< a [flume] or a flow line
    double bin_m = 0, layers_threshold = 0, rest_speed_mps = 0;
    std::optional<double> width_m;
    std::vector<Vec3> flow_line_m;
    Vec3 toe_m;
    std::string terrain;
  } analysis;
  struct Camera {
    bool enabled = false, side = true, wall_y_min = true, whole_width = false, forces = true;
    double fps = 0, start_s = 0, cell_m = 0;
    std::optional<double> end_s, depth_m, h_max_m, front_gap_m;
    std::vector<double> stations_s_m;
    double dead_zone_speed_mps = 0, dead_zone_s_min_m = 0, dead_zone_s_max_m = 0, dead_zone_hold_s = 0;
  } camera;
  bool write_contact_forces = false;
  struct Checkpoint {
    double every_s = 0;         ///< simulated seconds between checkpoints; 0: none by simulated time
    double every_wall_s = 600;  ///< wall-clock seconds between checkpoints; 0: none by wall clock
    int keep = 2;
  } checkpoint;
  std::vector<ParticleDef> particles;
  std::vector<ClumpDef> clumps;
  std::vector<InsertDef> inserts;
  toml::table resolved;
  /// Source location of a dotted key path, for messages ("file:line", or "--set").
  std::string where(const std::string& path) const;
};

}  // namespace talus
