// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Helpers shared by the fuzz targets: option bytes, invariant checks.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "limo/core/error.hpp"
#include "limo/core/types.hpp"
#include "limo/io/point_cloud.hpp"

namespace limo::fuzz {

/// A broken invariant of a successful parse: reported by libFuzzer as a crash.
#define LIMO_FUZZ_CHECK(cond)                                                           \
  do {                                                                                  \
    if (!(cond)) {                                                                      \
      std::fprintf(stderr, "%s:%d: invariant failed: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                     \
    }                                                                                   \
  } while (false)

/// A limo::Error: the expected outcome for a malformed input. Printed when the environment
/// sets LIMO_FUZZ_VERBOSE (to see why a seed or reproducer is rejected).
inline void Rejected(const Error& e) {
  static const bool verbose = std::getenv("LIMO_FUZZ_VERBOSE") != nullptr;
  if (verbose) std::fprintf(stderr, "limo::Error: %s\n", e.what());
}

inline std::string_view AsText(const std::uint8_t* data, std::size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

inline TimeUnit TimeUnitOf(unsigned v) {
  switch (v % 5) {
    case 1:
      return TimeUnit::kSeconds;
    case 2:
      return TimeUnit::kMilliseconds;
    case 3:
      return TimeUnit::kMicroseconds;
    case 4:
      return TimeUnit::kNanoseconds;
    default:
      return TimeUnit::kAuto;
  }
}

/// PointReadOptions from one byte: bits 0-2 the time unit, bit 3 drop_zero_points, bit 4
/// require_time, bits 5-7 the time field (mostly empty = detected).
inline PointReadOptions PointOptions(std::uint8_t b) {
  static const char* const kTimeFields[] = {
      "", "", "", "t", "time", "timestamp", "offset_time", "intensity"};
  PointReadOptions o;
  o.time_unit = TimeUnitOf(b & 7u);
  o.drop_zero_points = (b & 8u) == 0;
  o.require_time = (b & 16u) == 0;
  o.time_field = kTimeFields[(b >> 5) & 7u];
  return o;
}

/// The invariants of every scan a point reader returns.
inline void CheckScan(const Scan& scan, const PointReadInfo& info) {
  const std::size_t n = scan.points.size();
  LIMO_FUZZ_CHECK(scan.times.empty() || scan.times.size() == n);
  LIMO_FUZZ_CHECK(scan.intensity.empty() || scan.intensity.size() == n);
  LIMO_FUZZ_CHECK(info.points_in_file == n + info.dropped_zero + info.dropped_nonfinite);
  for (std::size_t i = 0; i < n; ++i) {
    LIMO_FUZZ_CHECK(scan.points[i].allFinite());
    if (!scan.times.empty()) LIMO_FUZZ_CHECK(std::isfinite(scan.times[i]));
  }
}

}  // namespace limo::fuzz
