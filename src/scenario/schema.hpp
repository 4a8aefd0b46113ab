#pragma once
// The one declaration of every scenario key: type, unit, default, allowed range and meaning
// (the machinery, shared with the study and calibration files, is io/toml_schema.hpp). The
// validator checks against it and docs/scenario.md is generated from it (`talus keys`), so
// the two cannot disagree.
#include <limits>
#include <string>
#include <vector>

#include "core/vec3.hpp"
#include "io/toml_schema.hpp"

namespace talus {

const Schema& scenario_schema();
const KeyDecl* find_key(const std::string& pattern_path);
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
