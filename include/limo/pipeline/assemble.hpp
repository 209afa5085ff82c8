// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stage 1 (paper eq. 1): map every prepared point into the base frame.

#include <vector>

#include "limo/pipeline/preprocess.hpp"

namespace limo {

/// @brief p_B = Rz(theta) * (R_motor_lidar * p_L + t_motor_lidar) for every point (eq. 1).
void AssembleBase(const PreparedScan& scan,
                  const Eigen::Matrix3d& R_motor_lidar,
                  const Eigen::Vector3d& t_motor_lidar,
                  std::vector<Eigen::Vector3d>* p_base);

/// @brief The motor-compensated cloud: every point of `scan` with a motor angle at
/// t + rig.motor.time_offset_s (inside the encoder span, no gap above max_encoder_gap_s) mapped
/// by eq. 1 into the base frame; times and intensities kept.
/// @param kept optional: the index in `scan` of each output point
/// @return the base-frame scan; `dropped` (optional) counts the points without a motor angle
Scan AssembleScan(const Scan& scan,
                  const MotorTrajectory& motor,
                  const Rig& rig,
                  double max_encoder_gap_s,
                  std::size_t* dropped = nullptr,
                  std::vector<std::uint32_t>* kept = nullptr);

}  // namespace limo
