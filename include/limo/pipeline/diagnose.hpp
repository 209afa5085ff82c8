// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief What a calibration result means: the overall verdict, the parameters the scene does
/// not constrain (held at their initial values), hints a person can act on and warnings. One
/// step, run last by Calibrate(), from the result alone.

#include <string>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/core/result.hpp"

namespace limo {

/// @brief The overall verdict and what a person can do about a weak scene.
struct Assessment {
  Verdict verdict = Verdict::kUnknown;  ///< kDegenerate when a parameter is unconstrained
  std::vector<std::string> hints;       ///< actionable, one sentence each
};

/// @brief Verdict and hints from the per-parameter verdicts, the sensitivities and the motor
/// travel over the points used [deg].
Assessment Assess(const Uncertainty& u,
                  double rotation_deg,
                  bool time_offset_estimated,
                  const ObservabilityConfig& config);

/// @brief Fills `result`'s verdict, hints and warnings from its uncertainty, starts and
/// convergence, and holds every parameter the scene does not constrain at its initial value
/// (result->rig), so a degenerate result never carries a number that looks calibrated but is
/// noise. The starts' agreement is judged again on the constrained parameters only.
/// @param rotation_deg motor travel over the points used [deg]
void Diagnose(const CalibrationConfig& config, double rotation_deg, CalibrationResult* result);

}  // namespace limo
