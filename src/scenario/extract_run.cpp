// extract()'s sections for how the run goes: time, run protocol, physics, the flume, the domain
// and limits, the deposit analysis and the camera (extract_sections.hpp).
#include <algorithm>
#include <cmath>

#include "scenario/extract_sections.hpp"

namespace talus::extract_detail {

// time, run and physics: the step, the protocol and its thresholds, gravity, the contact law
void Extract::time_run_physics() {
  s.title = text_at(root, "title");
  auto& time = sub(root, "time");
  s.dt_s = number_at(time, "time.dt_s");
  auto& r = sub(root, "run");
  s.run.flume = text_at(r, "run.mode") == "flume";
  if (s.run.flume) {
    s.run.settle_ke_per_particle_j = number_at(r, "run.settle_ke_per_particle_j");
    s.run.settle_max_s = number_at(r, "run.settle_max_s");
    s.run.rest_ke_per_particle_j = number_at(r, "run.rest_ke_per_particle_j");
    s.run.rest_duration_s = number_at(r, "run.rest_duration_s");
    s.run.max_time_s = number_at(r, "run.max_time_s");
    s.run.check_interval_s = number_at(r, "run.check_interval_s");
    s.run.rest_by_deposit = text_at(r, "run.rest_rule") == "deposit";
    s.run.rest_deposit_tolerance_m = number_at(r, "run.rest_deposit_tolerance_m");
  }
  s.end_time_s = time["end_time_s"].value_or(0.0);  // required without run.mode = "flume": cross_check
  s.output_interval_s = get_or(time, "output_interval_s", s.run.flume ? 0.05 : s.end_time_s / 20.0);
  if (auto v = time["expected_max_speed_mps"].value<double>()) s.expected_max_speed_mps = *v;
  auto& phys = sub(root, "physics");
  s.gravity_mps2 = vec_or(phys, "gravity_mps2", default_vec3("physics.gravity_mps2"));
  s.contact_model = text_at(phys, "physics.contact_model");
  s.tangential = text_at(phys, "physics.tangential");
  s.rolling_model = text_at(phys, "physics.rolling_model");
  if (s.contact_model == "linear") s.linear_stiffness_length_m = number_at(phys, "physics.linear_stiffness_length_m");
}

// [flume]: the paper's apparatus (geometry/flume.hpp has the defaults)
void Extract::flume() {
  auto* fl = root["flume"].as_table();
  if (!fl) return;
  FlumeSpec f;
  auto& t = *fl;
  s.flume_material = t["material"].value_or(std::string{});
  f.slope_angle_deg = get_or(t, "slope_angle_deg", f.slope_angle_deg);
  f.slope_length_m = get_or(t, "slope_length_m", f.slope_length_m);
  f.floor_length_m = get_or(t, "floor_length_m", f.floor_length_m);
  f.width_m = get_or(t, "width_m", f.width_m);
  f.side_wall_height_m = get_or(t, "side_wall_height_m", f.side_wall_height_m);
  f.slope_and_floor = get_or(t, "slope_and_floor", f.slope_and_floor);
  f.box_length_m = get_or(t, "box_length_m", f.box_length_m);
  f.box_depth_m = get_or(t, "box_depth_m", f.box_depth_m);
  if (auto h = t["box_foot_height_m"].value<double>()) f.box_foot_height_m = *h;
  f.box_lid = get_or(t, "box_lid", f.box_lid);
  f.gate = get_or<std::string>(t, "gate", f.gate);
  f.gate_opening = get_or<std::string>(t, "gate_opening", f.gate_opening);
  f.gate_open_at_s = get_or(t, "gate_open_at_s", f.gate_open_at_s);
  f.gate_open_duration_s = get_or(t, "gate_open_duration_s", f.gate_open_duration_s);
  f.gate_open_angle_deg = get_or(t, "gate_open_angle_deg", f.gate_open_angle_deg);
  f.end_wall = get_or(t, "end_wall", f.end_wall);
  f.end_wall_height_m = get_or(t, "end_wall_height_m", f.end_wall_height_m);
  f.mesh_size_m = get_or(t, "mesh_size_m", f.mesh_size_m);
  s.write_flume_geometry = flag_at(t, "flume.write_geometry");
  s.flume = f;
}

// the domain (the flume's box by default), the skin, the overlap limit, the output switches
void Extract::domain_and_limits() {
  if (!root.contains("domain") && s.flume) {
    const Flume fl = make_flume(*s.flume);
    toml::table d;
    d.insert("min_m", toml::array{fl.domain_min_m.x, fl.domain_min_m.y, fl.domain_min_m.z});
    d.insert("max_m", toml::array{fl.domain_max_m.x, fl.domain_max_m.y, fl.domain_max_m.z});
    root.insert("domain", d);
  }
  if (auto* dom = root["domain"].as_table()) {  // neither a domain nor a flume: cross_check
    s.domain_min_m = vec3_of(dom->get("min_m"));
    s.domain_max_m = vec3_of(dom->get("max_m"));
  }
  auto& nb = sub(root, "neighbor");
  if (auto v = nb["skin_m"].value<double>()) s.skin_m = *v;
  s.max_overlap_ratio = number_at(sub(root, "limits"), "limits.max_overlap_ratio");
  auto& c = sub(root, "checkpoint");
  if (auto v = c["every_s"].value<double>()) s.checkpoint.every_s = *v;
  s.checkpoint.every_wall_s = number_at(c, "checkpoint.every_wall_s");
  s.checkpoint.keep = static_cast<int>(integer_at(c, "checkpoint.keep"));
  s.write_vtk = flag_at(sub(root, "output"), "output.vtk");
  s.write_contact_forces = flag_at(sub(root, "output"), "output.contact_forces");
}

// analysis.flow_direction: a straight flow line through the toe, across the whole domain in
// plan view, and (unless given) the band across it as wide as the domain.
void Extract::direction_flow_line(const toml::table& an) {
  auto& a = s.analysis;
  const toml::node& node = *an.get("flow_direction");
  const Vec3 d = vec3_of(&node);
  const double plan = std::hypot(d.x, d.y);
  if (!(plan > 0.0) || !std::isfinite(plan)) {
    error(node, "analysis.flow_direction = [{}, {}, {}] has no horizontal part: give the downstream direction in "
          "plan view (x, y)", d.x, d.y, d.z);
    return;
  }
  const Vec3 u{d.x / plan, d.y / plan, 0.0};
  const Vec3 lo = s.domain_min_m, hi = s.domain_max_m;
  const double reach = std::max(norm(hi - lo), 1.0);
  a.flow_line_m = {a.toe_m - reach * u, a.toe_m + reach * u};
  if (!a.width_m) {
    double half = 0.0;  // the farthest corner of the domain from the line, in plan view
    for (double x : {lo.x, hi.x})
      for (double y : {lo.y, hi.y}) half = std::max(half, std::fabs(u.x * (y - a.toe_m.y) - u.y * (x - a.toe_m.x)));
    a.width_m = 2.0 * half;
  }
}

// analysis: the deposit's bins and thresholds, a flow line over a terrain
void Extract::analysis() {
  auto& an = sub(root, "analysis");
  auto& a = s.analysis;
  a.bin_m = number_at(an, "analysis.bin_m");
  a.layers_threshold = number_at(an, "analysis.layers_threshold");
  a.rest_speed_mps = number_at(an, "analysis.rest_speed_mps");
  if (auto w = an["width_m"].value<double>()) a.width_m = *w;
  if (an.contains("flow_direction") || an.contains("flow_line_m")) {  // a flow line's toe and terrain
    a.toe_m = vec3_of(an.get("toe_m"));
    a.terrain = an["terrain"].value_or(std::string{});
  }
  if (an.contains("flow_direction")) {
    direction_flow_line(an);
  } else if (auto* fl = an["flow_line_m"].as_array()) {
    const std::vector<double> v = numbers_of(*fl);
    if (v.size() < 6 || v.size() % 3 != 0)
      error(*fl, "analysis.flow_line_m must be points x, y, z (at least two): a multiple of 3 numbers, got {}",
            v.size());
    for (std::size_t q = 0; q + 2 < v.size(); q += 3) a.flow_line_m.push_back({v[q], v[q + 1], v[q + 2]});
  }
  a.enabled = s.flume.has_value() || !a.flow_line_m.empty();
}

// camera: the frames filmed from the release (run/camera.hpp)
void Extract::camera() {
  auto& t = sub(root, "camera");
  auto& c = s.camera;
  c.enabled = flag_at(t, "camera.enabled");
  c.fps = number_at(t, "camera.fps");
  c.start_s = number_at(t, "camera.start_s");
  if (auto v = t["end_s"].value<double>()) c.end_s = *v;
  c.side = text_at(t, "camera.view") == "side";
  c.wall_y_min = text_at(t, "camera.wall") == "y_min";
  c.whole_width = text_at(t, "camera.depth") == "width";
  if (auto v = t["depth_m"].value<double>()) c.depth_m = *v;
  c.cell_m = number_at(t, "camera.cell_m");
  if (auto v = t["h_max_m"].value<double>()) c.h_max_m = *v;
  if (auto* a = t["stations_s_m"].as_array()) {
    c.stations_s_m = numbers_of(*a);
    if (c.stations_s_m.size() > 1000)
      error(*a, "camera.stations_s_m has {} stations; at most 1000", c.stations_s_m.size());
  } else {
    c.stations_s_m = default_numbers("camera.stations_s_m");
  }
  if (auto v = t["front_gap_m"].value<double>()) c.front_gap_m = *v;
  c.forces = flag_at(t, "camera.forces");
  c.dead_zone_speed_mps = number_at(t, "camera.dead_zone_speed_mps");
  c.dead_zone_s_min_m = number_at(t, "camera.dead_zone_s_min_m");
  c.dead_zone_s_max_m = number_at(t, "camera.dead_zone_s_max_m");
  c.dead_zone_hold_s = number_at(t, "camera.dead_zone_hold_s");
}

}  // namespace talus::extract_detail
