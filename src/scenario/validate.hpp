#pragma once
// Validation of a scenario's TOML against its schema (scenario_schema(), checked by the shared
// SchemaChecker of io/toml_schema.hpp), and the file-relative paths the scenario's keys name.
// Private to scenario/: load.cpp runs it; extraction and cross_check cite its source locations.
#include <fmt/format.h>
#include <toml++/toml.h>

#include <algorithm>
#include <filesystem>
#include <sstream>
#include <string>
#include <vector>

#include "scenario/schema.hpp"

namespace talus {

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

/// The scenario's checker: the shared machinery (io/toml_schema.hpp) with the scenario's schema.
class Checker : public SchemaChecker {
 public:
  explicit Checker(std::string file) : SchemaChecker(std::move(file), scenario_schema()) {}
};

// --set a.b[2].c=value : creates intermediate tables; indexes existing arrays.

}  // namespace talus
