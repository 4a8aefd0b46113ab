#include "scenario/scenario.hpp"

#include <fmt/format.h>

namespace talus {

std::string Scenario::where(const std::string& path) const {
  const toml::node* n = resolved.at_path(path).node();
  if (!n) return file;
  const auto& src = n->source();
  if (!src.path || src.path->empty() || src.begin.line == 0) return "--set";
  return fmt::format("{}:{}", *src.path, src.begin.line);
}

}  // namespace talus
