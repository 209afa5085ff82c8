// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The definition-driven ROS 1 <-> ROS 2 CDR transcoder of limo/bag/transcode.hpp: a message
// definition and a message, both from the input.
// Input: a selector byte, a uint16 (little-endian) length L of the definition text, the text (L
// bytes, or what remains), then the message:
//   selector bit 0: 0 the text is a ROS 1 definition and the message ROS 1 bytes (Ros1ToCdr),
//                   1 a ROS 2 definition and a CDR message (CdrToRos1).
// A successful conversion must convert back through the definition made for the other side
// (Ros2DefinitionFromRos1 / Ros1DefinitionFromRos2) to the same bytes (ROS 1: the same but for
// the header's seq, so compared on the CDR side).

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "fuzz_util.hpp"
#include "limo/bag/transcode.hpp"
#include "limo/core/error.hpp"

namespace {

using limo::bag::Dialect;
using limo::bag::MessageSchema;
using limo::bag::TypeRole;

constexpr const char* kType = "fuzz_pkg/Fuzz";

// Definitions that define a type limo maps specially (std_msgs/Header, builtin_interfaces/*) with
// other fields than the real ones map differently one way and the other: no round trip asked.
bool MapsStandardTypes(const MessageSchema& s) {
  for (const auto& t : s.types) {
    if (t.name.compare(0, 19, "builtin_interfaces/") == 0) return true;
    if (t.name == "std_msgs/Header" && t.role == TypeRole::kPlain) return true;
  }
  return false;
}

// The definition text made for the other side of a definition that parsed must parse.
MessageSchema MustParse(const std::string& type, const std::string& text, Dialect dialect) {
  try {
    return limo::bag::ParseMessageDefinition(type, text, dialect);
  } catch (const limo::Error& e) {
    std::fprintf(
        stderr, "the converted definition does not parse: %s\n%s\n", e.what(), text.c_str());
    std::abort();
  }
}

void Ros1Side(const std::string& text, const std::uint8_t* msg, std::size_t n) {
  const MessageSchema s1 = limo::bag::ParseMessageDefinition(kType, text, Dialect::kRos1);
  (void)limo::bag::Ros1Md5Sum(s1);
  const MessageSchema s2 = MustParse(limo::bag::Ros2TypeName(kType),
                                     limo::bag::Ros2DefinitionFromRos1(kType, text),
                                     Dialect::kRos2);
  const std::vector<std::uint8_t> cdr = limo::bag::Ros1ToCdr(s1, msg, n);
  LIMO_FUZZ_CHECK(cdr.size() >= 4 && cdr[0] == 0 && cdr[1] == 1);
  if (MapsStandardTypes(s1)) return;
  const std::vector<std::uint8_t> back = limo::bag::CdrToRos1(s2, cdr.data(), cdr.size());
  LIMO_FUZZ_CHECK(back.size() == n);
  LIMO_FUZZ_CHECK(limo::bag::Ros1ToCdr(s1, back.data(), back.size()) == cdr);
}

void Ros2Side(const std::string& text, const std::uint8_t* msg, std::size_t n) {
  const MessageSchema s2 = limo::bag::ParseMessageDefinition(kType, text, Dialect::kRos2);
  const MessageSchema s1 =
      MustParse(kType, limo::bag::Ros1DefinitionFromRos2(kType, text), Dialect::kRos1);
  (void)limo::bag::Ros1Md5Sum(s1);
  const std::vector<std::uint8_t> ros1 = limo::bag::CdrToRos1(s2, msg, n);
  if (MapsStandardTypes(s2)) return;
  const std::vector<std::uint8_t> cdr = limo::bag::Ros1ToCdr(s1, ros1.data(), ros1.size());
  LIMO_FUZZ_CHECK(limo::bag::CdrToRos1(s2, cdr.data(), cdr.size()) == ros1);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 3) return 0;
  const bool ros2 = (data[0] & 1u) != 0;
  std::size_t len = static_cast<std::size_t>(data[1]) | static_cast<std::size_t>(data[2]) << 8;
  data += 3;
  size -= 3;
  if (len > size) len = size;
  const std::string text(limo::fuzz::AsText(data, len));
  try {
    if (ros2) {
      Ros2Side(text, data + len, size - len);
    } else {
      Ros1Side(text, data + len, size - len);
    }
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
  }
  return 0;
}
