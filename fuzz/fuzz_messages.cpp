// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Message decoders of src/bag/messages.hpp, ROS 1 and ROS 2 CDR (bytes only; no ROS, no rosbag).
// Input: a selector byte (which decoder and encoding), an option byte, then the serialised
// message (or the text, for the definition and position-string parsers):
//   selector % 18: ROS 1: 0 livox CustomMsg, 1 PointCloud2, 2..6 DecodeMotor with
//   MotorMessageType kString, kJointState, kFloat64, kFloat32, kStampedInt,
//   7 ParseStampedIntDefinition, 8 ParsePositionString; CDR (the message with its encapsulation
//   header): 9 livox CustomMsg, 10 PointCloud2, 11..15 DecodeMotor as 2..6; 16
//   DecodePointCloud2Message in CDR, 17 in ROS 1; the type recognition of ROS 2 (on the text,
//   as 7) is exercised by 7 too.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "fuzz_util.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/core/error.hpp"

namespace {

using limo::bag::LidarDecodeState;
using limo::bag::MessageEncoding;
using limo::bag::StampedIntLayout;

void CheckFrame(const limo::LidarFrame& f) {
  const std::size_t n = f.scan.points.size();
  LIMO_FUZZ_CHECK(f.scan.times.size() == n && f.scan.intensity.size() == n && f.ring.size() == n);
  for (std::size_t i = 0; i < n; ++i) {
    LIMO_FUZZ_CHECK(f.scan.points[i].allFinite() && std::isfinite(f.scan.times[i]));
  }
}

limo::LidarStream StreamOf(std::uint8_t b) {
  static const char* const kTimeFields[] = {"", "", "", "t", "timestamp", "time", "x", "nope"};
  limo::LidarStream s;
  s.livox_time_base = (b & 1u) ? limo::LivoxTimeBase::kTimebase : limo::LivoxTimeBase::kHeader;
  s.time_unit = limo::fuzz::TimeUnitOf((b >> 1) & 7u);
  switch ((b >> 4) % 3) {
    case 1:
      s.time_reference = limo::TimeReference::kAbsolute;
      break;
    case 2:
      s.time_reference = limo::TimeReference::kRelative;
      break;
    default:
      s.time_reference = limo::TimeReference::kAuto;
  }
  s.time_field = kTimeFields[(b >> 5) & 7u];
  return s;
}

void Lidar(
    bool livox, MessageEncoding enc, std::uint8_t opt, const std::uint8_t* data, std::size_t size) {
  const limo::LidarStream stream = StreamOf(opt);
  LidarDecodeState state;
  limo::LidarFrame frame;
  // Twice with one state: the second frame is read as the first one decided.
  for (int pass = 0; pass < 2; ++pass) {
    if (livox) {
      limo::bag::DecodeLivoxCustom(data, size, enc, stream, &state, &frame);
    } else {
      limo::bag::DecodePointCloud2(data, size, enc, stream, &state, &frame);
    }
    CheckFrame(frame);
  }
}

void Motor(
    int type, MessageEncoding enc, std::uint8_t opt, const std::uint8_t* data, std::size_t size) {
  static const int kBytes[] = {1, 2, 4, 8};
  StampedIntLayout layout;
  layout.valid = true;
  layout.bytes = kBytes[opt & 3u];
  layout.is_signed = (opt & 4u) != 0;
  const std::string joint = (opt & 8u) ? "j1" : "";
  limo::MotorMessage m;
  limo::bag::DecodeMotor(
      static_cast<limo::MotorMessageType>(type), layout, data, size, enc, joint, &m);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size < 2) return 0;
  const int selector = data[0] % 18;
  const std::uint8_t opt = data[1];
  const std::uint8_t* msg = data + 2;
  const std::size_t n = size - 2;
  try {
    const MessageEncoding ros1 = MessageEncoding::kRos1, cdr = MessageEncoding::kCdr;
    if (selector <= 1) {
      Lidar(selector == 0, ros1, opt, msg, n);
    } else if (selector <= 6) {
      Motor(selector - 2, ros1, opt, msg, n);
    } else if (selector == 7) {
      const std::string text(limo::fuzz::AsText(msg, n));
      const StampedIntLayout l = limo::bag::ParseStampedIntDefinition(text);
      LIMO_FUZZ_CHECK(!l.valid || l.bytes == 1 || l.bytes == 2 || l.bytes == 4 || l.bytes == 8);
      const auto motor = limo::bag::MotorTypeOfRos2("pkg/msg/Type", text);
      LIMO_FUZZ_CHECK(motor.has_value() == l.valid);
      limo::bag::LidarTypeOfRos2("pkg/msg/CustomMsg", text);
    } else if (selector == 8) {
      double v = 0.0;
      if (limo::bag::ParsePositionString(std::string(limo::fuzz::AsText(msg, n)), &v)) {
        LIMO_FUZZ_CHECK(std::isfinite(v));
      }
    } else if (selector <= 10) {
      Lidar(selector == 9, cdr, opt, msg, n);
    } else if (selector <= 15) {
      Motor(selector - 11, cdr, opt, msg, n);
    } else {
      const limo::bag::PointCloud2 c =
          limo::bag::DecodePointCloud2Message(msg, n, selector == 16 ? cdr : ros1);
      LIMO_FUZZ_CHECK(c.data.size() <= n && c.fields.size() <= n);
    }
  } catch (const limo::Error& e) {
    limo::fuzz::Rejected(e);
  }
  return 0;
}
