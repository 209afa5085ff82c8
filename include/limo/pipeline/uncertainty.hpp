// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Covariance and observability verdict of the calibrated parameters.

#include "limo/core/result.hpp"
#include "limo/pipeline/solve.hpp"

#include <string>
#include <vector>

namespace limo {

/// @brief Covariance sigma2 * H^-1 of the tangent parameters (phi_x, phi_y, t_x, t_y[, dt]),
/// mapped through the gauge fix to (roll_deg, pitch_deg, x_m, y_m[, time_offset_s]), with the
/// eigenvalues of the scale-free information matrix D^-1/2 H D^-1/2 and a verdict per parameter
/// (the overall verdict and the hints come from Diagnose, diagnose.hpp).
/// @note Pairs and neighbourhoods overlap, so residuals are not independent: read the standard
/// deviations as a lower bound and the verdict as the useful part.
Uncertainty EstimateUncertainty(const SolveReport& report,
                                const SolveState& state,
                                double yaw_rad,
                                bool with_time_offset,
                                const ObservabilityConfig& config);

}  // namespace limo
