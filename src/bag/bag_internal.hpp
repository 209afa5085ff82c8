// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Shared by the bag layer's files; includes rosbag and must stay out of the public headers.

#include <rosbag/bag.h>
#include <rosbag/message_instance.h>

#include <map>
#include <optional>
#include <string>
#include <vector>

#include "limo/bag.hpp"

namespace limo {

struct BagReader::Impl {
  std::string path;
  rosbag::Bag bag;
  BagSummary summary;
  mutable std::map<std::string, std::string> definitions;  ///< topic -> message definition
  /// The serialised bytes of one message.
  void ReadBytes(const rosbag::MessageInstance& m, std::vector<std::uint8_t>* buffer) const;
};

namespace bag {

/// livox_ros_driver/CustomMsg and livox_ros_driver2/CustomMsg share this MD5.
inline constexpr const char* kLivoxCustomMsgMd5 = "e4d6829bdfe657cb6c21a746c86b21a6";

std::optional<LidarMessageType> LidarTypeOf(const std::string& md5);
std::optional<MotorMessageType> MotorTypeOf(const std::string& md5, const std::string& definition);
ros::Time ToRosTime(double s);
std::string Where(const std::string& path, const std::string& what);
/// Inside a catch block: rethrows limo::Error as is, anything from rosbag as kParse.
[[noreturn]] void Rethrow(const std::string& path);

}  // namespace bag
}  // namespace limo
