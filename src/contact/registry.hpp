#pragma once
// The contact laws and tangential forms talus knows: one line each. The scenario's
// physics.contact_model names a law (Law<>::name()) and physics.tangential a form
// (Tangential::name()); the engine holds the chosen pair, one instantiation of the law's
// template, in a variant visited once per step, so the inner loops are a template
// instantiation per law and form with no dispatch per contact.
#include <string>
#include <tuple>
#include <type_traits>
#include <variant>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "contact/linear_spring_dashpot.hpp"
#include "contact/tangential.hpp"

namespace talus {

template <template <class> class... Laws>
struct LawList {
  static std::vector<std::string> names() { return {Laws<DefaultTangential>::name()...}; }
};
template <class... Forms>
struct TangentialList {
  static std::vector<std::string> names() { return {Forms::name()...}; }
};

using Laws = LawList<HertzMindlin,          //
                     LinearSpringDashpot>;  // add a law here
using TangentialForms = TangentialList<TangentialLiggghts,  //
                                       TangentialCoulomb>;  // add a form here

namespace detail {
template <class L, class F>
struct EveryPair;
template <template <class> class... Ls, class... Fs>
struct EveryPair<LawList<Ls...>, TangentialList<Fs...>> {
  template <template <class> class L>
  using Row = std::tuple<L<Fs>...>;
  template <class... Ts>
  static std::variant<Ts...> variant_of(std::tuple<Ts...>);
  using Variant = decltype(variant_of(std::tuple_cat(std::declval<Row<Ls>>()...)));
};
}  // namespace detail

/// Every law with every tangential form.
using ContactModel = detail::EveryPair<Laws, TangentialForms>::Variant;

/// The law called `name` with tangential form `tangential` and its default settings; false
/// when there is none.
inline bool contact_model_by_name(const std::string& name, const std::string& tangential, ContactModel& out) {
  bool found = false;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((!found && name == std::variant_alternative_t<I, ContactModel>::name() &&
              tangential == std::variant_alternative_t<I, ContactModel>::Tangential::name()
          ? (out = std::variant_alternative_t<I, ContactModel>{}, found = true)
          : false),
     ...);
  }(std::make_index_sequence<std::variant_size_v<ContactModel>>{});
  return found;
}

}  // namespace talus
