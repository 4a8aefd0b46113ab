#pragma once
// The TOML of a scenario, checked key by key, into its plain structs (Scenario), section by
// section (extract_sections.hpp), with every default written into the table so that `resolved`
// is what ran. Private to scenario/: load.cpp runs it, then cross_check.hpp.
#include <string>
#include <vector>

#include <toml++/toml.h>

#include "scenario/scenario.hpp"
#include "scenario/validate.hpp"

namespace talus {

/// What one value's type cannot say (an array of 9 numbers, a zero normal) is appended to
/// `errors`; how values fit together is cross_check's.
Scenario extract(toml::table& root, const std::string& file, std::vector<std::string>& errors, const Checker& ck);

}  // namespace talus
