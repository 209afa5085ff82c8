// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The encoder stream as a plain CSV file (`time,angle`).

#include <string>

#include "limo/core/types.hpp"

namespace limo {

/// @brief Reads an encoder CSV with a header row `time,angle` (time in seconds, angle in the
/// rig's units). Blank lines and lines starting with '#' are skipped. Times must be finite and
/// strictly increasing; angles finite.
EncoderSamples ReadEncoderCsv(const std::string& path);

/// @brief Writes `time,angle` with enough digits to round-trip doubles.
void WriteEncoderCsv(const std::string& path, const EncoderSamples& samples);

}  // namespace limo
