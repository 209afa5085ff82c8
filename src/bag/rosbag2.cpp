// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
// PLACEHOLDER until the rosbag2 directory and metadata.yaml land.
#include "limo/bag/rosbag2.hpp"

#include "bag/storage_internal.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {
namespace detail {
StorageFormat Rosbag2DirectoryFormat(const std::string& directory) {
  throw Error(ErrorCode::kParse, "bag " + directory + ": rosbag2 directories not implemented yet");
}
}  // namespace detail
Rosbag2Metadata ParseRosbag2Metadata(const std::string&, const std::string& name) {
  throw Error(ErrorCode::kParse, name + ": not implemented yet");
}
std::string WriteRosbag2Metadata(const Rosbag2Metadata&) { return {}; }
std::unique_ptr<MessageSource> OpenRosbag2Directory(const std::string& path) {
  throw Error(ErrorCode::kParse, "bag " + path + ": not implemented yet");
}
std::unique_ptr<MessageSink> CreateRosbag2Directory(const std::string& path,
                                                    StorageFormat,
                                                    const SinkOptions&) {
  throw Error(ErrorCode::kIo, "bag " + path + ": not implemented yet");
}
}  // namespace limo::bag
