#pragma once
// The contact laws, tangential forms and rolling models talus knows: one line each. The
// scenario's physics.contact_model names a law (Law<>::name()), physics.tangential a form
// (Tangential::name()) and physics.rolling_model a rolling model (Rolling::name()); the engine
// holds the chosen combination, one instantiation of the law's template, in a variant visited
// once per step, so the inner loops are a template instantiation per law, form and model with
// no dispatch per contact.
#include <string>
#include <tuple>
#include <type_traits>
#include <variant>
#include <vector>

#include "contact/hertz_mindlin.hpp"
#include "contact/linear_spring_dashpot.hpp"
#include "contact/rolling.hpp"
#include "contact/tangential.hpp"

namespace talus {

template <template <class, class> class... Laws>
struct LawList {
  static std::vector<std::string> names() { return {Laws<DefaultTangential, DefaultRolling>::name()...}; }
};
template <class... Forms>
struct TangentialList {
  static std::vector<std::string> names() { return {Forms::name()...}; }
};
template <class... Models>
struct RollingList {
  static std::vector<std::string> names() { return {Models::name()...}; }
};

using Laws = LawList<HertzMindlin,          //
                     LinearSpringDashpot>;  // add a law here
using TangentialForms = TangentialList<TangentialLiggghts,  //
                                       TangentialCoulomb>;  // add a form here
using RollingModels = RollingList<RollingCdt,    //
                                  RollingEpsd,   //
                                  RollingEpsd2,  //
                                  RollingEpsd3>;  // add a rolling model here

namespace detail {
// A law with a block form (contact/contact_block.hpp) has it for every rolling model: one
// TALUS_BLOCK_FORMS_ROLLING line per tangential form in its .cpp, which a new model joins.
template <template <class, class> class L, class F, class... Rs>
consteval bool block_form_covers(RollingList<Rs...>) {
  return !HasBlockForm<L<F, DefaultRolling>> || (HasBlockForm<L<F, Rs>> && ...);
}
template <template <class, class> class L, class... Fs>
consteval bool block_forms_cover(TangentialList<Fs...>) {
  return (block_form_covers<L, Fs>(RollingModels{}) && ...);
}
template <template <class, class> class... Ls>
consteval bool block_forms_cover(LawList<Ls...>) {
  return (block_forms_cover<Ls>(TangentialForms{}) && ...);
}
static_assert(block_forms_cover(Laws{}), "a rolling model without a block form: add it to TALUS_BLOCK_FORMS_ROLLING");

template <class L, class F, class R>
struct EveryCombination;
template <template <class, class> class... Ls, class... Fs, class... Rs>
struct EveryCombination<LawList<Ls...>, TangentialList<Fs...>, RollingList<Rs...>> {
  template <template <class, class> class L, class F>
  using Row = std::tuple<L<F, Rs>...>;
  template <template <class, class> class L>
  using Table = decltype(std::tuple_cat(std::declval<Row<L, Fs>>()...));
  template <class... Ts>
  static std::variant<Ts...> variant_of(std::tuple<Ts...>);
  using Variant = decltype(variant_of(std::tuple_cat(std::declval<Table<Ls>>()...)));
};
}  // namespace detail

/// Every law with every tangential form and every rolling model.
using ContactModel = detail::EveryCombination<Laws, TangentialForms, RollingModels>::Variant;

/// The law called `name` with tangential form `tangential`, rolling model `rolling` and its
/// default settings; false when there is none.
inline bool contact_model_by_name(const std::string& name, const std::string& tangential, const std::string& rolling,
                                  ContactModel& out) {
  bool found = false;
  [&]<std::size_t... I>(std::index_sequence<I...>) {
    ((!found && name == std::variant_alternative_t<I, ContactModel>::name() &&
              tangential == std::variant_alternative_t<I, ContactModel>::Tangential::name() &&
              rolling == std::variant_alternative_t<I, ContactModel>::Rolling::name()
          ? (out = std::variant_alternative_t<I, ContactModel>{}, found = true)
          : false),
     ...);
  }(std::make_index_sequence<std::variant_size_v<ContactModel>>{});
  return found;
}

}  // namespace talus
