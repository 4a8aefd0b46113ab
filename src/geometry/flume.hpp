#pragma once
// The paper's apparatus as meshes: a slope at angle θ meeting a horizontal runout floor at the
// toe (x = 0 at the toe, x downstream, z up, y across), side walls, an end wall, and a release
// box on the slope closed downstream by a gate hinged at its top edge. All lengths in m.
#include <string>
#include <vector>

#include "geometry/mesh.hpp"

namespace talus {

struct FlumeSpec {
  double slope_angle_deg = 45.0;
  double slope_length_m = 2.0;
  double floor_length_m = 3.0;
  double width_m = 0.4;
  double side_wall_height_m = 0.7;   ///< above the slope and the floor
  bool slope_and_floor = true;       ///< false: an STL terrain replaces them
  double box_length_m = 0.6;         ///< along the slope
  double box_depth_m = 0.4;          ///< normal to the slope
  /// H: height of the box's downstream foot (the gate's bottom) above the floor; negative:
  /// the box is flush with the top of the slope.
  double box_foot_height_m = -1.0;
  bool box_lid = true;
  std::string gate = "normal";       ///< "normal" to the slope, or "vertical"
  std::string gate_opening = "rotate";  ///< "rotate" about the hinge, or "remove"
  double gate_open_at_s = 0.0;
  double gate_open_duration_s = 0.1;  ///< time to swing through gate_open_angle_deg
  double gate_open_angle_deg = 90.0;
  bool end_wall = true;
  double end_wall_height_m = 0.5;
  double mesh_size_m = 0.05;          ///< longest triangle edge
  std::uint16_t material = 0;
};

struct Flume {
  std::vector<MeshWall> walls;  ///< slope, floor, side walls, end wall, box walls, gate
  /// The release box's interior as a corner and three edges (an oriented box).
  Vec3 box_corner_m, box_edges_m[3];
  Vec3 domain_min_m, domain_max_m;  ///< a box around everything, open past the floor's end
  double box_foot_height_m = 0.0;   ///< H as built
};

Flume make_flume(const FlumeSpec& s);

}  // namespace talus
