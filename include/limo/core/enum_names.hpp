// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The name tables behind the enums' ToString / FromString, in every layer: an enum's
/// names are a constexpr array of {name, value} pairs, looked up both ways. Not part of the API
/// (namespace detail); the layers' sources include it to define their enums' names.

#include <cstddef>
#include <string>
#include <utility>

namespace limo::detail {

/// The name of `v` in `table` (`absent` if it has none).
template <class E, std::size_t N>
const char* NameOf(const std::pair<const char*, E> (&table)[N], E v, const char* absent = "?") {
  for (const auto& [name, value] : table)
    if (value == v) return name;
  return absent;
}

/// The value named `s` in `table`. @return false if absent.
template <class E, std::size_t N>
bool ValueOf(const std::pair<const char*, E> (&table)[N], const std::string& s, E* v) {
  for (const auto& [name, value] : table) {
    if (s == name) {
      *v = value;
      return true;
    }
  }
  return false;
}

/// Every name of `table`, comma-separated, for error messages.
template <class E, std::size_t N>
std::string NamesOf(const std::pair<const char*, E> (&table)[N]) {
  std::string names;
  for (const auto& entry : table) names += std::string(names.empty() ? "" : ", ") + entry.first;
  return names;
}

}  // namespace limo::detail
