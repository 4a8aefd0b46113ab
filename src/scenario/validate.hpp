#pragma once
// Validation of a scenario's TOML against the schema (scenario_schema()): unknown keys with a
// suggestion, types, ranges, required keys, every problem collected with its file and line.
// Private to scenario/: scenario.cpp runs it, extract.cpp uses its source locations.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/schema.hpp"

namespace talus {

inline std::string node_text(const toml::node& n) {
  std::ostringstream os;
  n.visit([&](auto&& v) {
    if constexpr (toml::is_string<decltype(v)>) os << '"' << v.get() << '"';
    else if constexpr (toml::is_floating_point<decltype(v)>) os << fmt::format("{}", v.get());
    else os << v;
  });
  std::string t = os.str();
  if (t.size() > 60) t = t.substr(0, 57) + "...";
  return t;
}

// A file named in the scenario is relative to the file that names it (a key inherited through
// `extends` is relative to the base file); a --set value is relative to the top scenario.
inline std::string relative_to_source(const toml::node* n, const std::string& file, const std::string& name) {
  namespace fs = std::filesystem;
  fs::path p(name);
  if (!p.is_relative()) return p.string();
  std::string from = file;
  if (n && n->source().path && !n->source().path->empty()) from = *n->source().path;
  return from.empty() ? p.string() : (fs::path(from).parent_path() / p).string();
}

inline std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> d(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) d[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t prev = d[0];
    d[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t cur = d[j];
      d[j] = std::min({d[j] + 1, d[j - 1] + 1, prev + (a[i - 1] == b[j - 1] ? 0 : 1)});
      prev = cur;
    }
  }
  return d[b.size()];
}

class Checker {
 public:
  explicit Checker(std::string file) : file_(std::move(file)) {}

  std::string where(const toml::node& n) const {
    const auto& src = n.source();
    if (!src.path || src.path->empty() || src.begin.line == 0) return "--set";
    return fmt::format("{}:{}", *src.path, src.begin.line);
  }
  void error(const toml::node& n, const std::string& msg) {
    errors.push_back(fmt::format("error: {}: {}", where(n), msg));
  }
  void error(const std::string& msg) { errors.push_back(fmt::format("error: {}: {}", file_, msg)); }

  void walk_table(const toml::table& t, const std::string& path, const std::string& pattern) {
    for (const auto& [k, node] : t) {
      const std::string key(k.str());
      const std::string cpath = path.empty() ? key : path + "." + key;
      const std::string cpat = (pattern == "materials" || pattern == "clumps") ? pattern + ".*"
                               : pattern.empty()      ? key
                                                      : pattern + "." + key;
      const KeyDecl* d = find_key(cpat);
      if (!d) {
        unknown(node, cpath, key, pattern);
        continue;
      }
      check_value(node, cpath, *d);
      if (d->type == KeyType::Table && node.is_table())
        walk_table(*node.as_table(), cpath, cpat);
      if (d->type == KeyType::TableArray && node.is_array()) {
        const auto& arr = *node.as_array();
        for (std::size_t i = 0; i < arr.size(); ++i) {
          if (!arr[i].is_table()) {
            error(arr[i], fmt::format("{}[{}] must be a table", cpath, i));
            continue;
          }
          walk_table(*arr[i].as_table(), fmt::format("{}[{}]", cpath, i), cpat + "[]");
        }
      }
    }
    // Required keys of this table.
    for (const KeyDecl& d : scenario_schema()) {
      if (!d.required) continue;
      const auto dot = d.path.rfind('.');
      const std::string parent = dot == std::string::npos ? "" : d.path.substr(0, dot);
      const std::string leaf = dot == std::string::npos ? d.path : d.path.substr(dot + 1);
      if (parent != pattern) continue;
      if (!t.contains(leaf))
        error(t, fmt::format("missing required key '{}'{} ({})", path.empty() ? leaf : path + "." + leaf,
                             path.empty() ? "" : " in this table", d.doc));
    }
  }

  std::vector<std::string> errors;

 private:
  void unknown(const toml::node& n, const std::string& cpath, const std::string& key,
               const std::string& pattern) {
    std::string best;
    std::size_t bd = 1000;
    std::vector<std::string> siblings;
    for (const KeyDecl& d : scenario_schema()) {
      const auto dot = d.path.rfind('.');
      const std::string parent = dot == std::string::npos ? "" : d.path.substr(0, dot);
      if (parent != pattern) continue;
      const std::string leaf = dot == std::string::npos ? d.path : d.path.substr(dot + 1);
      siblings.push_back(leaf);
      const std::size_t e = edit_distance(key, leaf);
      if (e < bd) {
        bd = e;
        best = leaf;
      }
    }
    std::string hint;
    if (!best.empty() && bd <= std::max<std::size_t>(2, key.size() / 3))
      hint = fmt::format("; did you mean '{}'?", best);
    else if (!siblings.empty()) {
      hint = "; allowed here:";
      for (const auto& s : siblings) hint += " " + s;
    }
    error(n, fmt::format("unknown key '{}'{}", cpath, hint));
  }

  void check_value(const toml::node& n, const std::string& path, const KeyDecl& d) {
    auto bad_type = [&] {
      error(n, fmt::format("{} = {} has the wrong type — must be {}", path, node_text(n),
                           key_type_name(d.type)));
    };
    auto check_range = [&](double v) {
      const bool lo_ok = d.min_open ? v > d.min : v >= d.min;
      const bool hi_ok = d.max_open ? v < d.max : v <= d.max;
      if (!std::isfinite(v) || !lo_ok || !hi_ok)
        error(n, fmt::format("{} = {} — must be {}{}", path, node_text(n), allowed_text(d),
                             d.unit.empty() ? "" : " " + d.unit));
    };
    // An integer beyond 2^53 has no exact double: the extraction would read it as absent (and
    // take the default) without a word, so it is refused here.
    auto too_big = [&](const toml::node& e) {
      if (const auto* i = e.as_integer(); i && (i->get() > (std::int64_t{1} << 53) || i->get() < -(std::int64_t{1} << 53))) {
        error(n, fmt::format("{} = {}: the integer {} is beyond 2^53, where a real number cannot hold it exactly; "
                             "write it as a real (e.g. {:.6e})", path, node_text(n), i->get(), static_cast<double>(i->get())));
        return true;
      }
      return false;
    };
    switch (d.type) {
      case KeyType::Float:
        if (!n.is_number()) return bad_type();
        if (too_big(n)) return;
        return check_range(n.value<double>().value());
      case KeyType::Int:
        if (!n.is_integer()) return bad_type();
        return check_range(static_cast<double>(n.as_integer()->get()));
      case KeyType::Bool:
        if (!n.is_boolean()) return bad_type();
        return;
      case KeyType::String:
        if (!n.is_string()) return bad_type();
        if (!d.choices.empty() &&
            std::find(d.choices.begin(), d.choices.end(), n.as_string()->get()) == d.choices.end())
          error(n, fmt::format("{} = {} — must be {}", path, node_text(n), allowed_text(d)));
        return;
      case KeyType::Vec3: {
        const auto* a = n.as_array();
        if (!a || a->size() != 3 || !std::all_of(a->begin(), a->end(), [](auto& e) { return e.is_number(); }))
          return bad_type();
        for (auto& e : *a) {
          if (too_big(e)) return;
          if (!std::isfinite(e.template value<double>().value()))
            return error(n, fmt::format("{} = {} — must be finite", path, node_text(n)));
        }
        return;
      }
      case KeyType::FloatArray: {
        const auto* a = n.as_array();
        if (!a || !std::all_of(a->begin(), a->end(), [](auto& e) { return e.is_number(); }))
          return bad_type();
        for (std::size_t k = 0; k < a->size(); ++k) {  // inf or nan would drop an entry or poison a sum later
          const toml::node& e = *a->get(k);
          if (too_big(e)) return;
          const double v = e.template value<double>().value();
          if (!std::isfinite(v))
            return error(n, fmt::format("{}: entry {} is {} — every entry must be finite", path, k + 1, v));
        }
        return;
      }
      case KeyType::StringArray: {
        const auto* a = n.as_array();
        if (!a || !std::all_of(a->begin(), a->end(), [](auto& e) { return e.is_string(); }))
          return bad_type();
        return;
      }
      case KeyType::Table:
        if (!n.is_table()) return bad_type();
        return;
      case KeyType::TableArray:
        if (!n.is_array_of_tables()) return bad_type();
        return;
    }
  }

  std::string file_;
};

// --set a.b[2].c=value : creates intermediate tables; indexes existing arrays.

}  // namespace talus
