// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief sensor_msgs/PointCloud2 as a plain value (no ROS header), serialised in ROS 1 or
/// ROS 2 CDR: what the writers put in a bag for the assembled cloud. The ROS 1 bytes are those
/// of ros::serialization for Debian's sensor_msgs::PointCloud2.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "limo/bag/storage.hpp"  // MessageEncoding

namespace limo::bag {

/// sensor_msgs/PointField.
struct PointField {
  /// The datatype constants.
  enum : std::uint8_t {
    kInt8 = 1,
    kUint8 = 2,
    kInt16 = 3,
    kUint16 = 4,
    kInt32 = 5,
    kUint32 = 6,
    kFloat32 = 7,
    kFloat64 = 8,
  };
  std::string name;
  std::uint32_t offset = 0;
  std::uint8_t datatype = 0;
  std::uint32_t count = 1;
};

/// sensor_msgs/PointCloud2.
struct PointCloud2 {
  std::uint32_t seq = 0;  ///< header.seq (ROS 1 only)
  std::uint32_t sec = 0;  ///< header.stamp seconds (ROS 2 writes them as int32)
  std::uint32_t nsec = 0;
  std::string frame_id;
  std::uint32_t height = 1;
  std::uint32_t width = 0;
  std::vector<PointField> fields;
  bool is_bigendian = false;
  std::uint32_t point_step = 0;
  std::uint32_t row_step = 0;
  std::vector<std::uint8_t> data;
  bool is_dense = true;
};

/// Serialises `cloud` (ROS 1 serialisation, or little-endian CDR with its header).
std::vector<std::uint8_t> Encode(const PointCloud2& cloud, MessageEncoding encoding);

/// Decodes a whole PointCloud2 message as stored (no check of the fields against the data).
/// Throws limo::Error(kParse) when the bytes are short or corrupt.
PointCloud2 DecodePointCloud2Message(const std::uint8_t* data,
                                     std::size_t size,
                                     MessageEncoding encoding);

}  // namespace limo::bag
