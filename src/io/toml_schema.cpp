#include "io/toml_schema.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace talus {

const KeyDecl* Schema::find(const std::string& p) const {
  for (const KeyDecl& k : keys)
    if (k.path == p) return &k;
  return nullptr;
}

std::string node_text(const toml::node& n) {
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

std::size_t edit_distance(const std::string& a, const std::string& b) {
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

std::string key_type_name(KeyType t) {
  switch (t) {
    case KeyType::Float: return "number";
    case KeyType::Int: return "integer";
    case KeyType::Bool: return "boolean";
    case KeyType::String: return "string";
    case KeyType::Vec3: return "array of 3 numbers";
    case KeyType::FloatArray: return "array of numbers";
    case KeyType::StringArray: return "array of strings";
    case KeyType::Table: return "table";
    case KeyType::TableArray: return "array of tables";
    case KeyType::Scalar: return "number, string or boolean";
    case KeyType::ScalarArray: return "non-empty array of numbers, strings or booleans";
  }
  return "?";
}

std::string allowed_text(const KeyDecl& k) {
  if (!k.choices.empty()) {
    std::string s = "one of";
    for (std::size_t i = 0; i < k.choices.size(); ++i) s += (i ? ", \"" : " \"") + k.choices[i] + "\"";
    return s;
  }
  const bool lo = std::isfinite(k.min), hi = std::isfinite(k.max);
  if (lo && hi)
    return fmt::format("in {}{:g}, {:g}{}", k.min_open ? "(" : "[", k.min, k.max, k.max_open ? ")" : "]");
  if (lo) return fmt::format("{} {:g}", k.min_open ? ">" : ">=", k.min);
  if (hi) return fmt::format("{} {:g}", k.max_open ? "<" : "<=", k.max);
  return key_type_name(k.type);
}

std::string schema_markdown(const Schema& sc, const std::string& title, const std::string& intro) {
  std::string s = "# " + title + "\n\n" + intro +
                  "\n\n| key | type | unit | default | allowed | meaning |\n|---|---|---|---|---|---|\n";
  for (const KeyDecl& k : sc.keys) {
    const bool ranged = k.type == KeyType::Float || k.type == KeyType::Int || !k.choices.empty();
    s += fmt::format("| `{}` | {} | {} | {} | {} | {} |\n", k.path, key_type_name(k.type), k.unit,
                     k.required ? "required" : (k.default_text.empty() ? "—" : k.default_text),
                     ranged ? allowed_text(k) : "", k.doc);
  }
  return s;
}

namespace {
// The declared default of `path` as a TOML value.
toml::node_view<const toml::node> parsed_default(const Schema& s, const std::string& path, toml::table& holder) {
  const KeyDecl* k = s.find(path);
  if (!k) throw std::logic_error("no key " + path);
  try {
    holder = toml::parse("v = " + k->default_text);
  } catch (const toml::parse_error&) {
    throw std::logic_error("key " + path + " has no literal default: " + k->default_text);
  }
  return toml::node_view<const toml::node>(holder.get("v"));
}
}  // namespace

double default_number(const Schema& s, const std::string& path) {
  toml::table t;
  const auto v = parsed_default(s, path, t);
  if (auto d = v.value<double>()) return *d;
  throw std::logic_error("key " + path + ": default is not a number");
}
bool default_bool(const Schema& s, const std::string& path) {
  toml::table t;
  if (auto b = parsed_default(s, path, t).value<bool>()) return *b;
  throw std::logic_error("key " + path + ": default is not true or false");
}
std::string default_string(const Schema& s, const std::string& path) {
  toml::table t;
  if (auto v = parsed_default(s, path, t).value<std::string>()) return *v;
  throw std::logic_error("key " + path + ": default is not a string");
}
std::vector<double> default_numbers(const Schema& s, const std::string& path) {
  toml::table t;
  const auto v = parsed_default(s, path, t);
  const auto* a = v.as_array();
  if (!a) throw std::logic_error("key " + path + ": default is not a list of numbers");
  std::vector<double> out;
  for (const auto& e : *a) out.push_back(e.value<double>().value_or(0));
  return out;
}
Vec3 default_vec3(const Schema& s, const std::string& path) {
  toml::table t;
  const auto v = parsed_default(s, path, t);
  const auto* a = v.as_array();
  if (!a || a->size() != 3) throw std::logic_error("key " + path + ": default is not [x, y, z]");
  return {(*a)[0].value<double>().value_or(0), (*a)[1].value<double>().value_or(0), (*a)[2].value<double>().value_or(0)};
}

std::string source_line(const toml::node& n, const std::string& file) {
  const auto& src = n.source();
  if (src.begin.line == 0) return file;
  return fmt::format("{}:{}", src.path && !src.path->empty() ? *src.path : file, src.begin.line);
}

std::string SchemaChecker::where(const toml::node& n) const {
  const auto& src = n.source();
  if (!src.path || src.path->empty() || src.begin.line == 0) return "--set";  // a --set value has no file
  return source_line(n, file_);
}
void SchemaChecker::error(const toml::node& n, const std::string& msg) {
  errors.push_back(fmt::format("error: {}: {}", where(n), msg));
}
void SchemaChecker::error(const std::string& msg) { errors.push_back(fmt::format("error: {}: {}", file_, msg)); }

void SchemaChecker::walk_table(const toml::table& t, const std::string& path, const std::string& pattern) {
  for (const auto& [k, node] : t) {
    const std::string key(k.str());
    const std::string cpath = path.empty() ? key : path + "." + key;
    const bool named = std::find(schema_.named_tables.begin(), schema_.named_tables.end(), pattern) != schema_.named_tables.end();
    const std::string cpat = named ? pattern + ".*"
                             : pattern.empty()      ? key
                                                    : pattern + "." + key;
    const KeyDecl* d = schema_.find(cpat);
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
  for (const KeyDecl& d : schema_.keys) {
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

void SchemaChecker::unknown(const toml::node& n, const std::string& cpath, const std::string& key,
                            const std::string& pattern) {
  std::string best;
  std::size_t bd = 1000;
  std::vector<std::string> siblings;
  for (const KeyDecl& d : schema_.keys) {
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

void SchemaChecker::check_value(const toml::node& n, const std::string& path, const KeyDecl& d) {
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
    case KeyType::Scalar:
      if (!n.is_number() && !n.is_string() && !n.is_boolean()) return bad_type();
      if (n.is_number() && !too_big(n) && !std::isfinite(n.value<double>().value()))
        error(n, fmt::format("{} = {} — must be finite", path, node_text(n)));
      return;
    case KeyType::ScalarArray: {
      const auto* a = n.as_array();
      if (!a || a->empty() ||
          !std::all_of(a->begin(), a->end(), [](auto& e) { return e.is_number() || e.is_string() || e.is_boolean(); }))
        return bad_type();
      for (const toml::node& e : *a)
        if (e.is_number() && !too_big(e) && !std::isfinite(e.template value<double>().value()))
          return error(n, fmt::format("{}: {} — every entry must be finite", path, node_text(e)));
      return;
    }
  }
}

std::string SchemaReader::leaf(const std::string& path) {
  const auto dot = path.rfind('.');
  return dot == std::string::npos ? path : path.substr(dot + 1);
}

namespace {
bool in_range(const KeyDecl* k, double v) {
  if (!k || !std::isfinite(v)) return k == nullptr;
  return (k->min_open ? v > k->min : v >= k->min) && (k->max_open ? v < k->max : v <= k->max);
}
}  // namespace

// A value the checker refused (the wrong type, out of range) reads as absent, so that what
// reads it goes on with the default and reports its own problems beside the checker's.
std::optional<double> SchemaReader::maybe_number(const toml::table& t, const std::string& path) const {
  const auto v = t[leaf(path)].value<double>();
  if (v && !in_range(schema_.find(path), *v)) return std::nullopt;
  return v;
}
double SchemaReader::number(const toml::table& t, const std::string& path) const {
  if (const auto v = maybe_number(t, path)) return *v;
  return default_number(schema_, path);
}
std::optional<std::int64_t> SchemaReader::maybe_integer(const toml::table& t, const std::string& path) const {
  const auto v = t[leaf(path)].value_exact<std::int64_t>();
  if (v && !in_range(schema_.find(path), static_cast<double>(*v))) return std::nullopt;
  return v;
}
std::int64_t SchemaReader::integer(const toml::table& t, const std::string& path) const {
  if (const auto v = maybe_integer(t, path)) return *v;
  return static_cast<std::int64_t>(default_number(schema_, path));
}
std::string SchemaReader::text(const toml::table& t, const std::string& path) const {
  if (const auto v = t[leaf(path)].value_exact<std::string>()) return *v;
  const KeyDecl* k = schema_.find(path);
  if (!k) throw std::logic_error("no key " + path);
  return k->default_text.empty() ? std::string() : default_string(schema_, path);
}
bool SchemaReader::boolean(const toml::table& t, const std::string& path) const {
  if (const auto v = t[leaf(path)].value_exact<bool>()) return *v;
  return default_bool(schema_, path);
}

}  // namespace talus
