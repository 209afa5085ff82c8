// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The rig YAML: the initial guess, and the calibrated rig (a result file is one too).

#include <string>

#include "limo/core/types.hpp"

namespace limo {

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
/// @brief The text WriteRig writes.
std::string RigText(const Rig& rig);

}  // namespace limo
