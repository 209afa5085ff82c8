// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// A serialised ROS1 message whose type (datatype, MD5, definition) is given at run time, with the
// ROS traits rosbag::Bag::write needs: how limo writes the types that have no generated C++
// header (Livox CustomMsg, stamped integers) from their bytes (messages.hpp encoders).

#include <ros/message_traits.h>
#include <ros/serialization.h>

#include <cstdint>
#include <cstring>
#include <string>
#include <vector>

namespace limo::detail {

struct RawMessage {
  std::string datatype;
  std::string md5sum;
  std::string definition;
  std::vector<std::uint8_t> bytes;
};

}  // namespace limo::detail

namespace ros {
namespace message_traits {
template <>
struct MD5Sum<limo::detail::RawMessage> {
  static const char* value(const limo::detail::RawMessage& m) { return m.md5sum.c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct DataType<limo::detail::RawMessage> {
  static const char* value(const limo::detail::RawMessage& m) { return m.datatype.c_str(); }
  static const char* value() { return "*"; }
};
template <>
struct Definition<limo::detail::RawMessage> {
  static const char* value(const limo::detail::RawMessage& m) { return m.definition.c_str(); }
};
}  // namespace message_traits
namespace serialization {
template <>
struct Serializer<limo::detail::RawMessage> {
  template <typename Stream>
  static void write(Stream& stream, const limo::detail::RawMessage& m) {
    std::memcpy(
        stream.advance(static_cast<std::uint32_t>(m.bytes.size())), m.bytes.data(), m.bytes.size());
  }
  static std::uint32_t serializedLength(const limo::detail::RawMessage& m) {
    return static_cast<std::uint32_t>(m.bytes.size());
  }
};
}  // namespace serialization
}  // namespace ros
