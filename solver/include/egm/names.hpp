#pragma once
// One name table per enum: the text a user writes (or reads) for each value.
// The same table feeds the parser and the "valid choices are ..." message,
// so the two can never disagree (as OpenFOAM's run-time selection tables).
//
//   inline constexpr std::array<Named<CavitationModel>, 3> kCavitationModels{{
//       {"jfo", CavitationModel::MassConserving}, ...}};
//   from_name(kCavitationModels, "jfo")  -> CavitationModel::MassConserving
//   name_of(kCavitationModels, v)        -> "jfo"
//   names(kCavitationModels)             -> {"jfo", ...}
//   joined_names(kCavitationModels)      -> "jfo, swift-stieber, none"
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace egm {

template <class E>
struct Named {
  std::string_view name;
  E value;
};

template <class E, std::size_t N>
constexpr std::optional<E> from_name(const std::array<Named<E>, N>& table, std::string_view name) {
  for (const Named<E>& n : table)
    if (n.name == name) return n.value;
  return std::nullopt;
}

// The value's name; "?" for a value the table does not list.
template <class E, std::size_t N>
constexpr std::string_view name_of(const std::array<Named<E>, N>& table, E value) {
  for (const Named<E>& n : table)
    if (n.value == value) return n.name;
  return "?";
}

template <class E, std::size_t N>
std::vector<std::string> names(const std::array<Named<E>, N>& table) {
  std::vector<std::string> v;
  for (const Named<E>& n : table) v.emplace_back(n.name);
  return v;
}

template <class E, std::size_t N>
std::string joined_names(const std::array<Named<E>, N>& table, std::string_view separator = ", ") {
  std::string s;
  for (const Named<E>& n : table) {
    if (!s.empty()) s += separator;
    s += n.name;
  }
  return s;
}

}  // namespace egm
