// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Shared by the storage formats' files (the bag layer's private header).

#include <memory>
#include <string>

#include "limo/bag/storage.hpp"

namespace limo::bag::detail {

/// ROS 1 bags through Debian's rosbag_storage (ros1_storage.cpp; without it, a clear error).
std::unique_ptr<MessageSource> OpenRos1(const std::string& path);
std::unique_ptr<MessageSink> CreateRos1(const std::string& path, const SinkOptions& options);

/// The storage of a rosbag2 directory: metadata.yaml's storage_identifier, else the storage
/// files in it (rosbag2.cpp). Throws kParse when it holds no bag.
StorageFormat Rosbag2DirectoryFormat(const std::string& directory);

}  // namespace limo::bag::detail
