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

#include "limo/bag/bag.hpp"
#include "limo/bag/messages.hpp"

namespace limo {

struct BagReader::Impl {
  std::string path;
  rosbag::Bag bag;
  BagSummary summary;
  mutable std::map<std::string, std::string> definitions;  ///< topic -> message definition
  /// The serialised bytes of one message.
  void ReadBytes(const rosbag::MessageInstance& m, std::vector<std::uint8_t>* buffer) const;
};

namespace detail {

ros::Time ToRosTime(double s);
std::string Where(const std::string& path, const std::string& what);
/// Inside a catch block: rethrows limo::Error as is, anything from rosbag as kParse.
[[noreturn]] void Rethrow(const std::string& path);

}  // namespace detail
}  // namespace limo
