#include "scenario/cross_check.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <numbers>

#include "scenario/validate.hpp"

namespace talus {
namespace {

// The tables of an array of tables, in order (the schema has checked they are tables).
std::vector<const toml::table*> tables_of(const toml::node* n) {
  std::vector<const toml::table*> out;
  if (const auto* a = n ? n->as_array() : nullptr)
    for (const auto& e : *a)
      if (const auto* t = e.as_table()) out.push_back(t);
  return out;
}

class CrossCheck {
 public:
  CrossCheck(const Scenario& s_, std::vector<std::string>& errors_) : s(s_), errors(errors_), ck(s_.file) {}

  // time.end_time_s unless the flume protocol ends the run; a domain unless a flume gives it
  void required() {
    const toml::node* time = s.resolved.get("time");
    if (!s.run.flume && !(time && time->as_table() && time->as_table()->contains("end_time_s")))
      errors.push_back(fmt::format("error: {}: missing required key 'time.end_time_s' (Simulated time to run), or "
                                   "set run.mode = \"flume\" to run until at rest", time ? ck.where(*time) : s.file));
    const auto* dom = s.resolved["domain"].as_table();
    if (!dom && !s.flume)
      errors.push_back(fmt::format("error: {}: missing required key 'domain' (Axis-aligned simulation box), or give "
                                   "a [flume], which defines it", s.file));
    if (dom && dom->contains("min_m") && dom->contains("max_m") &&
        !(s.domain_min_m.x < s.domain_max_m.x && s.domain_min_m.y < s.domain_max_m.y &&
          s.domain_min_m.z < s.domain_max_m.z))
      error(*dom->get("max_m"), "domain.min_m must be below domain.max_m in x, y and z");
  }

  // the release box on the slope
  void flume() {
    if (!s.flume) return;
    const FlumeSpec& f = *s.flume;
    const toml::table& t = *s.resolved["flume"].as_table();
    const double th = f.slope_angle_deg * std::numbers::pi / 180.0;
    if (f.box_length_m > f.slope_length_m)
      error(t, "flume.box_length_m = {:g} m is longer than the slope (slope_length_m = {:g} m)", f.box_length_m,
            f.slope_length_m);
    else if (f.box_foot_height_m >= 0.0 && f.box_foot_height_m / std::sin(th) + f.box_length_m > f.slope_length_m + 1e-12)
      error(*t.get("box_foot_height_m"),
            "flume.box_foot_height_m = {:g} m puts the release box beyond the top of the slope: at θ = {:g}° it must "
            "be at most {:.4g} m (slope_length_m − box_length_m, times sin θ)",
            f.box_foot_height_m, f.slope_angle_deg, (f.slope_length_m - f.box_length_m) * std::sin(th));
  }

  // every material named anywhere is defined in [materials]
  void material_names() {
    for (const auto& [i, t] : indexed(s.resolved.get("pairs")))
      if (const auto* m = (*t)["materials"].as_array(); m && m->size() == 2) {
        material(m->get(0), fmt::format("pairs[{}].materials[0]", i));
        material(m->get(1), fmt::format("pairs[{}].materials[1]", i));
      }
    for (const auto& [i, t] : indexed(s.resolved.get("walls"))) material(t->get("material"), fmt::format("walls[{}].material", i));
    for (const auto& [i, t] : indexed(s.resolved.get("meshes"))) material(t->get("material"), fmt::format("meshes[{}].material", i));
    if (s.flume) material(s.resolved["flume"]["material"].node(), "flume.material");
    for (const auto& [i, t] : indexed(s.resolved["particles"]["list"].node()))
      material(t->get("material"), fmt::format("particles.list[{}].material", i));
    for (const ParticleDef& p : s.particles)
      if (p.from_csv && !has_material(p.material))
        errors.push_back(fmt::format("error: {}: material \"{}\" is not defined in {}", p.where, p.material, s.file));
    for (const auto& [i, t] : indexed(s.resolved.get("insert"))) material(t->get("material"), fmt::format("insert[{}].material", i));
  }

  // a pair's rolling keys belong to the rolling model that reads them (set away from their
  // defaults under another model, they would do nothing)
  void rolling_keys() {
    const bool dashpot = s.rolling_model == "epsd" || s.rolling_model == "epsd3";
    const double stiffness_default = default_number("pairs[].rolling_stiffness");
    for (const auto& [i, t] : indexed(s.resolved.get("pairs"))) {
      if (i >= s.pairs.size()) break;
      const PairDef& p = s.pairs[i];
      if (const toml::node* n = t->get("rolling_damping"); n && p.rolling_damping != 0.0 && !dashpot)
        error(*n, "pairs[{}].rolling_damping is read by physics.rolling_model = \"epsd\" or \"epsd3\" only (this "
                  "scenario's is \"{}\"): remove it or choose one of those", i, s.rolling_model);
      if (const toml::node* n = t->get("rolling_stiffness");
          n && p.rolling_stiffness != stiffness_default && s.rolling_model != "epsd3")
        error(*n, "pairs[{}].rolling_stiffness is read by physics.rolling_model = \"epsd3\" only (this scenario's "
                  "is \"{}\"; epsd's factor is 2.25): remove it or choose epsd3", i, s.rolling_model);
    }
  }

  // the keys a wall's type needs, a rectangle's edges
  void walls() {
    for (const auto& entry : indexed(s.resolved.get("walls"))) {
      const std::size_t i = entry.first;  // not a structured binding: clang 14 cannot capture one
      const toml::table* t = entry.second;
      const WallDef& w = s.walls[i];
      auto need = [&](const char* key) {
        if (t->contains(key)) return true;
        errors.push_back(fmt::format("error: {}: walls[{}] of type \"{}\" needs '{}'", w.where, i, w.type, key));
        return false;
      };
      if (w.type == "plane") {
        if (need("point_m")) need("normal");
      } else if (w.type == "rectangle" && need("origin_m") && need("edge1_m") && need("edge2_m")) {
        const double l1 = norm(w.edge1_m), l2 = norm(w.edge2_m);
        if (l1 < 1e-12 || l2 < 1e-12 || std::fabs(dot(w.edge1_m, w.edge2_m)) > 1e-9 * l1 * l2)
          errors.push_back(fmt::format("error: {}: walls[{}].edge1_m and edge2_m must be non-zero and orthogonal",
                                       w.where, i));
      }
    }
  }

  // a mesh's motion: a rate or a table, with an axis; no rotation keys without a rotation
  void meshes() {
    for (const auto& [i, t] : indexed(s.resolved.get("meshes"))) {
      const MeshDef& m = s.meshes[i];
      const bool rate = t->contains("angular_velocity_degps"), table = t->contains("angle_table");
      if (rate && table)
        errors.push_back(fmt::format("error: {}: meshes[{}] needs one of angular_velocity_degps and angle_table, not both", m.where, i));
      if ((rate || table) && !(t->contains("rotation_axis_point_m") && t->contains("rotation_axis")))
        errors.push_back(fmt::format("error: {}: meshes[{}] rotates and needs rotation_axis_point_m and rotation_axis", m.where, i));
      if (rate && !(m.table_t_s[1] > m.table_t_s[0]))
        errors.push_back(fmt::format("error: {}: meshes[{}].rotation_end_s must be after rotation_start_s", m.where, i));
      if (!rate && !table)
        for (const char* k : {"rotation_axis_point_m", "rotation_axis", "rotation_start_s", "rotation_end_s"})
          if (t->contains(k))
            error(*t->get(k), "meshes[{}].{} has no effect without angular_velocity_degps or angle_table", i, k);
    }
  }

  // a flow line: one way of giving it, from a toe, over a terrain that is a mesh
  void analysis() {
    const toml::table& an = *s.resolved["analysis"].as_table();
    const auto& a = s.analysis;
    const toml::node* dir = an.get("flow_direction");
    const toml::node* line = an.get("flow_line_m");
    if (dir && line) error(*dir, "give analysis.flow_direction or analysis.flow_line_m, not both");
    if (dir && !a.flow_line_m.empty() && !an.contains("toe_m"))
      error(*dir, "analysis.flow_direction needs analysis.toe_m, the point runout is measured from");
    if (!dir && line) {
      if (!an.contains("toe_m")) error(*line, "analysis.flow_line_m needs analysis.toe_m, the point runout is measured from");
      if (!a.width_m)
        error(*line, "analysis.flow_line_m needs analysis.width_m, the width of the band analysed across the flow");
    }
    const bool known = std::any_of(s.meshes.begin(), s.meshes.end(), [&](const MeshDef& m) { return m.name == a.terrain; });
    if (!a.terrain.empty() && !known)
      error(*an.get("terrain"), "analysis.terrain = \"{}\" is not the name of a [[meshes]] entry", a.terrain);
  }

  // run.rest_rule = "deposit" watches the deposit: a [flume] or a flow line measures one
  void rest_rule() {
    if (!s.run.rest_by_deposit || s.analysis.enabled) return;
    error(*s.resolved["run"]["rest_rule"].node(), "run.rest_rule = \"deposit\" needs a deposit to watch: give a [flume], "
          "or [analysis] flow_line_m and toe_m; else rest_rule = \"energy\"");
  }

  // the camera films a flume, over a time span, a stretch near the toe, in a bounded grid
  void camera() {
    const auto& c = s.camera;
    if (!c.enabled) return;
    const toml::table& t = *s.resolved["camera"].as_table();
    if (!s.flume)
      error(*t.get("enabled"), "camera.enabled = true needs [flume]: the camera films from the release through the "
            "flume's side wall, in the flume's coordinates");
    if (c.end_s && *c.end_s < c.start_s) error(*t.get("end_s"), "camera.end_s = {} is before camera.start_s = {}", *c.end_s, c.start_s);
    if (c.dead_zone_s_max_m <= c.dead_zone_s_min_m)
      error(t, "camera.dead_zone_s_max_m must be above camera.dead_zone_s_min_m (they bound the stretch near the toe "
            "searched for a dead zone)");
    if (s.flume) {
      const double along = s.flume->slope_length_m + s.flume->floor_length_m;
      const double cells = (along / c.cell_m + 1.0) * (c.h_max_m.value_or(s.flume->side_wall_height_m) / c.cell_m + 1.0);
      if (!(cells <= 4e6))
        error(t, "camera.cell_m = {} m makes {:.3g} cells over the flume; at most 4e6 (a few MB per frame): give a "
              "larger cell", c.cell_m, cells);
    }
  }

  // a clump template's keys fit its shape, and the shape has what it needs
  void clumps() {
    const auto* cl = s.resolved["clumps"].as_table();
    if (!cl) return;
    std::size_t i = 0;
    for (const auto& [k, n] : *cl) {
      const auto* t = n.as_table();
      if (!t) continue;
      const ClumpDef& c = s.clumps[i++];
      const std::string path = "clumps." + c.name;
      auto only_for = [&](const char* key, std::initializer_list<const char*> shapes) {
        bool fits = false;
        std::string names;
        for (const char* sh : shapes) fits |= c.shape == sh, names += (names.empty() ? "\"" : " or \"") + std::string(sh) + "\"";
        if (t->contains(key) && !fits)
          error(*t->get(key), "{}.{} applies to shape = {} only (this template has shape = \"{}\")", path, key, names,
                c.shape);
      };
      only_for("axis_ratios", {"ellipsoid", "rounded_box"});
      only_for("sphere_count", {"ellipsoid", "rounded_box"});
      only_for("edge_radius_ratio", {"rounded_box"});
      only_for("file", {"multisphere"});
      only_for("spheres", {"spheres"});
      for (const char* key : {"file", "spheres"})
        if (c.shape == (key[0] == 'f' ? "multisphere" : "spheres") && !t->contains(key))
          errors.push_back(fmt::format("error: {}: {} has shape = \"{}\" and needs '{}'", c.where, path, c.shape, key));
    }
  }

  void inserts() {
    for (const auto& [i, t] : indexed(s.resolved.get("insert"))) {
      insert_region(*t, s.inserts[i], fmt::format("insert[{}]", i));
      insert_sizes(*t, s.inserts[i], fmt::format("insert[{}]", i));
    }
  }

 private:
  // One region: the flume's release box, an axis-aligned box or an oriented one.
  void insert_region(const toml::table& t, const InsertDef& d, const std::string& path) {
    const bool aabb = t.contains("region_min_m") || t.contains("region_max_m");
    const bool oriented = t.contains("corner_m") || t.contains("edges_m");
    if (d.release_box) {
      if (aabb || oriented)
        errors.push_back(fmt::format("error: {}: {} has region = \"release_box\" and a box; give one", d.where, path));
      if (!s.flume) error(*t.get("region"), "{}.region = \"release_box\" needs a [flume]", path);
    } else if (aabb == oriented) {
      errors.push_back(fmt::format("error: {}: {} needs a region: either region_min_m and region_max_m, or corner_m "
                                   "and edges_m", d.where, path));
    } else if (aabb) {
      // edges = max − min, positive exactly where min < max
      if (!(t.contains("region_min_m") && t.contains("region_max_m")) ||
          !(d.edges_m[0].x > 0 && d.edges_m[1].y > 0 && d.edges_m[2].z > 0))
        errors.push_back(fmt::format("error: {}: {}.region_min_m must be below region_max_m in x, y and z", d.where, path));
    } else if (const auto* e = t["edges_m"].as_array(); !t.contains("corner_m") || !e || e->size() != 9) {
      errors.push_back(fmt::format("error: {}: {}.edges_m must be 9 numbers (three edge vectors) with corner_m", d.where, path));
    }
  }

  // How many (count or mass) and one way of giving the sizes, matching fractions.
  void insert_sizes(const toml::table& t, const InsertDef& d, const std::string& path) {
    if (d.count.has_value() == d.mass_kg.has_value())
      errors.push_back(fmt::format("error: {}: {} needs exactly one of 'count' and 'mass_kg'", d.where, path));
    const int nspec = (t.contains("radius_m") ? 1 : 0) + (t.contains("radii_m") ? 1 : 0) +
                      ((t.contains("radius_min_m") || t.contains("radius_max_m")) ? 1 : 0);
    auto fractions_match = [&](std::size_t n, const char* what) {
      if (const auto* fr = t["fractions"].as_array(); fr && fr->size() != n)
        error(*fr, "{}.fractions has {} entries but {} has {}", path, fr->size(), what, n);
    };
    if (!d.clump.empty()) {
      if (!std::any_of(s.clumps.begin(), s.clumps.end(), [&](const ClumpDef& q) { return q.name == d.clump; })) {
        std::string known;
        for (auto& q : s.clumps) known += " '" + q.name + "'";
        error(*t.get("clump"), "{}.clump = \"{}\" is not a defined clump template (defined:{})", path, d.clump,
              known.empty() ? " none" : known);
      }
      if (nspec != 0)
        errors.push_back(fmt::format("error: {}: {} inserts clumps: give their sizes with class_sizes_m or "
                                     "class_masses_kg, not radius keys", d.where, path));
      if (t.contains("class_sizes_m") && t.contains("class_masses_kg") && !d.class_masses_kg.empty())
        errors.push_back(fmt::format("error: {}: {} needs one of class_sizes_m and class_masses_kg, not both", d.where, path));
      const bool by_size = !d.class_sizes_m.empty();
      fractions_match(by_size ? d.class_sizes_m.size() : d.class_masses_kg.size(), by_size ? "class_sizes_m" : "class_masses_kg");
    } else if (t.contains("class_sizes_m") || t.contains("class_masses_kg") || t.contains("orientation")) {
      errors.push_back(fmt::format("error: {}: {}: class_sizes_m, class_masses_kg and orientation are for clumps; set "
                                   "'clump' to a template name", d.where, path));
    } else if (nspec != 1) {
      errors.push_back(fmt::format("error: {}: {} needs exactly one radius specification: radius_m, radii_m (+ "
                                   "fractions), or radius_min_m and radius_max_m", d.where, path));
    } else if (t.contains("radii_m")) {
      fractions_match(d.radii_m.size(), "radii_m");
    } else if (!t.contains("radius_m") && (!d.radius_min_m || !d.radius_max_m || *d.radius_min_m > *d.radius_max_m)) {
      errors.push_back(fmt::format("error: {}: {} needs radius_min_m <= radius_max_m", d.where, path));
    }
  }

  // (index, table) for each table of an array of tables
  static std::vector<std::pair<std::size_t, const toml::table*>> indexed(const toml::node* n) {
    std::vector<std::pair<std::size_t, const toml::table*>> out;
    for (const toml::table* t : tables_of(n)) out.emplace_back(out.size(), t);
    return out;
  }
  bool has_material(const std::string& name) const {
    return std::any_of(s.materials.begin(), s.materials.end(), [&](auto& m) { return m.name == name; });
  }
  void material(const toml::node* n, const std::string& path) {
    if (!n || !n->is_string() || has_material(n->as_string()->get())) return;
    std::string known;
    for (auto& m : s.materials) known += " '" + m.name + "'";
    error(*n, "{} = \"{}\" is not a defined material (defined:{})", path, n->as_string()->get(),
          known.empty() ? " none" : known);
  }
  template <class... A>
  void error(const toml::node& n, fmt::format_string<A...> f, A&&... a) {
    errors.push_back(fmt::format("error: {}: {}", ck.where(n), fmt::format(f, std::forward<A>(a)...)));
  }

  const Scenario& s;
  std::vector<std::string>& errors;
  const Checker ck;
};

}  // namespace

void cross_check(const Scenario& s, std::vector<std::string>& errors) {
  CrossCheck c(s, errors);
  c.required();
  c.flume();
  c.material_names();
  c.rolling_keys();
  c.walls();
  c.meshes();
  c.analysis();
  c.camera();
  c.rest_rule();
  c.clumps();
  c.inserts();
}

}  // namespace talus
