#pragma once
// The runtime choice of contact law: a closed variant, visited once per step so the inner
// loop is a template instantiation per law with no dispatch per contact.
#include <variant>

#include "contact/hertz_mindlin.hpp"
#include "contact/linear_spring_dashpot.hpp"

namespace talus {

using ContactModel = std::variant<HertzMindlin, LinearSpringDashpot>;

}  // namespace talus
