// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stage 1 (paper eq. 1): map every prepared point into the base frame.

#include <vector>

#include "limo/preprocess.hpp"

namespace limo {

/// @brief p_B = Rz(theta) * (R_motor_lidar * p_L + t_motor_lidar) for every point (eq. 1).
void AssembleBase(const PreparedScan& scan,
                  const Eigen::Matrix3d& R_motor_lidar,
                  const Eigen::Vector3d& t_motor_lidar,
                  std::vector<Eigen::Vector3d>* p_base);

}  // namespace limo
