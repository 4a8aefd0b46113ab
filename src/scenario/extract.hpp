#pragma once
// The validated TOML of a scenario into its plain structs (Scenario), section by section, with
// every default written into the table so that `resolved` is what ran. Private to scenario/.
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "scenario/scenario.hpp"
#include "scenario/validate.hpp"

namespace talus {

/// Problems found (a key that needs another, a reference to an undefined material, ...) are
/// appended to `errors`.
Scenario extract(toml::table& root, const std::string& file, std::vector<std::string>& errors, const Checker& ck);

}  // namespace talus
