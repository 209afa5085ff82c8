// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
// PLACEHOLDER until the ROS 1 storage lands.
#include "bag/storage_internal.hpp"
#include "limo/core/error.hpp"

namespace limo::bag::detail {
std::unique_ptr<MessageSource> OpenRos1(const std::string& path) {
  throw Error(ErrorCode::kParse, "bag " + path + ": not implemented yet");
}
std::unique_ptr<MessageSink> CreateRos1(const std::string& path, const SinkOptions&) {
  throw Error(ErrorCode::kIo, "bag " + path + ": not implemented yet");
}
}  // namespace limo::bag::detail
