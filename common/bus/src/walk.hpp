// Internal to common/bus: walks the field lists of pitsense/msgs/fields.hpp for both backends.
// copy_fields(leaf, from, to) copies a domain struct into a generated wire type or back: for a
// struct with a field list it recurses field by field (same accessor on both sides), for
// anything else it calls leaf.copy(from_field, to_field). A backend's leaf only knows its
// primitives, strings, arrays and sequences (and calls copy_fields again for the elements of a
// sequence of structs).
#pragma once

#include <tuple>
#include <type_traits>

#include "pitsense/msgs/fields.hpp"

namespace pitsense::bus::internal {

template <class Leaf, class From, class To>
void copy_fields(Leaf& leaf, const From& from, To& to) {
  using D = std::conditional_t<msg::Mapped<From>, From, To>;  // the domain side
  if constexpr (msg::Mapped<D>) {
    std::apply([&](auto... f) { (copy_fields(leaf, f(from), f(to)), ...); },
               fields(std::type_identity<D>{}));
  } else {
    leaf.copy(from, to);
  }
}

}  // namespace pitsense::bus::internal
