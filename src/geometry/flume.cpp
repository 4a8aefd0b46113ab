#include "geometry/flume.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>

namespace talus {

Flume make_flume(const FlumeSpec& s) {
  const double th = s.slope_angle_deg * std::numbers::pi / 180.0;
  const double st = std::sin(th), ct = std::cos(th);
  const Vec3 up{-ct, 0.0, st};      // up the slope
  const Vec3 down{ct, 0.0, -st};    // down the slope
  const Vec3 nrm{st, 0.0, ct};      // slope normal, into the flow space
  const Vec3 across{0.0, s.width_m, 0.0};
  const double y0 = -0.5 * s.width_m;
  const double L = s.slope_length_m, F = s.floor_length_m, hs = s.side_wall_height_m;
  Flume f;
  auto wall = [&](const std::string& name) -> MeshWall& {
    f.walls.push_back({});
    f.walls.back().name = name;
    f.walls.back().material = s.material;
    return f.walls.back();
  };
  const Vec3 toe{0.0, y0, 0.0};
  if (s.slope_and_floor) {
    append_rectangle(wall("slope").mesh, toe, up * L, across, s.mesh_size_m);
    append_rectangle(wall("floor").mesh, toe, {F, 0.0, 0.0}, across, s.mesh_size_m);
  }
  for (const double y : {y0, -y0}) {
    MeshWall& w = wall(y < 0 ? "side_minus_y" : "side_plus_y");
    append_rectangle(w.mesh, {0.0, y, 0.0}, up * L, {0.0, 0.0, hs}, s.mesh_size_m);  // over the slope
    append_rectangle(w.mesh, {0.0, y, 0.0}, {F, 0.0, 0.0}, {0.0, 0.0, hs}, s.mesh_size_m);
  }
  if (s.end_wall)
    append_rectangle(wall("end_wall").mesh, {F, y0, 0.0}, across, {0.0, 0.0, s.end_wall_height_m}, s.mesh_size_m);

  // Release box: its foot at height H on the slope (or flush with the top).
  const double s_foot = s.box_foot_height_m < 0.0 ? L - s.box_length_m : s.box_foot_height_m / st;
  const Vec3 foot = toe + up * s_foot;
  const Vec3 back = foot + up * s.box_length_m;
  f.box_foot_height_m = foot.z;
  append_rectangle(wall("box_back").mesh, back, nrm * s.box_depth_m, across, s.mesh_size_m);
  if (s.box_lid)
    append_rectangle(wall("box_lid").mesh, back + nrm * s.box_depth_m, down * s.box_length_m, across, s.mesh_size_m);
  MeshWall& gate = wall("gate");
  double usable = s.box_length_m;
  Vec3 hinge;
  if (s.gate == "vertical") {
    const double h = s.box_depth_m / ct;  // up to the lid's plane
    append_rectangle(gate.mesh, foot, {0.0, 0.0, h}, across, s.mesh_size_m);
    hinge = foot + Vec3{0.0, 0.0, h};
    usable -= s.box_depth_m * st / ct;  // the box's part upstream of the gate at the lid
  } else {
    append_rectangle(gate.mesh, foot, nrm * s.box_depth_m, across, s.mesh_size_m);
    hinge = foot + nrm * s.box_depth_m;
  }
  if (s.gate_opening == "remove") {
    gate.remove_at_s = s.gate_open_at_s;
  } else {
    // About the hinge line (−y): the gate's bottom swings downstream and up, away from the rock.
    gate.motion.axis_point_m = hinge;
    gate.motion.axis_direction = {0.0, -1.0, 0.0};
    gate.motion.time_s = {s.gate_open_at_s, s.gate_open_at_s + s.gate_open_duration_s};
    gate.motion.angle_rad = {0.0, s.gate_open_angle_deg * std::numbers::pi / 180.0};
  }
  // The box's own sides, from its back to the gate: the side walls rise side_wall_height_m
  // above the slope, which a deep box (or a steep slope) overtops, and rock settling against
  // the gate would leak out over them. They stay after the release, as on the apparatus.
  for (const double y : {y0, -y0}) {
    const Vec3 dy{0.0, y - y0, 0.0};
    append_quad(wall(y < 0 ? "box_side_minus_y" : "box_side_plus_y").mesh, back + dy, foot + dy,
                hinge + dy, back + nrm * s.box_depth_m + dy, s.mesh_size_m);
  }
  const double m = 0.002;  // keep inserted particles clear of the boards
  f.box_corner_m = back + down * m + nrm * m + Vec3{0.0, m, 0.0};
  f.box_edges_m[0] = down * std::max(usable - 2 * m, 0.0);
  f.box_edges_m[1] = {0.0, s.width_m - 2 * m, 0.0};
  f.box_edges_m[2] = nrm * (s.box_depth_m - 2 * m);

  const double top = std::max(L * st + hs, back.z + (nrm * s.box_depth_m).z + 0.1);
  f.domain_min_m = {-L * ct - std::max(s.box_depth_m, 0.1), y0 - 0.05, -0.2};
  f.domain_max_m = {F + (s.end_wall ? 0.1 : 0.05), -y0 + 0.05, top + 0.2};
  return f;
}

}  // namespace talus
