// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/assemble.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <cmath>

namespace limo {

void AssembleBase(const PreparedScan& scan,
                  const Eigen::Matrix3d& R_motor_lidar,
                  const Eigen::Vector3d& t_motor_lidar,
                  std::vector<Eigen::Vector3d>* p_base) {
  const std::size_t n = scan.size();
  p_base->resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 8192), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const Eigen::Vector3d p_motor = R_motor_lidar * scan.p_lidar[i] + t_motor_lidar;
      const double c = scan.cos_theta[i], s = scan.sin_theta[i];
      (*p_base)[i] = Eigen::Vector3d(
          c * p_motor.x() - s * p_motor.y(), s * p_motor.x() + c * p_motor.y(), p_motor.z());
    }
  });
}

}  // namespace limo
