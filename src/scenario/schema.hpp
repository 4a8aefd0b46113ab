#pragma once
// The one declaration of every scenario key: type, unit, default, allowed range and meaning.
// The validator checks against it and docs/scenario.md is generated from it (`talus keys`), so
// the two cannot disagree.
#include <limits>
#include <string>
#include <vector>

#include "core/vec3.hpp"

namespace talus {

enum class KeyType { Float, Int, Bool, String, Vec3, FloatArray, StringArray, Table, TableArray };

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

const std::vector<KeyDecl>& scenario_schema();
const KeyDecl* find_key(const std::string& pattern_path);
std::string key_type_name(KeyType t);
std::string allowed_text(const KeyDecl& k);
/// Markdown table of every key (docs/scenario.md).
std::string schema_markdown();

/// The default of a key whose declared default is a literal (a number, true or false,
/// "text", [x, y, z]), parsed from the declaration: defaults are written once, there (or,
/// for what the engine and the flume own, in SimulationConfig and FlumeSpec, which the
/// declaration prints). Throws std::logic_error for a key without a literal default: a
/// programming error, which tests/scenario checks cannot happen.
double default_number(const std::string& path);
bool default_bool(const std::string& path);
std::string default_string(const std::string& path);
Vec3 default_vec3(const std::string& path);
std::vector<double> default_numbers(const std::string& path);

}  // namespace talus
