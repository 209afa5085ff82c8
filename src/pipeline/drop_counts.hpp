// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Private to the pipeline: the stages' statistics of what they drop, counted by reason. A stage
// names a counter of its stats struct per reason ({reason, &Stats::counter}), as the enums'
// names are tables (limo/core/enum_names.hpp), and counts each item it drops under its reason.

#include <cstddef>
#include <utility>

namespace limo::detail {

/// The counter of `Stats` that counts the items dropped for a `Reason`.
template <class Reason, class Stats>
using DropCounter = std::pair<Reason, std::size_t Stats::*>;

/// Counts one item under `reason`'s counter in `table`.
/// @return false if `reason` has no counter there: the item is kept.
template <class Reason, class Stats, std::size_t N>
bool CountDropped(const DropCounter<Reason, Stats> (&table)[N], Reason reason, Stats* stats) {
  for (const auto& [r, counter] : table) {
    if (r == reason) {
      ++(stats->*counter);
      return true;
    }
  }
  return false;
}

}  // namespace limo::detail
