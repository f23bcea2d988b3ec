// The names an enum's values have in outputs and messages: one table per enum, read both
// ways (value to name for writing, name to value for parsing).
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>

namespace softpinch {

template <class E>
struct Named {
  E value;
  std::string_view name;
};

// The name of V in TABLE, or FALLBACK when TABLE does not list it.
template <class E, std::size_t N>
constexpr std::string_view name_in(const Named<E> (&table)[N], E v, std::string_view fallback = "unknown") {
  for (const Named<E>& n : table)
    if (n.value == v) return n.name;
  return fallback;
}

// The value named NAME in TABLE, or none.
template <class E, std::size_t N>
constexpr std::optional<E> value_in(const Named<E> (&table)[N], std::string_view name) {
  for (const Named<E>& n : table)
    if (n.name == name) return n.value;
  return std::nullopt;
}

}  // namespace softpinch
