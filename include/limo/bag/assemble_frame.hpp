// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief One LiDAR frame assembled into the base frame as a sensor_msgs/PointCloud2 value: the
/// message `limo assemble --out-bag` writes per frame (WriteAssembledBag, in ROS 1 or ROS 2) and
/// the ROS node limo_assemble_node publishes, from one function so that both are the same points.

#include <cstdint>
#include <string>
#include <vector>

#include "limo/bag/bag.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo::bag {

/// A PointField of one element.
PointField CloudField(const char* name, std::uint32_t offset, std::uint8_t type);

/// A dense, little-endian, unorganised PointCloud2 of `width` points of `step` bytes, stamped
/// `stamp_s` (split into sec and a rounded nsec), its data allocated (zero) for the caller to fill.
PointCloud2 EmptyCloud(std::uint32_t seq,
                       double stamp_s,
                       const std::string& frame_id,
                       std::size_t width,
                       std::vector<PointField> fields,
                       std::uint32_t step);

/// Buffers reused from one frame to the next (no allocation once they have grown).
struct FrameAssemblyScratch {
  Scan in_range;
  std::vector<std::uint16_t> ring_in, ring;
  std::vector<std::uint32_t> kept, order;
  std::vector<float> rel_time;
};

/// @brief The base-frame cloud of one decoded LiDAR frame: points outside the options' range
/// limits dropped, then p_B = Rz(theta(t)) T_motor_lidar p_L with theta interpolated per point
/// (AssembleScan: points without a motor angle dropped), in time order (a frame whose points are
/// not is sorted, stably: odometry takes the last point as the frame's end), written with fields
/// x y z intensity (float32), time (float32, s after the header stamp = the earliest kept point's
/// time) and ring (uint16), frame options.frame_id, header.seq `seq`.
/// @param report its dropped_range and dropped_no_motor are incremented (may be null)
/// @return false (and `cloud` untouched) when no point is left
bool AssembleFrame(const LidarFrame& frame,
                   const MotorTrajectory& motor,
                   const Rig& rig,
                   const AssembleBagOptions& options,
                   std::uint32_t seq,
                   PointCloud2* cloud,
                   AssembleBagReport* report = nullptr,
                   FrameAssemblyScratch* scratch = nullptr);

}  // namespace limo::bag
