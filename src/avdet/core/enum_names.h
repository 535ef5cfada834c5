// The names of an enumeration's values, from one table: each enumeration
// that has names on the command line or in an output keeps one array of
// EnumName and derives both directions and the list from it, so that the
// two can never disagree.
//
//   constexpr EnumName<Protocol> kProtocolNames[] = {{Protocol::kCoco, "coco"}, ...};
//   NameOf(kProtocolNames, Protocol::kVoc)  -> "voc"  ("" for a value not in the table)
//   ValueOf(kProtocolNames, "voc11")        -> Protocol::kVoc11 (nullopt for another name)
//   NamesOf(kProtocolNames)                 -> {"coco", "voc", "voc11"}, in table order
#pragma once

#include <cstddef>
#include <optional>
#include <string_view>
#include <vector>

namespace avdet {

template <class Enum>
struct EnumName {
  Enum value;
  std::string_view name;
};

template <class Enum, size_t N>
constexpr std::string_view NameOf(const EnumName<Enum> (&table)[N], Enum value) {
  for (const EnumName<Enum>& e : table) {
    if (e.value == value) return e.name;
  }
  return {};
}

template <class Enum, size_t N>
constexpr std::optional<Enum> ValueOf(const EnumName<Enum> (&table)[N], std::string_view name) {
  for (const EnumName<Enum>& e : table) {
    if (e.name == name) return e.value;
  }
  return std::nullopt;
}

template <class Enum, size_t N>
std::vector<std::string_view> NamesOf(const EnumName<Enum> (&table)[N]) {
  std::vector<std::string_view> names;
  for (const EnumName<Enum>& e : table) names.push_back(e.name);
  return names;
}

}  // namespace avdet
