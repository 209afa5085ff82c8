// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The library's entry point: LiMo-Calib on one scan and its encoder stream.

#include "limo/core/config.hpp"
#include "limo/core/result.hpp"
#include "limo/core/types.hpp"

namespace limo {

/// @brief Calibrates roll, pitch, x, y (and, per SolverConfig::time_offset, the encoder time
/// offset) of T_motor_lidar. yaw and z are gauge freedoms and keep their initial values.
///
/// @param scan     LiDAR-frame points with times on the encoder's clock (before time offset)
/// @param encoder  raw encoder samples, interpreted through initial.motor
/// @param initial  initial guess; also supplies the motor model
/// @param config   validated here (throws limo::Error(kInvalidConfig))
/// @param log      optional progress sink
/// @note Deterministic: the same input, config and seed give bit-identical results for a given
/// thread count.
/// @throws limo::Error kInvalidInput (unusable data), kDegenerate (too few primitives or
/// normals), kNotConverged (solver failure).
CalibrationResult Calibrate(const Scan& scan,
                            const EncoderSamples& encoder,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log = {});

}  // namespace limo
