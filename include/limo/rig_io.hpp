// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief YAML for the rig (input guess and output) and for the calibration config.

#include <string>

#include "limo/config.hpp"
#include "limo/types.hpp"

namespace limo {

struct CalibrationResult;

/// @brief Reads `extrinsic: {roll_deg, pitch_deg, yaw_deg, x_m, y_m, z_m}` and
/// `motor: {sign, offset_deg, time_offset_s, units, counts_per_rev}`. Missing keys keep their
/// defaults (zeros, sign 1, units rad); extra keys and sections are ignored, so a result file
/// can be fed back. Throws limo::Error (kIo, kParse, kInvalidInput).
Rig ReadRig(const std::string& path);
Rig ParseRig(const std::string& yaml_text, const std::string& source_name = "<string>");

/// @brief Writes the rig alone (the simulator's truth and initial files).
void WriteRig(const std::string& path, const Rig& rig);

/// @brief Writes the calibrated rig plus `matrix`, `calibration` (method, parameters, counts,
/// costs, iterations, runtime, uncertainty, warnings). Readable again by ReadRig.
void WriteResult(const std::string& path,
                 const CalibrationResult& result,
                 const CalibrationConfig& config);

/// @brief Reads a result file written by WriteResult back into a CalibrationResult (for
/// `limo report`): rig, initial rig, counts, costs, passes with their iteration costs,
/// uncertainty (names, stddev, verdict), warnings, runtime; the diagnostics' normals are
/// restored at their histogram bins' centres. Throws limo::Error (kIo, kParse).
CalibrationResult ReadResult(const std::string& path);

/// @brief Loads a config YAML mirroring CalibrationConfig one to one, over `base`. Unknown keys
/// are errors (typos must not pass silently). Throws limo::Error(kIo / kParse / kInvalidConfig).
CalibrationConfig LoadConfig(const std::string& path, CalibrationConfig base = {});
CalibrationConfig ParseConfig(const std::string& yaml_text,
                              CalibrationConfig base = {},
                              const std::string& source_name = "<string>");

/// @brief Serialises a config to YAML (the format LoadConfig reads).
std::string DumpConfig(const CalibrationConfig& config);

}  // namespace limo
