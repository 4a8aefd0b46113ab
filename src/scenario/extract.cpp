#include "scenario/extract.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "core/error.hpp"
#include "io/particle_csv.hpp"
#include "scenario/schema.hpp"

namespace talus {
namespace {

Vec3 vec3_of(const toml::node* n, Vec3 def = {}) {
  if (!n || !n->is_array() || n->as_array()->size() != 3) return def;
  const auto& a = *n->as_array();
  return {a[0].value<double>().value_or(0), a[1].value<double>().value_or(0),
          a[2].value<double>().value_or(0)};
}

// Reads a value, writing the default into the table when absent so `resolved` shows it.
template <class T>
T get_or(toml::table& t, const char* key, T def) {
  if (auto* n = t.get(key)) return n->value<T>().value_or(def);
  t.insert(key, def);
  return def;
}
// A key by its declared path ("run.settle_max_s", "insert[].seed": named once, as the schema
// names it): its value in `t`, the table the path's last part is in, or the schema's default,
// written into `t` so that `resolved` shows what ran.
std::string leaf_of(const std::string& path) { return path.substr(path.rfind('.') == std::string::npos ? 0 : path.rfind('.') + 1); }
double number_at(toml::table& t, const std::string& path) { return get_or(t, leaf_of(path).c_str(), default_number(path)); }
std::string text_at(toml::table& t, const std::string& path) { return get_or(t, leaf_of(path).c_str(), default_string(path)); }
bool flag_at(toml::table& t, const std::string& path) { return get_or(t, leaf_of(path).c_str(), default_bool(path)); }
std::int64_t integer_at(toml::table& t, const std::string& path) {
  return get_or(t, leaf_of(path).c_str(), static_cast<std::int64_t>(default_number(path)));
}
Vec3 vec_or(toml::table& t, const char* key, Vec3 def) {
  if (auto* n = t.get(key)) return vec3_of(n, def);
  t.insert(key, toml::array{def.x, def.y, def.z});
  return def;
}
toml::table& sub(toml::table& t, const char* key) {
  if (!t.contains(key)) t.insert(key, toml::table{});
  return *t.get(key)->as_table();
}

// extract(): the validated TOML into the structs, one section of the file per method, every
// problem appended to `errors`, every default written into the table (so `resolved` is what
// ran).
class Extract {
 public:
  Extract(toml::table& root_, const std::string& file_, std::vector<std::string>& errors_, const Checker& ck_)
      : root(root_), file(file_), errors(errors_), ck(ck_) {
    s.file = file;
  }

  // time, run and physics: the step, the protocol and its thresholds, gravity, the contact law
  void time_run_physics() {
    s.title = text_at(root, "title");
    auto& time = sub(root, "time");
    s.dt_s = number_at(time, "time.dt_s");
    {
      auto& r = sub(root, "run");
      s.run.flume = text_at(r, "run.mode") == "flume";
      if (s.run.flume) {
        s.run.settle_ke_per_particle_j = number_at(r, "run.settle_ke_per_particle_j");
        s.run.settle_max_s = number_at(r, "run.settle_max_s");
        s.run.rest_ke_per_particle_j = number_at(r, "run.rest_ke_per_particle_j");
        s.run.rest_duration_s = number_at(r, "run.rest_duration_s");
        s.run.max_time_s = number_at(r, "run.max_time_s");
        s.run.check_interval_s = number_at(r, "run.check_interval_s");
      }
  }
  s.end_time_s = time["end_time_s"].value_or(0.0);
  if (!s.run.flume && !time.contains("end_time_s"))
    errors.push_back(fmt::format("error: {}: missing required key 'time.end_time_s' (Simulated time to run), or "
                                 "set run.mode = \"flume\" to run until at rest", ck.where(time)));
  s.output_interval_s = get_or(time, "output_interval_s", s.run.flume ? 0.05 : s.end_time_s / 20.0);
  if (auto v = time["expected_max_speed_mps"].value<double>()) s.expected_max_speed_mps = *v;
  auto& phys = sub(root, "physics");
  s.gravity_mps2 = vec_or(phys, "gravity_mps2", default_vec3("physics.gravity_mps2"));
  s.contact_model = text_at(phys, "physics.contact_model");
  s.tangential = text_at(phys, "physics.tangential");
  if (s.contact_model == "linear")
    s.linear_stiffness_length_m = number_at(phys, "physics.linear_stiffness_length_m");
  }

  // [flume]: the paper's apparatus, checked for a release box that fits the slope
  void flume() {
    if (auto* fl = root["flume"].as_table()) {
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
      const double th = f.slope_angle_deg * 3.14159265358979323846 / 180.0;
      if (f.box_length_m > f.slope_length_m)
        errors.push_back(fmt::format("error: {}: flume.box_length_m = {:g} m is longer than the slope "
                                     "(slope_length_m = {:g} m)", ck.where(t), f.box_length_m, f.slope_length_m));
      else if (f.box_foot_height_m >= 0.0 && f.box_foot_height_m / std::sin(th) + f.box_length_m > f.slope_length_m + 1e-12)
        errors.push_back(fmt::format(
            "error: {}: flume.box_foot_height_m = {:g} m puts the release box beyond the top of the "
            "slope: at θ = {:g}° it must be at most {:.4g} m (slope_length_m − box_length_m, times sin θ)",
            ck.where(*t.get("box_foot_height_m")), f.box_foot_height_m, f.slope_angle_deg,
            (f.slope_length_m - f.box_length_m) * std::sin(th)));
      s.flume = f;
  }
  }

  // the domain (the flume's box by default), the skin, the overlap limit, the output switches
  void domain_and_limits() {
    if (!root.contains("domain")) {
      if (!s.flume) {
        errors.push_back(fmt::format("error: {}: missing required key 'domain' (Axis-aligned simulation "
                                     "box), or give a [flume], which defines it", file));
      } else {
        const Flume fl = make_flume(*s.flume);
        toml::table d;
        d.insert("min_m", toml::array{fl.domain_min_m.x, fl.domain_min_m.y, fl.domain_min_m.z});
        d.insert("max_m", toml::array{fl.domain_max_m.x, fl.domain_max_m.y, fl.domain_max_m.z});
        root.insert("domain", d);
      }
  }
  auto& dom = sub(root, "domain");
  s.domain_min_m = vec3_of(dom.get("min_m"));
  s.domain_max_m = vec3_of(dom.get("max_m"));
  if (dom.contains("min_m") && dom.contains("max_m") &&
      !(s.domain_min_m.x < s.domain_max_m.x && s.domain_min_m.y < s.domain_max_m.y &&
        s.domain_min_m.z < s.domain_max_m.z))
    errors.push_back(fmt::format("error: {}: domain.min_m must be below domain.max_m in x, y and z",
                                 ck.where(*dom.get("max_m"))));
  auto& nb = sub(root, "neighbor");
  if (auto v = nb["skin_m"].value<double>()) s.skin_m = *v;
  s.max_overlap_ratio = number_at(sub(root, "limits"), "limits.max_overlap_ratio");
  {
    auto& c = sub(root, "checkpoint");
    if (auto v = c["every_s"].value<double>()) s.checkpoint.every_s = *v;
    s.checkpoint.every_wall_s = number_at(c, "checkpoint.every_wall_s");
    s.checkpoint.keep = static_cast<int>(integer_at(c, "checkpoint.keep"));
  }
  s.write_vtk = flag_at(sub(root, "output"), "output.vtk");
  s.write_contact_forces = flag_at(sub(root, "output"), "output.contact_forces");
  }

  // materials: elastic constants and density
  void materials() {
    if (auto* mats = root["materials"].as_table())
      for (auto& [k, n] : *mats) {
        auto* t = n.as_table();
        if (!t) continue;
        MaterialDef m;
        m.name = std::string(k.str());
        m.youngs_modulus_pa = (*t)["youngs_modulus_pa"].value_or(0.0);
        m.poisson_ratio = (*t)["poisson_ratio"].value_or(0.0);
        if (auto d = (*t)["density_kgpm3"].value<double>()) m.density_kgpm3 = *d;
        s.materials.push_back(m);
      }
  }

  // pairs: restitution, friction and rolling friction per pair of materials
  void pairs() {
    if (auto* pairs = root["pairs"].as_array())
      for (std::size_t i = 0; i < pairs->size(); ++i) {
        auto* t = (*pairs)[i].as_table();
        if (!t) continue;
        PairDef p;
        const std::string path = fmt::format("pairs[{}]", i);
        if (auto* m = (*t)["materials"].as_array()) {
          if (m->size() != 2) {
            errors.push_back(fmt::format("error: {}: {}.materials must name exactly two materials",
                                         ck.where(*m), path));
          } else {
            p.a = (*m)[0].value_or(std::string{});
            p.b = (*m)[1].value_or(std::string{});
            check_material(&(*m)[0], path + ".materials[0]");
            check_material(&(*m)[1], path + ".materials[1]");
          }
        }
        p.restitution = (*t)["restitution"].value_or(0.5);
        p.friction = (*t)["friction"].value_or(0.5);
        p.rolling_friction = number_at(*t, "pairs[].rolling_friction");
        s.pairs.push_back(p);
      }
  }

  // walls: planes and rectangles
  void walls() {
    if (auto* walls = root["walls"].as_array())
      for (std::size_t i = 0; i < walls->size(); ++i) {
        auto* t = (*walls)[i].as_table();
        if (!t) continue;
        WallDef w;
        const std::string path = fmt::format("walls[{}]", i);
        w.where = ck.where(*t);
        w.type = (*t)["type"].value_or(std::string{});
        w.name = get_or<std::string>(*t, "name", fmt::format("wall{}", i));
        w.material = (*t)["material"].value_or(std::string{});
        check_material(t->get("material"), path + ".material");
        if (auto r = (*t)["remove_at_s"].value<double>()) {
          w.remove_at_s = *r;
          w.removable = true;
        }
        auto need = [&](const char* key) {
          if (!t->contains(key)) {
            errors.push_back(fmt::format("error: {}: {} of type \"{}\" needs '{}'", w.where, path, w.type, key));
            return false;
          }
          return true;
        };
        if (w.type == "plane") {
          if (need("point_m") && need("normal")) {
            w.point_m = vec3_of(t->get("point_m"));
            w.normal = vec3_of(t->get("normal"));
            if (norm(w.normal) < 1e-12)
              errors.push_back(fmt::format("error: {}: {}.normal = {} must not be zero",
                                           ck.where(*t->get("normal")), path, node_text(*t->get("normal"))));
          }
        } else if (w.type == "rectangle") {
          if (need("origin_m") && need("edge1_m") && need("edge2_m")) {
            w.origin_m = vec3_of(t->get("origin_m"));
            w.edge1_m = vec3_of(t->get("edge1_m"));
            w.edge2_m = vec3_of(t->get("edge2_m"));
            const double l1 = norm(w.edge1_m), l2 = norm(w.edge2_m);
            if (l1 < 1e-12 || l2 < 1e-12 || std::fabs(dot(w.edge1_m, w.edge2_m)) > 1e-9 * l1 * l2)
              errors.push_back(fmt::format(
                  "error: {}: {}.edge1_m and edge2_m must be non-zero and orthogonal", w.where, path));
          }
        }
        s.walls.push_back(w);
      }
  }

  // meshes: STL walls, their placement and motion
  void meshes() {
    if (auto* ms = root["meshes"].as_array())
      for (std::size_t i = 0; i < ms->size(); ++i) {
        auto* t = (*ms)[i].as_table();
        if (!t) continue;
        MeshDef m;
        const std::string path = fmt::format("meshes[{}]", i);
        m.where = ck.where(*t);
        namespace fs = std::filesystem;
        fs::path fp((*t)["file"].value_or(std::string{}));
        m.name = get_or<std::string>(*t, "name", fp.stem().string());
        m.file = relative_to_source(t->get("file"), file, fp.string());
        m.material = (*t)["material"].value_or(std::string{});
        check_material(t->get("material"), path + ".material");
        m.scale = number_at(*t, "meshes[].scale");
        m.rotate_deg = vec_or(*t, "rotate_deg", {});
        m.translate_m = vec_or(*t, "translate_m", {});
        m.velocity_mps = vec_or(*t, "velocity_mps", {});
        if (auto r = (*t)["remove_at_s"].value<double>()) m.remove_at_s = *r;
        const bool rate = t->contains("angular_velocity_degps"), table = t->contains("angle_table");
        if (rate || table) {
          if (rate && table)
            errors.push_back(fmt::format("error: {}: {} needs one of angular_velocity_degps and angle_table, not both", m.where, path));
          if (!t->contains("rotation_axis_point_m") || !t->contains("rotation_axis"))
            errors.push_back(fmt::format("error: {}: {} rotates and needs rotation_axis_point_m and rotation_axis", m.where, path));
          m.axis_point_m = vec3_of(t->get("rotation_axis_point_m"));
          m.axis = vec3_of(t->get("rotation_axis"));
          if (t->contains("rotation_axis") && norm(m.axis) < 1e-12)
            errors.push_back(fmt::format("error: {}: {}.rotation_axis must not be zero", ck.where(*t->get("rotation_axis")), path));
          if (rate) {
            const double w = (*t)["angular_velocity_degps"].value_or(0.0);
            const double t0 = number_at(*t, "meshes[].rotation_start_s");
            const double t1 = (*t)["rotation_end_s"].value_or(1e9);
            if (!(t1 > t0))
              errors.push_back(fmt::format("error: {}: {}.rotation_end_s must be after rotation_start_s", m.where, path));
            m.table_t_s = {t0, t1};
            m.table_angle_deg = {0.0, w * (t1 - t0)};
          } else {
            auto* a = (*t)["angle_table"].as_array();
            std::vector<double> v;
            for (auto& e : *a) v.push_back(e.value_or(0.0));
            bool ok = v.size() >= 4 && v.size() % 2 == 0;
            for (std::size_t q = 2; ok && q < v.size(); q += 2) ok = v[q] > v[q - 2];
            if (!ok)
              errors.push_back(fmt::format("error: {}: {}.angle_table must be pairs t, angle (at least two, "
                                           "times increasing), got {} numbers", ck.where(*a), path, v.size()));
            for (std::size_t q = 0; q + 1 < v.size(); q += 2) {
              m.table_t_s.push_back(v[q]);
              m.table_angle_deg.push_back(v[q + 1]);
            }
          }
        } else {
          for (const char* k : {"rotation_axis_point_m", "rotation_axis", "rotation_start_s", "rotation_end_s"})
            if (t->contains(k))
              errors.push_back(fmt::format("error: {}: {}.{} has no effect without angular_velocity_degps or "
                                           "angle_table", ck.where(*t->get(k)), path, k));
        }
        s.meshes.push_back(m);
      }
  }

  // analysis.flow_direction: a straight flow line through the toe, across the whole domain in
  // plan view, and (unless given) the band across it as wide as the domain.
  void direction_flow_line(const toml::table& an) {
    auto& a = s.analysis;
    const toml::node& node = *an.get("flow_direction");
    if (an.contains("flow_line_m"))
      errors.push_back(fmt::format("error: {}: give analysis.flow_direction or analysis.flow_line_m, not both",
                                   ck.where(node)));
    const Vec3 d = vec3_of(&node);
    const double plan = std::hypot(d.x, d.y);
    if (!(plan > 0.0) || !std::isfinite(plan)) {
      errors.push_back(fmt::format("error: {}: analysis.flow_direction = [{}, {}, {}] has no horizontal part: "
                                   "give the downstream direction in plan view (x, y)",
                                   ck.where(node), d.x, d.y, d.z));
      return;
    }
    if (!an.contains("toe_m")) {
      errors.push_back(fmt::format("error: {}: analysis.flow_direction needs analysis.toe_m, the point runout is "
                                   "measured from", ck.where(node)));
      return;
    }
    a.toe_m = vec3_of(an.get("toe_m"));
    a.terrain = an["terrain"].value_or(std::string{});
    const bool known = std::any_of(s.meshes.begin(), s.meshes.end(), [&](const MeshDef& m) { return m.name == a.terrain; });
    if (!a.terrain.empty() && !known)
      errors.push_back(fmt::format("error: {}: analysis.terrain = \"{}\" is not the name of a [[meshes]] entry",
                                   ck.where(*an.get("terrain")), a.terrain));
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
  void analysis() {
    {
      auto& an = sub(root, "analysis");
      auto& a = s.analysis;
      a.bin_m = number_at(an, "analysis.bin_m");
      a.layers_threshold = number_at(an, "analysis.layers_threshold");
      a.rest_speed_mps = number_at(an, "analysis.rest_speed_mps");
      if (auto w = an["width_m"].value<double>()) a.width_m = *w;
      if (an.contains("flow_direction")) direction_flow_line(an);
      else if (auto* fl = an["flow_line_m"].as_array()) {
        std::vector<double> v;
        for (auto& e : *fl) v.push_back(e.value_or(0.0));
        if (v.size() < 6 || v.size() % 3 != 0)
          errors.push_back(fmt::format("error: {}: analysis.flow_line_m must be points x, y, z (at least two): a "
                                       "multiple of 3 numbers, got {}", ck.where(*fl), v.size()));
        for (std::size_t q = 0; q + 2 < v.size(); q += 3) a.flow_line_m.push_back({v[q], v[q + 1], v[q + 2]});
        if (!an.contains("toe_m"))
          errors.push_back(fmt::format("error: {}: analysis.flow_line_m needs analysis.toe_m, the point runout "
                                       "is measured from", ck.where(*fl)));
        a.toe_m = vec3_of(an.get("toe_m"));
        a.terrain = an["terrain"].value_or(std::string{});
        if (!a.width_m)
          errors.push_back(fmt::format("error: {}: analysis.flow_line_m needs analysis.width_m, the width of the "
                                       "band analysed across the flow", ck.where(*fl)));
        const bool known = std::any_of(s.meshes.begin(), s.meshes.end(), [&](const MeshDef& m) { return m.name == a.terrain; });
        if (!a.terrain.empty() && !known)
          errors.push_back(fmt::format("error: {}: analysis.terrain = \"{}\" is not the name of a [[meshes]] entry",
                                       ck.where(*an.get("terrain")), a.terrain));
      }
      a.enabled = s.flume.has_value() || !a.flow_line_m.empty();
  }
  }

  // camera: the frames filmed from the release (run/camera.hpp)
  void camera() {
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
      for (auto& e : *a) c.stations_s_m.push_back(e.value_or(0.0));
    } else {
      c.stations_s_m = default_numbers("camera.stations_s_m");
    }
    if (auto v = t["front_gap_m"].value<double>()) c.front_gap_m = *v;
    c.forces = flag_at(t, "camera.forces");
    c.dead_zone_speed_mps = number_at(t, "camera.dead_zone_speed_mps");
    c.dead_zone_s_min_m = number_at(t, "camera.dead_zone_s_min_m");
    c.dead_zone_s_max_m = number_at(t, "camera.dead_zone_s_max_m");
    c.dead_zone_hold_s = number_at(t, "camera.dead_zone_hold_s");
    if (!c.enabled) return;
    if (!s.flume)
      errors.push_back(fmt::format("error: {}: camera.enabled = true needs [flume]: the camera films from the release "
                                   "through the flume's side wall, in the flume's coordinates", ck.where(*t.get("enabled"))));
    if (c.end_s && *c.end_s < c.start_s)
      errors.push_back(fmt::format("error: {}: camera.end_s = {} is before camera.start_s = {}", ck.where(*t.get("end_s")),
                                   *c.end_s, c.start_s));
    if (c.dead_zone_s_max_m <= c.dead_zone_s_min_m)
      errors.push_back(fmt::format("error: {}: camera.dead_zone_s_max_m must be above camera.dead_zone_s_min_m "
                                   "(they bound the stretch near the toe searched for a dead zone)",
                                   ck.where(t)));
    if (s.flume) {
      const double along = s.flume->slope_length_m + s.flume->floor_length_m;
      const double cells = (along / c.cell_m + 1.0) * (c.h_max_m.value_or(s.flume->side_wall_height_m) / c.cell_m + 1.0);
      if (!(cells <= 4e6))
        errors.push_back(fmt::format("error: {}: camera.cell_m = {} m makes {:.3g} cells over the flume; at most 4e6 "
                                     "(a few MB per frame): give a larger cell", ck.where(t), c.cell_m, cells));
    }
    if (c.stations_s_m.size() > 1000)
      errors.push_back(fmt::format("error: {}: camera.stations_s_m has {} stations; at most 1000", ck.where(t),
                                   c.stations_s_m.size()));
  }

  // particles: an explicit list or a CSV file
  void particles() {
    if (auto* parts = root["particles"].as_table()) {
      if (auto* list = (*parts)["list"].as_array())
        for (std::size_t i = 0; i < list->size(); ++i) {
          auto* t = (*list)[i].as_table();
          if (!t) continue;
          ParticleDef p;
          p.where = ck.where(*t);
          p.position_m = vec3_of(t->get("position_m"));
          p.velocity_mps = vec_or(*t, "velocity_mps", {});
          p.angular_velocity_radps = vec_or(*t, "angular_velocity_radps", {});
          p.radius_m = (*t)["radius_m"].value_or(0.0);
          p.material = (*t)["material"].value_or(std::string{});
          p.rotation_locked = flag_at(*t, "particles.list[].rotation_locked");
          check_material(t->get("material"), fmt::format("particles.list[{}].material", i));
          s.particles.push_back(p);
        }
      if (auto csv = (*parts)["csv"].value<std::string>()) {
        const std::string cp = relative_to_source(parts->get("csv"), file, *csv);
        try {
          for (const ParticleRow& r : read_particle_csv(cp, ck.where(*parts->get("csv")) + ": particles.csv")) {
            ParticleDef p;
            p.position_m = r.position_m, p.velocity_mps = r.velocity_mps, p.angular_velocity_radps = r.angular_velocity_radps;
            p.radius_m = r.radius_m, p.material = r.material, p.where = r.where;
            if (!has_material(p.material))
              errors.push_back(fmt::format("error: {}: material \"{}\" is not defined in {}", p.where,
                                           p.material, file));
            s.particles.push_back(p);
          }
        } catch (const InputError& e) {
          errors.insert(errors.end(), e.messages().begin(), e.messages().end());
        }
      }
  }
  }

  // clumps: rock shapes (an ellipsoid fit, a LIGGGHTS multisphere file, or spheres listed)
  void clumps() {
    if (auto* cl = root["clumps"].as_table())
      for (auto& [k, n] : *cl) {
        auto* t = n.as_table();
        if (!t) continue;
        ClumpDef c;
        c.axis_ratios = default_vec3("clumps.*.axis_ratios");
        c.name = std::string(k.str());
        const std::string path = "clumps." + c.name;
        c.where = ck.where(*t);
        c.shape = text_at(*t, "clumps.*.shape");
        c.mass_by_union = text_at(*t, "clumps.*.mass_rule") == "union";
        auto only_for = [&](const char* key, const char* shape) {
          if (t->contains(key) && c.shape != shape)
            errors.push_back(fmt::format("error: {}: {}.{} applies to shape = \"{}\" only (this "
                                         "template has shape = \"{}\")",
                                         ck.where(*t->get(key)), path, key, shape, c.shape));
        };
        only_for("axis_ratios", "ellipsoid");
        only_for("sphere_count", "ellipsoid");
        only_for("file", "multisphere");
        only_for("spheres", "spheres");
        if (c.shape == "ellipsoid") {
          if (auto* ar = (*t)["axis_ratios"].as_array()) {
            const bool ok = ar->size() == 3 && (*ar)[0].value_or(0.0) > 0 &&
                            (*ar)[0].value_or(0.0) >= (*ar)[1].value_or(0.0) &&
                            (*ar)[1].value_or(0.0) >= (*ar)[2].value_or(0.0) && (*ar)[2].value_or(0.0) > 0;
            if (!ok)
              errors.push_back(fmt::format("error: {}: {}.axis_ratios = {} must be three numbers a >= b "
                                           ">= c > 0", ck.where(*ar), path, node_text(*ar)));
            else
              c.axis_ratios = {(*ar)[0].value_or(0.0), (*ar)[1].value_or(0.0), (*ar)[2].value_or(0.0)};
          }
          c.sphere_count = static_cast<int>(integer_at(*t, "clumps.*.sphere_count"));
          if (!t->contains("axis_ratios"))
            t->insert("axis_ratios", toml::array{c.axis_ratios.x, c.axis_ratios.y, c.axis_ratios.z});
          if (!t->contains("sphere_count")) t->insert("sphere_count", c.sphere_count);
        } else if (c.shape == "multisphere") {
          if (auto f = (*t)["file"].value<std::string>()) {
            c.file = relative_to_source(t->get("file"), file, *f);
          } else {
            errors.push_back(fmt::format("error: {}: {} has shape = \"multisphere\" and needs 'file'", c.where, path));
          }
        } else {
          if (auto* sp = (*t)["spheres"].as_array()) {
            for (auto& e : *sp) c.spheres.push_back(e.value_or(0.0));
            bool ok = !c.spheres.empty() && c.spheres.size() % 4 == 0;
            for (std::size_t q = 3; ok && q < c.spheres.size(); q += 4) ok = c.spheres[q] > 0;
            if (!ok)
              errors.push_back(fmt::format("error: {}: {}.spheres must list x, y, z, r (r > 0) for each "
                                           "sphere: a multiple of 4 numbers, got {}",
                                           ck.where(*sp), path, c.spheres.size()));
          } else {
            errors.push_back(fmt::format("error: {}: {} has shape = \"spheres\" and needs 'spheres'", c.where, path));
          }
        }
        if (!t->contains("shape")) t->insert("shape", c.shape);
        if (!t->contains("mass_rule")) t->insert("mass_rule", c.mass_by_union ? "union" : "ellipsoid");
        s.clumps.push_back(c);
      }
  }

  // insert: random insertion of spheres or clump classes into a box
  // An insertion's region: the flume's release box, an axis-aligned box, or an oriented one
  // (corner and three edges).
  void insert_region(toml::table& tt, InsertDef& d, const std::string& path) {
    toml::table* t = &tt;
    const bool aabb = t->contains("region_min_m") || t->contains("region_max_m");
    const bool oriented = t->contains("corner_m") || t->contains("edges_m");
    const bool named = t->contains("region");
    if (named) {
      d.release_box = true;
      if (aabb || oriented)
        errors.push_back(fmt::format("error: {}: {} has region = \"release_box\" and a box; give one", d.where, path));
      if (!s.flume)
        errors.push_back(fmt::format("error: {}: {}.region = \"release_box\" needs a [flume]", ck.where(*t->get("region")), path));
    } else if (aabb == oriented) {
      errors.push_back(fmt::format("error: {}: {} needs a region: either region_min_m and "
                                   "region_max_m, or corner_m and edges_m", d.where, path));
    } else if (aabb) {
      const Vec3 lo = vec3_of(t->get("region_min_m")), hi = vec3_of(t->get("region_max_m"));
      if (!(t->contains("region_min_m") && t->contains("region_max_m")) ||
          !(lo.x < hi.x && lo.y < hi.y && lo.z < hi.z))
        errors.push_back(fmt::format("error: {}: {}.region_min_m must be below region_max_m "
                                     "in x, y and z", d.where, path));
      d.corner_m = lo;
      d.edges_m[0] = {hi.x - lo.x, 0, 0};
      d.edges_m[1] = {0, hi.y - lo.y, 0};
      d.edges_m[2] = {0, 0, hi.z - lo.z};
    } else {
      d.corner_m = vec3_of(t->get("corner_m"));
      const auto* e = (*t)["edges_m"].as_array();
      if (!t->contains("corner_m") || !e || e->size() != 9) {
        errors.push_back(fmt::format("error: {}: {}.edges_m must be 9 numbers (three edge "
                                     "vectors) with corner_m", d.where, path));
      } else {
        for (int k = 0; k < 3; ++k)
          d.edges_m[k] = {(*e)[3 * k].value_or(0.0), (*e)[3 * k + 1].value_or(0.0),
                          (*e)[3 * k + 2].value_or(0.0)};
      }
    }
  }

  // How many (count or mass) and what sizes: clump classes by size or mass, or sphere radii
  // (one, a list with fractions, or a uniform range).
  void insert_sizes(toml::table& tt, InsertDef& d, const std::string& path) {
    toml::table* t = &tt;
    if (auto c = (*t)["count"].value<std::int64_t>()) d.count = *c;
    if (auto m = (*t)["mass_kg"].value<double>()) d.mass_kg = *m;
    if (d.count.has_value() == d.mass_kg.has_value())
      errors.push_back(fmt::format("error: {}: {} needs exactly one of 'count' and 'mass_kg'", d.where, path));
    const int nspec = (t->contains("radius_m") ? 1 : 0) + (t->contains("radii_m") ? 1 : 0) +
                      ((t->contains("radius_min_m") || t->contains("radius_max_m")) ? 1 : 0);
    auto read_list = [&](const char* key, std::vector<double>& out) {
      if (auto* a = (*t)[key].as_array()) {
        for (auto& e : *a) {
          const double v = e.value_or(0.0);
          if (!(v > 0)) errors.push_back(fmt::format("error: {}: {}.{}: every entry must be > 0", ck.where(e), path, key));
          out.push_back(v);
        }
        if (out.empty()) errors.push_back(fmt::format("error: {}: {}.{} is empty", ck.where(*a), path, key));
      }
    };
    auto read_fractions = [&](std::size_t n, const char* what) {
      if (auto* fr = (*t)["fractions"].as_array()) {
        for (auto& e : *fr) {
          const double f = e.value_or(-1.0);
          if (!(f >= 0)) errors.push_back(fmt::format("error: {}: {}.fractions: every fraction must be >= 0", ck.where(e), path));
          d.fractions.push_back(f);
        }
        if (d.fractions.size() != n)
          errors.push_back(fmt::format("error: {}: {}.fractions has {} entries but {} has {}",
                                       ck.where(*fr), path, d.fractions.size(), what, n));
      } else {
        d.fractions.assign(n, 1.0);
      }
    };
    if (auto c = (*t)["clump"].value<std::string>()) {
      d.clump = *c;
      if (!std::any_of(s.clumps.begin(), s.clumps.end(), [&](const ClumpDef& q) { return q.name == *c; })) {
        std::string known;
        for (auto& q : s.clumps) known += " '" + q.name + "'";
        errors.push_back(fmt::format("error: {}: {}.clump = \"{}\" is not a defined clump template "
                                     "(defined:{})", ck.where(*t->get("clump")), path, *c, known.empty() ? " none" : known));
      }
      if (nspec != 0)
        errors.push_back(fmt::format("error: {}: {} inserts clumps: give their sizes with class_sizes_m or "
                                     "class_masses_kg, not radius keys", d.where, path));
      if (t->contains("class_sizes_m") && t->contains("class_masses_kg"))
        errors.push_back(fmt::format("error: {}: {} needs one of class_sizes_m and class_masses_kg, not both", d.where, path));
      read_list("class_sizes_m", d.class_sizes_m);
      read_list("class_masses_kg", d.class_masses_kg);
      if (d.class_sizes_m.empty() && d.class_masses_kg.empty()) {
        d.class_sizes_m = default_numbers("insert[].class_sizes_m");
        toml::array sizes;
        for (double v : d.class_sizes_m) sizes.push_back(v);
        t->insert("class_sizes_m", sizes);
      }
      const bool by_size = !d.class_sizes_m.empty();
      read_fractions(by_size ? d.class_sizes_m.size() : d.class_masses_kg.size(),
                     by_size ? "class_sizes_m" : "class_masses_kg");
      d.random_orientation = text_at(*t, "insert[].orientation") == "random";
    } else if (t->contains("class_sizes_m") || t->contains("class_masses_kg") || t->contains("orientation")) {
      errors.push_back(fmt::format("error: {}: {}: class_sizes_m, class_masses_kg and orientation are for "
                                   "clumps; set 'clump' to a template name", d.where, path));
    } else if (nspec != 1) {
      errors.push_back(fmt::format("error: {}: {} needs exactly one radius specification: "
                                   "radius_m, radii_m (+ fractions), or radius_min_m and radius_max_m",
                                   d.where, path));
    } else if (auto r = (*t)["radius_m"].value<double>()) {
      d.radii_m = {*r};
      d.fractions = {1.0};
    } else if (auto* rs = (*t)["radii_m"].as_array()) {
      for (auto& e : *rs) {
        const double rad = e.value_or(0.0);
        if (!(rad > 0)) errors.push_back(fmt::format("error: {}: {}.radii_m: every radius must be > 0 m", ck.where(e), path));
        d.radii_m.push_back(rad);
      }
      read_fractions(d.radii_m.size(), "radii_m");
      if (d.radii_m.empty())
        errors.push_back(fmt::format("error: {}: {}.radii_m is empty", ck.where(*rs), path));
    } else {
      auto lo = (*t)["radius_min_m"].value<double>(), hi = (*t)["radius_max_m"].value<double>();
      if (!lo || !hi || *lo > *hi)
        errors.push_back(fmt::format("error: {}: {} needs radius_min_m <= radius_max_m", d.where, path));
      else {
        d.radius_min_m = *lo;
        d.radius_max_m = *hi;
      }
    }
  }

  void inserts() {
    if (auto* ins = root["insert"].as_array())
      for (std::size_t i = 0; i < ins->size(); ++i) {
        auto* t = (*ins)[i].as_table();
        if (!t) continue;
        InsertDef d;
        const std::string path = fmt::format("insert[{}]", i);
        d.where = ck.where(*t);
        d.material = (*t)["material"].value_or(std::string{});
        check_material(t->get("material"), path + ".material");
        insert_region(*t, d, path);
        insert_sizes(*t, d, path);
        d.fractions_by_mass = text_at(*t, "insert[].fraction_basis") == "mass";
        d.velocity_mps = vec_or(*t, "velocity_mps", {});
        d.seed = static_cast<std::uint64_t>(integer_at(*t, "insert[].seed"));
        d.max_attempts = integer_at(*t, "insert[].max_attempts");
        s.inserts.push_back(d);
      }
  }

  // The flume's boards need a defined material (checked once materials are known).
  void flume_material() {
    if (s.flume) {
      if (auto* fl = root["flume"].as_table()) check_material(fl->get("material"), "flume.material");
  }
  }

  bool has_material(const std::string& name) const {
    return std::any_of(s.materials.begin(), s.materials.end(), [&](auto& m) { return m.name == name; });
  }
  void check_material(const toml::node* n, const std::string& path) {
    if (!n || !n->is_string()) return;
    const std::string name = n->as_string()->get();
    if (!has_material(name)) {
      std::string known;
      for (auto& m : s.materials) known += " '" + m.name + "'";
      errors.push_back(fmt::format("error: {}: {} = \"{}\" is not a defined material (defined:{})",
                                   ck.where(*n), path, name, known.empty() ? " none" : known));
    }
  }

  toml::table& root;
  const std::string& file;
  std::vector<std::string>& errors;
  const Checker& ck;
  Scenario s;
};

}  // namespace

Scenario extract(toml::table& root, const std::string& file, std::vector<std::string>& errors,
                 const Checker& ck) {
  Extract x(root, file, errors, ck);
  x.time_run_physics();
  x.flume();
  x.domain_and_limits();
  x.materials();
  x.pairs();
  x.walls();
  x.meshes();
  x.flume_material();
  x.analysis();
  x.camera();
  x.particles();
  x.clumps();
  x.inserts();
  return std::move(x.s);
}

}  // namespace talus
