// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/assemble.hpp"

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

Scan AssembleScan(const Scan& scan,
                  const MotorTrajectory& motor,
                  const Rig& rig,
                  double max_encoder_gap_s,
                  std::size_t* dropped,
                  std::vector<std::uint32_t>* kept) {
  const Eigen::Isometry3d T_motor_lidar = rig.extrinsic.Transform();
  const bool with_intensity = scan.intensity.size() == scan.size();
  Scan out;
  out.points.reserve(scan.size());
  out.times.reserve(scan.size());
  if (with_intensity) out.intensity.reserve(scan.size());
  if (kept) kept->clear();
  std::size_t hint = 0, lost = 0;
  for (std::size_t i = 0; i < scan.size(); ++i) {
    double theta = 0.0, omega = 0.0;
    if (!motor.Interpolate(
            scan.times[i] + rig.motor.time_offset_s, max_encoder_gap_s, &theta, &omega, &hint)) {
      ++lost;
      continue;
    }
    out.points.push_back(RotZ(theta) * (T_motor_lidar * scan.points[i]));  // eq. 1
    out.times.push_back(scan.times[i]);
    if (with_intensity) out.intensity.push_back(scan.intensity[i]);
    if (kept) kept->push_back(static_cast<std::uint32_t>(i));
  }
  if (dropped) *dropped = lost;
  return out;
}

}  // namespace limo
