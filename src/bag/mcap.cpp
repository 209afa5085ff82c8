// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
// PLACEHOLDER until the MCAP reader and writer land.
#include "limo/bag/mcap.hpp"

#include <cstring>

#include "limo/core/error.hpp"

namespace limo::bag {
bool HasMcapMagic(const std::uint8_t* bytes, std::size_t size) {
  static const std::uint8_t kMagic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
  return size >= 8 && std::memcmp(bytes, kMagic, 8) == 0;
}
std::unique_ptr<MessageSource> OpenMcap(const std::string& path) {
  throw Error(ErrorCode::kParse, "mcap " + path + ": not implemented yet");
}
std::unique_ptr<MessageSource> OpenMcapBytes(const std::string& name, std::vector<std::uint8_t>) {
  throw Error(ErrorCode::kParse, "mcap " + name + ": not implemented yet");
}
std::unique_ptr<MessageSink> CreateMcap(const std::string& path, const SinkOptions&) {
  throw Error(ErrorCode::kIo, "mcap " + path + ": not implemented yet");
}
}  // namespace limo::bag
