// The list of contact laws built into the solver, and the one switch from a scene's ContactLaw to a law
// type. Adding a law is its header (the interface is in contact_law.hpp), one entry here at the position
// of its ContactLaw value, that value and its parameters in scene.hpp (ContactLaw, ContactModel), and its
// scene keys (scene_loader.cpp, and their rows in hoppers/README.md); every kernel is instantiated for
// every law in the list, so nothing else changes (solver/DESIGN.md, "Extending the pipeline").
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>

#include "polydem/contact_law.hpp"
#include "polydem/hertz_mindlin.hpp"
#include "polydem/scene.hpp"

namespace polydem {

// Every law the solver can run, at the index of its ContactLaw value.
using ContactLaws = std::tuple<LinearSpringDashpot, HertzMindlin>;
inline constexpr std::size_t kContactLawCount = std::tuple_size_v<ContactLaws>;
static_assert(static_cast<std::size_t>(ContactLaw::kLinear) == 0 &&
                  static_cast<std::size_t>(ContactLaw::kHertzMindlin) == 1,
              "ContactLaws lists the laws in the order of their ContactLaw values");

template <class Law, class... Laws>
constexpr std::size_t position_in(std::tuple<Laws...>*) {
  constexpr bool same[] = {std::is_same_v<Law, Laws>...};
  for (std::size_t i = 0; i < sizeof...(Laws); ++i) {
    if (same[i]) return i;
  }
  return sizeof...(Laws);
}
// The position of a law in ContactLaws, which is its ContactLaw value.
template <class Law>
inline constexpr std::size_t kLawPosition = position_in<Law>(static_cast<ContactLaws*>(nullptr));

inline std::size_t law_index(ContactLaw law) {
  const auto i = static_cast<std::size_t>(law);
  if (i >= kContactLawCount)
    throw std::invalid_argument("contact law " + std::to_string(i) + " is not built into this solver");
  return i;
}

// f(L{}) for the law `law` names: the one switch from a scene's law to its type.
template <class F, std::size_t I = 0>
decltype(auto) with_contact_law(ContactLaw law, F&& f) {
  if constexpr (I + 1 < kContactLawCount) {
    if (law_index(law) != I) return with_contact_law<F, I + 1>(law, std::forward<F>(f));
  } else {
    law_index(law);
  }
  return f(std::tuple_element_t<I, ContactLaws>{});
}

}  // namespace polydem
