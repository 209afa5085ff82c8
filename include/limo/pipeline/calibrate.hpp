// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The library's entry point: LiMo-Calib on one scan and its encoder stream, or jointly
/// on several recordings of one rig.

#include <initializer_list>
#include <string>
#include <vector>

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

/// @brief One recording of the rig: a scan and the encoder stream recorded with it.
struct Recording {
  Scan scan;               ///< LiDAR-frame points, times on the encoder's clock
  EncoderSamples encoder;  ///< raw encoder samples, interpreted through the rig's motor model
  std::string name;        ///< how messages, the result and the report name it (e.g. its file)
};

/// @brief Joint calibration of several recordings of one rig (one place rarely constrains
/// everything: a floor gives roll and pitch, a corridor is weak along its length).
///
/// One extrinsic and one encoder time offset for all (they belong to the rig); each recording
/// keeps its own scene (base frame), points and motor stream. Every stage runs per recording;
/// the solve, the starts, the levels, the uncertainty and the verdict are joint: the
/// information of the recordings adds up. CalibrationResult::recordings says what each one
/// contributes. With one recording the result is bit-identical to Calibrate(scan, encoder, ...).
/// @throws limo::Error as the one-recording Calibrate; kInvalidInput when the list is empty, and
/// errors about one recording's data name it.
CalibrationResult Calibrate(const std::vector<const Recording*>& recordings,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log = {});

/// @brief Calibrate over `recordings` (see above), e.g. Calibrate({&floor, &corridor}, ...).
CalibrationResult Calibrate(std::initializer_list<const Recording*> recordings,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log = {});

/// @brief Calibrate over `recordings` (see above).
CalibrationResult Calibrate(const std::vector<Recording>& recordings,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log = {});

}  // namespace limo
