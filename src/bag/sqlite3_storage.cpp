// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
// PLACEHOLDER until the sqlite3 storage lands.
#include <cstring>

#include "limo/bag/rosbag2.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {
bool HasSqlite3Magic(const std::uint8_t* bytes, std::size_t size) {
  return size >= 16 && std::memcmp(bytes, "SQLite format 3", 16) == 0;
}
std::unique_ptr<MessageSource> OpenSqlite3(const std::string& path) {
  throw Error(ErrorCode::kParse, "bag " + path + ": not implemented yet");
}
std::unique_ptr<MessageSink> CreateSqlite3(const std::string& path, const SinkOptions&) {
  throw Error(ErrorCode::kIo, "bag " + path + ": not implemented yet");
}
}  // namespace limo::bag
