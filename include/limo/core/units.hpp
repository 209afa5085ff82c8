// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Angle units, one spelling of pi. The library computes in radians, metres and seconds;
/// degrees and millimetres exist at the edges (YAML, CLI, report).
///
/// RadToDeg/DegToRad evaluate `x * 180 / pi` and `x * pi / 180` in that order, and the constants
/// are the factors for `x * k` (the two round differently in the last bit; results are
/// bit-for-bit reproducible, so each place keeps the form it was validated with).

namespace limo {

inline constexpr double kPi = 3.14159265358979323846;  ///< equal to M_PI
inline constexpr double kTwoPi = 2.0 * kPi;
inline constexpr double kDegToRad = kPi / 180.0;  ///< x_deg * kDegToRad = x_rad
inline constexpr double kRadToDeg = 180.0 / kPi;  ///< x_rad * kRadToDeg = x_deg

/// @brief rad * 180 / pi.
constexpr double RadToDeg(double rad) { return rad * 180.0 / kPi; }
/// @brief deg * pi / 180.
constexpr double DegToRad(double deg) { return deg * kPi / 180.0; }

}  // namespace limo
