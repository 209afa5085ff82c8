// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Converting whole topics between ROS 1 serialisation and ROS 2 CDR for the bag writers.
#include "bag/internal.hpp"

namespace limo::bag {

std::unique_ptr<Transcoder> MakeTranscoder(const StoredTopic& topic,
                                           MessageEncoding encoding,
                                           std::string* why) {
  (void)topic;
  (void)encoding;
  *why = "converting between ROS 1 and ROS 2 serialisation is not available yet";
  return nullptr;
}

}  // namespace limo::bag
