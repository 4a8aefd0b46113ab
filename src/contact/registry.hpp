#pragma once
// The contact laws talus knows: one line each. The scenario's physics.contact_model names one
// (Law::name()), and the engine holds the chosen one in a variant visited once per step, so
// the inner loops are a template instantiation per law with no dispatch per contact.
#include <string>
#include <variant>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "contact/linear_spring_dashpot.hpp"

namespace talus {

template <class... Laws>
struct LawList {
  using Variant = std::variant<Laws...>;
  static std::vector<std::string> names() { return {Laws::name()...}; }
};

using Laws = LawList<HertzMindlin,          //
                     LinearSpringDashpot>;  // add a law here

using ContactModel = Laws::Variant;

/// The law called `name` with its default settings; false when there is none.
inline bool contact_model_by_name(const std::string& name, ContactModel& out) {
  bool found = false;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((!found && name == std::variant_alternative_t<I, ContactModel>::name()
          ? (out = std::variant_alternative_t<I, ContactModel>{}, found = true)
          : false),
     ...);
  }(std::make_index_sequence<std::variant_size_v<ContactModel>>{});
  return found;
}

}  // namespace talus
