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

/// @brief Reads a rig YAML: `extrinsic: {roll_deg, pitch_deg, yaw_deg, x_m, y_m, z_m}`,
/// `motor: {sign, offset_deg, time_offset_s, units, counts_per_rev, topic, stamp, joint}` and
/// optionally `lidar: {topic, time_field, time_unit, time_reference, livox_time_base}`.
///
/// Required: the six extrinsic keys, `motor.sign` (1 or -1), `motor.units` (rad, deg or counts)
/// and, for units counts, `motor.counts_per_rev` > 0. Optional: `motor.offset_deg` and
/// `motor.time_offset_s` (default 0), `motor.counts_per_rev` otherwise (default 0), the stream
/// keys (topic, stamp, joint and the lidar section; default: detected). Bounds: |roll_deg|,
/// |pitch_deg| <= 180; |yaw_deg|, |offset_deg| <= 360; |x_m|, |y_m|, |z_m| <= 2 m;
/// |time_offset_s| <= 1 s; every number finite.
/// @note An unknown key inside extrinsic, motor or lidar is an error (with a "did you mean"),
/// but unknown top-level sections are ignored, so a result file can be fed back.
/// @return the rig. Throws limo::Error: kIo (unreadable file), kParse (malformed YAML, a value
/// of the wrong type; with its line), kInvalidInput (a missing or unknown key, a value out of
/// range). Every message starts with the file (`source_name` for ParseRig).
Rig ReadRig(const std::string& path);
Rig ParseRig(const std::string& yaml_text, const std::string& source_name = "<string>");

/// @brief Writes the rig alone (the simulator's truth and initial files), every key of the
/// three sections, so ReadRig reads it back (if its values are within ReadRig's bounds).
void WriteRig(const std::string& path, const Rig& rig);

/// @brief Writes the calibrated rig plus `matrix`, `calibration` (method, parameters, counts,
/// costs, iterations, runtime, uncertainty, warnings). Readable again by ReadRig.
void WriteResult(const std::string& path,
                 const CalibrationResult& result,
                 const CalibrationConfig& config);

/// @brief Reads a result file written by WriteResult back into a CalibrationResult (for
/// `limo report`): rig, initial rig, counts, costs, passes with their iteration costs,
/// uncertainty (names, stddev, verdict), warnings, runtime; the diagnostics' normals are
/// restored at their histogram bins' centres. The rig sections follow ReadRig's rules.
/// Throws limo::Error (kIo, kParse, kInvalidInput).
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
