// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The result YAML: the calibrated rig plus what the run did, read back for reports.

#include <string>

#include "limo/core/config.hpp"
#include "limo/core/result.hpp"

namespace limo {

/// @brief Writes the calibrated rig plus `matrix`, `calibration` (method, parameters, counts,
/// costs, iterations, runtime, uncertainty, warnings). Readable again by ReadRig.
void WriteResult(const std::string& path,
                 const CalibrationResult& result,
                 const CalibrationConfig& config);

/// @brief The text WriteResult writes (for a node that also publishes it).
std::string ResultText(const CalibrationResult& result, const CalibrationConfig& config);

/// @brief Reads a result file written by WriteResult back into a CalibrationResult (for
/// `limo report`): rig, initial rig, counts, costs, passes with their iteration costs,
/// uncertainty (names, stddev, verdict), warnings, runtime; the diagnostics' normals are
/// restored at their histogram bins' centres. The rig sections follow ReadRig's rules.
/// Throws limo::Error (kIo, kParse, kInvalidInput).
CalibrationResult ReadResult(const std::string& path);

}  // namespace limo
