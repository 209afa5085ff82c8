// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Private to the core layer: the name tables behind every enum's ToString / FromString.

#include <cstddef>
#include <string>
#include <utility>

namespace limo::detail {

/// The name of `v` in `table` ("?" if absent).
template <class E, std::size_t N>
const char* NameOf(const std::pair<const char*, E> (&table)[N], E v) {
  for (const auto& [name, value] : table)
    if (value == v) return name;
  return "?";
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
