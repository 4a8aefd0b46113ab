#pragma once
// One machinery for every TOML input talus reads (a scenario, a study file, a calibration's
// measurements): a Schema declares each key once (type, unit, default, allowed range, meaning);
// SchemaChecker checks a file against it (unknown keys with a suggestion, types, ranges,
// required keys, every problem collected with its file and line); SchemaReader reads the
// checked values, each by its declared path, the default taken from the declaration; and
// schema_markdown prints the reference table (docs/). The schemas themselves live with what
// reads them: scenario/schema.cpp, study/plan.cpp, calibrate/measurements.cpp.
#include <toml++/toml.h>

#include <cstdint>
#include <limits>
#include <optional>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace talus {

enum class KeyType {
  Float, Int, Bool, String, Vec3, FloatArray, StringArray, Table, TableArray,
  Scalar,      ///< a number, a string or a boolean (a study's values)
  ScalarArray  ///< an array of them
};

struct KeyDecl {
  std::string path;  ///< dotted; `*` any table name, `[]` any array element
  KeyType type;
  std::string unit;
  std::string default_text;  ///< "" = required or no default (see `required`)
  double min = -std::numeric_limits<double>::infinity();
  double max = std::numeric_limits<double>::infinity();
  bool min_open = false, max_open = false;  ///< exclusive bounds
  bool required = false;
  std::vector<std::string> choices;  ///< for strings
  std::string doc;
};

struct Schema {
  std::vector<KeyDecl> keys;
  /// Tables whose keys are names a user chooses (a scenario's materials and clumps, a
  /// study's matrix): their entries are declared as "table.*".
  std::vector<std::string> named_tables;
  const KeyDecl* find(const std::string& pattern_path) const;
};

std::string key_type_name(KeyType t);
std::string allowed_text(const KeyDecl& k);
/// A Markdown table of every key: `title` as its heading, then `intro`.
std::string schema_markdown(const Schema& s, const std::string& title, const std::string& intro);

/// "file:line" of a node in a file parsed as `file` (its own file, for a key inherited through
/// `extends`), or `file` where the line is not known: how every input error cites a key.
std::string source_line(const toml::node& n, const std::string& file);

/// A value as the file wrote it, cut to 60 characters (for messages).
std::string node_text(const toml::node& n);
std::size_t edit_distance(const std::string& a, const std::string& b);

/// The default of a key whose declared default is a literal (a number, true or false, "text",
/// [x, y, z]). Throws std::logic_error for a key without one: a programming error, which the
/// schemas' tests check cannot happen.
double default_number(const Schema& s, const std::string& path);
bool default_bool(const Schema& s, const std::string& path);
std::string default_string(const Schema& s, const std::string& path);
Vec3 default_vec3(const Schema& s, const std::string& path);
std::vector<double> default_numbers(const Schema& s, const std::string& path);

/// Every problem of a TOML table against a schema.
class SchemaChecker {
 public:
  SchemaChecker(std::string file, const Schema& schema) : file_(std::move(file)), schema_(schema) {}

  /// "file:line" of a node (its own file, for a key inherited through `extends`), or "--set".
  std::string where(const toml::node& n) const;
  void error(const toml::node& n, const std::string& msg);
  void error(const std::string& msg);
  /// Checks every key of `t` (at `path`, declared as `pattern`) and of the tables below it.
  void walk_table(const toml::table& t, const std::string& path = "", const std::string& pattern = "");

  std::vector<std::string> errors;

 private:
  void unknown(const toml::node& n, const std::string& cpath, const std::string& key, const std::string& pattern);
  void check_value(const toml::node& n, const std::string& path, const KeyDecl& d);

  std::string file_;
  const Schema& schema_;
};

/// Values of a checked table, each key named once, by its declared path ("rebound[].postures"):
/// the value in `t` (the table the path's last part is in), or the declared default.
class SchemaReader {
 public:
  explicit SchemaReader(const Schema& schema) : schema_(schema) {}
  double number(const toml::table& t, const std::string& path) const;
  std::optional<double> maybe_number(const toml::table& t, const std::string& path) const;
  std::int64_t integer(const toml::table& t, const std::string& path) const;
  std::optional<std::int64_t> maybe_integer(const toml::table& t, const std::string& path) const;
  std::string text(const toml::table& t, const std::string& path) const;
  bool boolean(const toml::table& t, const std::string& path) const;

 private:
  static std::string leaf(const std::string& path);
  const Schema& schema_;
};

}  // namespace talus
