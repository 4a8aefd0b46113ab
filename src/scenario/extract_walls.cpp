// extract()'s sections for the boundaries: analytic walls and STL meshes, their placement and
// motion (extract_sections.hpp).
#include <filesystem>

#include "scenario/extract_sections.hpp"

namespace talus::extract_detail {

// walls: planes and rectangles (the keys each type needs: cross_check)
void Extract::walls() {
  auto* walls = root["walls"].as_array();
  if (!walls) return;
  for (std::size_t i = 0; i < walls->size(); ++i) {
    auto* t = (*walls)[i].as_table();
    if (!t) continue;
    WallDef w;
    w.where = ck.where(*t);
    w.type = (*t)["type"].value_or(std::string{});
    w.name = get_or<std::string>(*t, "name", fmt::format("wall{}", i));
    w.material = (*t)["material"].value_or(std::string{});
    if (auto r = (*t)["remove_at_s"].value<double>()) {
      w.remove_at_s = *r;
      w.removable = true;
    }
    w.point_m = vec3_of(t->get("point_m"));
    w.normal = vec3_of(t->get("normal"));
    if (w.type == "plane" && t->contains("normal") && norm(w.normal) < 1e-12)
      error(*t->get("normal"), "walls[{}].normal = {} must not be zero", i, node_text(*t->get("normal")));
    w.origin_m = vec3_of(t->get("origin_m"));
    w.edge1_m = vec3_of(t->get("edge1_m"));
    w.edge2_m = vec3_of(t->get("edge2_m"));
    s.walls.push_back(w);
  }
}

// meshes: STL walls, their placement and motion (a rate or a table of angles)
void Extract::meshes() {
  auto* ms = root["meshes"].as_array();
  if (!ms) return;
  for (std::size_t i = 0; i < ms->size(); ++i) {
    auto* t = (*ms)[i].as_table();
    if (!t) continue;
    MeshDef m;
    m.where = ck.where(*t);
    std::filesystem::path fp((*t)["file"].value_or(std::string{}));
    m.name = get_or<std::string>(*t, "name", fp.stem().string());
    m.file = relative_to_source(t->get("file"), file, fp.string());
    m.material = (*t)["material"].value_or(std::string{});
    m.scale = number_at(*t, "meshes[].scale");
    m.rotate_deg = vec_or(*t, "rotate_deg", {});
    m.translate_m = vec_or(*t, "translate_m", {});
    m.velocity_mps = vec_or(*t, "velocity_mps", {});
    if (auto r = (*t)["remove_at_s"].value<double>()) m.remove_at_s = *r;
    m.axis_point_m = vec3_of(t->get("rotation_axis_point_m"));
    m.axis = vec3_of(t->get("rotation_axis"));
    if (t->contains("rotation_axis") && norm(m.axis) < 1e-12)
      error(*t->get("rotation_axis"), "meshes[{}].rotation_axis must not be zero", i);
    if (t->contains("angular_velocity_degps")) {
      const double w = (*t)["angular_velocity_degps"].value_or(0.0);
      const double t0 = number_at(*t, "meshes[].rotation_start_s");
      const double t1 = (*t)["rotation_end_s"].value_or(1e9);
      m.table_t_s = {t0, t1};
      m.table_angle_deg = {0.0, w * (t1 - t0)};
    } else if (auto* a = (*t)["angle_table"].as_array()) {
      const std::vector<double> v = numbers_of(*a);
      bool ok = v.size() >= 4 && v.size() % 2 == 0;
      for (std::size_t q = 2; ok && q < v.size(); q += 2) ok = v[q] > v[q - 2];
      if (!ok)
        error(*a, "meshes[{}].angle_table must be pairs t, angle (at least two, times increasing), got {} numbers", i,
              v.size());
      for (std::size_t q = 0; q + 1 < v.size(); q += 2) {
        m.table_t_s.push_back(v[q]);
        m.table_angle_deg.push_back(v[q + 1]);
      }
    }
    s.meshes.push_back(m);
  }
}

}  // namespace talus::extract_detail
