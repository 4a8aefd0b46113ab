#pragma once
// The scenario's second check, after every key alone (the schema, validate.hpp) and after
// extraction (extract_sections.hpp): how keys and sections fit together. Alternatives (exactly
// one of count and mass_kg), keys a type needs (a plane's normal), names that refer to another
// section (a material, a clump template, a terrain mesh), orders (end after start) and fits (the
// release box on the slope). Reads the structs and cites the lines of `s.resolved`. Private to
// scenario/: load.cpp runs it.
#include <string>
#include <vector>

#include "scenario/scenario.hpp"

namespace talus {

/// Appends one cited message per problem to `errors`.
void cross_check(const Scenario& s, std::vector<std::string>& errors);

}  // namespace talus
