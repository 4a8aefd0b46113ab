#pragma once
// A scenario's front door, stage by stage: the TOML text (read through core/input_file) →
// `extends` resolved → `--set` overrides → every key checked against the schema (validate.hpp)
// → the plain structs of scenario.hpp (extract.hpp) → how keys and sections fit together
// (cross_check.hpp); every problem of the last three reported at once. The build
// (scenario/build.hpp) is the next stage and takes the result as it is.
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace talus {

/// Parses, applies `overrides` ("dotted.key=value"), validates. Throws InputError listing every
/// problem found.
Scenario load_scenario_file(const std::string& path, const std::vector<std::string>& overrides = {});
Scenario load_scenario_string(const std::string& text, const std::string& name,
                              const std::vector<std::string>& overrides = {});

}  // namespace talus
