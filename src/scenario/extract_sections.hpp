#pragma once
// extract()'s sections: the TOML, checked key by key against the schema, into the structs of
// scenario.hpp, one section of the file per method, every default written into the table (so
// that `resolved` is what ran). Only what one value's type cannot say is checked here (an array
// of 9 numbers, a non-zero normal); how keys and sections fit together is the next stage,
// cross_check.cpp. The methods live in extract_run.cpp (time, run, physics, flume, domain,
// analysis, camera), extract_walls.cpp (walls, meshes) and extract_bodies.cpp (materials,
// pairs, particles, clumps, insertions). Private to scenario/.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <cstdint>
#include <string>
#include <vector>

#include "scenario/scenario.hpp"
#include "scenario/schema.hpp"
#include "scenario/validate.hpp"

namespace talus::extract_detail {

inline Vec3 vec3_of(const toml::node* n, Vec3 def = {}) {
  if (!n || !n->is_array() || n->as_array()->size() != 3) return def;
  const auto& a = *n->as_array();
  return {a[0].value<double>().value_or(0), a[1].value<double>().value_or(0), a[2].value<double>().value_or(0)};
}

// The numbers of an array (the schema has checked they are numbers).
inline std::vector<double> numbers_of(const toml::array& a) {
  std::vector<double> v;
  for (const auto& e : a) v.push_back(e.value_or(0.0));
  return v;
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
inline std::string leaf_of(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}
inline double number_at(toml::table& t, const std::string& path) {
  return get_or(t, leaf_of(path).c_str(), default_number(path));
}
inline std::string text_at(toml::table& t, const std::string& path) {
  return get_or(t, leaf_of(path).c_str(), default_string(path));
}
inline bool flag_at(toml::table& t, const std::string& path) {
  return get_or(t, leaf_of(path).c_str(), default_bool(path));
}
inline std::int64_t integer_at(toml::table& t, const std::string& path) {
  return get_or(t, leaf_of(path).c_str(), static_cast<std::int64_t>(default_number(path)));
}
inline Vec3 vec_or(toml::table& t, const char* key, Vec3 def) {
  if (auto* n = t.get(key)) return vec3_of(n, def);
  t.insert(key, toml::array{def.x, def.y, def.z});
  return def;
}
inline toml::table& sub(toml::table& t, const char* key) {
  if (!t.contains(key)) t.insert(key, toml::table{});
  return *t.get(key)->as_table();
}

class Extract {
 public:
  Extract(toml::table& root_, const std::string& file_, std::vector<std::string>& errors_, const Checker& ck_)
      : root(root_), file(file_), errors(errors_), ck(ck_) {
    s.file = file;
  }
  // extract_run.cpp
  void time_run_physics();
  void flume();
  void domain_and_limits();
  void analysis();
  void camera();
  // extract_walls.cpp
  void walls();
  void meshes();
  // extract_bodies.cpp
  void materials();
  void pairs();
  void particles();
  void clumps();
  void inserts();

  Scenario s;

 private:
  void direction_flow_line(const toml::table& an);
  void insert_region(toml::table& t, InsertDef& d);
  void insert_sizes(toml::table& t, InsertDef& d, const std::string& path);
  template <class... A>
  void error(const toml::node& n, fmt::format_string<A...> f, A&&... a) {
    errors.push_back(fmt::format("error: {}: {}", ck.where(n), fmt::format(f, std::forward<A>(a)...)));
  }

  toml::table& root;
  const std::string& file;
  std::vector<std::string>& errors;
  const Checker& ck;
};

}  // namespace talus::extract_detail
