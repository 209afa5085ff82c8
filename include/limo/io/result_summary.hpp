// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief A calibration result as the nodes report it (the ROS 1 nodes in ros/, the ROS 2 node
/// in ros2/): lines for a log, and the key / value pairs of a diagnostic status, so that every
/// node says the same in the same words.

#include <string>
#include <utility>
#include <vector>

#include "limo/core/result.hpp"
#include "limo/core/types.hpp"

namespace limo {

/// @brief The result in lines a person reads in a log: the calibrated parameters with their
/// 1-sigma and verdicts, the gauge and the time offset, the verdict and counts, hints and
/// warnings (as `limo calibrate` prints them, shorter).
std::vector<std::string> ResultSummaryLines(const CalibrationResult& result);

/// @brief The result as a diagnostic status's key / value pairs: roll_deg pitch_deg yaw_deg x_m
/// y_m z_m time_offset_s (6 decimals), sigma_<parameter> and verdict_<parameter> for each
/// calibrated parameter, verdict, runtime_s, then one `hint` per hint.
std::vector<std::pair<std::string, std::string>> ResultStatusValues(
    const CalibrationResult& result);

/// @brief One line naming a calibration in use: "roll .. pitch .. yaw .. deg, x .. y .. z .. m,
/// time offset .. s".
std::string RigSummaryLine(const Rig& rig);

}  // namespace limo
