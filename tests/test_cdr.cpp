// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// ROS 2 CDR (XCDR1) and the message decoders/encoders in both encodings: CdrReader on bytes
// built by hand (big-endian too) and on the messages rosbag2 itself wrote (test_msgs BasicTypes
// and Arrays in data/ros2/cdr_test_sqlite3, read with libsqlite3), every decoder on
// what the encoders write, truncation at every byte, the rejected encapsulation kinds, huge
// counts; the ROS 1 encodings, MD5s and definitions against Debian's ROS 1 message headers
// (when found); the ros2msg schemas against one rosbag2 wrote. With LIMO_CDR_NPM_DIR set
// (tests/npm/cdr_reference.js), the files the ROS 2 serializer of the npm registry wrote are
// decoded, and ours are written there for it to read back.

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <optional>
#include <string>
#include <vector>

#include "limo/bag/cdr.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/core/error.hpp"
#include "npm/npm_run.hpp"

#ifdef LIMO_HAVE_ROS1_MSGS
#include <ros/serialization.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#endif

namespace limo {
namespace {

using bag::CdrReader;
using bag::CdrWriter;
using bag::MessageEncoding;
using Bytes = std::vector<std::uint8_t>;

const std::string kRos2Data = std::string(LIMO_DATA_DIR) + "/ros2";

std::optional<Error> ErrorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  return std::nullopt;
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

/// A big-endian CDR message built independently of CdrWriter: explicit padding and byte order.
class BigEndianCdr {
 public:
  BigEndianCdr() : b_{0x00, 0x00, 0x00, 0x00} {}
  void Pad(std::size_t n) {
    while ((b_.size() - 4) % n) b_.push_back(0xAA);  // padding content is not significant
  }
  template <class T>
  void Put(T v) {
    Pad(sizeof(T));
    std::uint8_t raw[sizeof(T)];
    std::memcpy(raw, &v, sizeof(T));
    for (std::size_t i = 0; i < sizeof(T); ++i) b_.push_back(raw[sizeof(T) - 1 - i]);
  }
  void Str(const std::string& s) {
    Put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    b_.insert(b_.end(), s.begin(), s.end());
    b_.push_back(0);
  }
  void Raw(const Bytes& raw) { b_.insert(b_.end(), raw.begin(), raw.end()); }
  const Bytes& bytes() const { return b_; }

 private:
  Bytes b_;
};

// ---------------------------------------------------------------------------------------------
// CdrReader and CdrWriter.
// ---------------------------------------------------------------------------------------------

TEST(CdrReader, AlignsEachPrimitiveFromTheByteAfterTheHeader) {
  CdrWriter w;
  w.U8(7);
  w.U16(0x1234);      // at 2
  w.U8(9);            // at 4
  w.U32(0xdeadbeef);  // at 8
  w.U8(1);            // at 12
  w.F64(2.5);         // at 16
  w.String("ab");     // at 24: length 3, 'a' 'b' NUL
  w.U8(3);            // at 31
  w.U64(42);          // at 32
  const Bytes& b = w.bytes();
  ASSERT_EQ(b.size(), 4u + 40u);
  EXPECT_EQ((Bytes{b[0], b[1], b[2], b[3]}), (Bytes{0, 1, 0, 0}));
  EXPECT_EQ(b[4 + 1], 0);  // padding is zero
  EXPECT_EQ(b[4 + 24], 3);
  CdrReader r(b.data(), b.size());
  EXPECT_FALSE(r.big_endian());
  EXPECT_EQ(r.U8(), 7);
  EXPECT_EQ(r.U16(), 0x1234);
  EXPECT_EQ(r.U8(), 9);
  EXPECT_EQ(r.U32(), 0xdeadbeefu);
  EXPECT_EQ(r.offset(), 12u);
  EXPECT_EQ(r.U8(), 1);
  EXPECT_EQ(r.F64(), 2.5);
  EXPECT_EQ(r.String(), "ab");
  EXPECT_EQ(r.U8(), 3);
  EXPECT_EQ(r.U64(), 42u);
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(CdrReader, ReadsBigEndian) {
  BigEndianCdr m;
  m.Put<std::uint8_t>(1);
  m.Put<std::int32_t>(-5);
  m.Put<double>(-1.25);
  m.Str("frame");
  m.Put<float>(3.5f);
  m.Put<std::uint16_t>(0xabcd);
  m.Put<std::uint64_t>(0x0102030405060708ULL);
  CdrReader r(m.bytes().data(), m.bytes().size());
  EXPECT_TRUE(r.big_endian());
  EXPECT_EQ(r.U8(), 1);
  EXPECT_EQ(r.I32(), -5);
  EXPECT_EQ(r.F64(), -1.25);
  EXPECT_EQ(r.String(), "frame");
  EXPECT_EQ(r.F32(), 3.5f);
  EXPECT_EQ(r.U16(), 0xabcd);
  EXPECT_EQ(r.U64(), 0x0102030405060708ULL);
  EXPECT_EQ(r.remaining(), 0u);
}

TEST(CdrReader, RejectsOtherEncapsulationsByName) {
  const std::pair<std::uint8_t, const char*> kinds[] = {{0x02, "PL_CDR_BE"},
                                                        {0x03, "PL_CDR_LE"},
                                                        {0x06, "CDR2_BE (XCDR2)"},
                                                        {0x07, "CDR2_LE (XCDR2)"},
                                                        {0x08, "D_CDR2_BE"},
                                                        {0x09, "D_CDR2_LE"},
                                                        {0x0a, "PL_CDR2_BE"},
                                                        {0x0b, "PL_CDR2_LE"},
                                                        {0x42, "unknown"}};
  for (const auto& [kind, name] : kinds) {
    const Bytes b = {0x00, kind, 0x00, 0x00, 1, 0, 0, 0};
    const auto e = ErrorOf([&] { CdrReader r(b.data(), b.size()); });
    ASSERT_TRUE(e.has_value()) << int(kind);
    EXPECT_EQ(e->code(), ErrorCode::kParse);
    EXPECT_TRUE(Contains(e->what(), name)) << e->what();
    EXPECT_TRUE(Contains(e->what(), "XCDR1")) << e->what();
  }
  // Not CDR at all (e.g. ROS 1 bytes handed to the CDR decoder), and too short for a header.
  const Bytes ros1 = {0x05, 0x00, 0x00, 0x00, 0x00};
  auto e = ErrorOf([&] { CdrReader r(ros1.data(), ros1.size()); });
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(Contains(e->what(), "not a CDR message")) << e->what();
  for (std::size_t n = 0; n < 4; ++n) {
    e = ErrorOf([&] { CdrReader r(ros1.data(), n); });
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code(), ErrorCode::kParse);
  }
  // Through a decoder: the same error.
  const Bytes xcdr2 = {0x00, 0x07, 0x00, 0x00, 0, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0};
  MotorMessage m;
  e = ErrorOf([&] {
    bag::DecodeMotor(MotorMessageType::kStampedInt,
                     bag::ParseStampedIntDefinition("std_msgs/Header header\nint32 data\n"),
                     xcdr2.data(),
                     xcdr2.size(),
                     MessageEncoding::kCdr,
                     "",
                     &m);
  });
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(Contains(e->what(), "CDR2_LE (XCDR2)")) << e->what();
}

TEST(CdrReader, StringsNeedTheirNulAndEmptyOnesAreRead) {
  CdrWriter w;
  w.String("");
  ASSERT_EQ(w.bytes().size(), 4u + 5u);  // length 1, the NUL
  {
    CdrReader r(w.bytes().data(), w.bytes().size());
    EXPECT_EQ(r.String(), "");
  }
  const Bytes zero = {0, 1, 0, 0, 0, 0, 0, 0};  // length 0: lenient ""
  CdrReader r0(zero.data(), zero.size());
  EXPECT_EQ(r0.String(), "");
  const Bytes no_nul = {0, 1, 0, 0, 2, 0, 0, 0, 'a', 'b'};
  const auto e = ErrorOf([&] {
    CdrReader r(no_nul.data(), no_nul.size());
    r.String();
  });
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e->what(), "NUL")) << e->what();
}

TEST(CdrReader, HugeCountsAreRejectedBeforeAnyAllocation) {
  const Bytes b = {0, 1, 0, 0, 0xff, 0xff, 0xff, 0xff, 1, 2, 3};
  auto e = ErrorOf([&] {
    CdrReader r(b.data(), b.size());
    r.Count(1);
  });
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(Contains(e->what(), "4294967295 elements")) << e->what();
  e = ErrorOf([&] {
    CdrReader r(b.data(), b.size());
    r.String();
  });
  ASSERT_TRUE(e.has_value());
  // Padding past the end is a truncation too.
  const Bytes pad = {0, 1, 0, 0, 1, 2};
  e = ErrorOf([&] {
    CdrReader r(pad.data(), pad.size());
    r.U8();
    r.U32();
  });
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(Contains(e->what(), "truncated")) << e->what();
}

// ---------------------------------------------------------------------------------------------
// The decoders on what the encoders write, in both encodings.
// ---------------------------------------------------------------------------------------------

std::vector<bag::LivoxPoint> SomeLivoxPoints(std::size_t n) {
  std::vector<bag::LivoxPoint> pts(n);
  for (std::size_t i = 0; i < n; ++i) {
    pts[i].offset_time = static_cast<std::uint32_t>(1000 * i + 7);
    pts[i].x = 1.0f + 0.25f * static_cast<float>(i);
    pts[i].y = -2.0f + 0.5f * static_cast<float>(i);
    pts[i].z = 0.125f * static_cast<float>(i + 1);
    pts[i].reflectivity = static_cast<std::uint8_t>(10 + i);
    pts[i].tag = 0x10;
    pts[i].line = static_cast<std::uint8_t>(i % 4);
  }
  return pts;
}

void ExpectLivoxFrame(const LidarFrame& f,
                      const std::vector<bag::LivoxPoint>& pts,
                      std::uint64_t timebase_ns) {
  ASSERT_EQ(f.scan.points.size(), pts.size());
  const double base = static_cast<double>(timebase_ns / 1000000000ULL) +
                      1e-9 * static_cast<double>(timebase_ns % 1000000000ULL);
  EXPECT_DOUBLE_EQ(f.stamp_s, base);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_EQ(f.scan.points[i].x(), pts[i].x);
    EXPECT_EQ(f.scan.points[i].y(), pts[i].y);
    EXPECT_EQ(f.scan.points[i].z(), pts[i].z);
    EXPECT_EQ(f.scan.intensity[i], pts[i].reflectivity);
    EXPECT_EQ(f.ring[i], pts[i].line);
    EXPECT_DOUBLE_EQ(f.scan.times[i], base + 1e-9 * pts[i].offset_time);
  }
}

TEST(CdrMessages, LivoxCustomRoundTripsWithTwentyBytePoints) {
  const std::uint64_t timebase = 1700000000123456789ULL;
  for (const std::size_t n : {0u, 1u, 2u, 5u}) {
    const auto pts = SomeLivoxPoints(n);
    const Bytes cdr =
        bag::EncodeLivoxCustom(3, timebase, "livox_frame", pts, MessageEncoding::kCdr);
    const Bytes ros1 = bag::EncodeLivoxCustom(3, timebase, "livox_frame", pts);
    // CDR: header 4, then stamp 8, frame_id 4 + 12, timebase 8 (at 24), point_num 4, lidar_id
    // and rsvd 4, count 4: 44, then 20 bytes a point, 19 for the last.
    EXPECT_EQ(cdr.size(), 4u + 44u + (n == 0 ? 0 : 20 * (n - 1) + 19)) << n;
    EXPECT_EQ(ros1.size(), 4u + 8u + 4u + 11u + 8u + 4u + 4u + 4u + 19u * n) << n;
    for (const MessageEncoding enc : {MessageEncoding::kRos1, MessageEncoding::kCdr}) {
      bag::LidarDecodeState state;
      LidarFrame f;
      const Bytes& b = enc == MessageEncoding::kCdr ? cdr : ros1;
      bag::DecodeLivoxCustom(b.data(), b.size(), enc, LidarStream{}, &state, &f);
      ExpectLivoxFrame(f, pts, timebase);
    }
  }
  // The two-point message of formats.md: 85 bytes in ROS 1 (with an 11-character frame_id).
  EXPECT_EQ(bag::EncodeLivoxCustom(0, 0, "livox_frame", SomeLivoxPoints(2)).size(), 85u);
}

TEST(CdrMessages, LivoxCustomBigEndianBuiltByHand) {
  const auto pts = SomeLivoxPoints(3);
  BigEndianCdr m;
  const std::uint64_t timebase = 1600000000500000000ULL;
  m.Put<std::int32_t>(1600000000);
  m.Put<std::uint32_t>(500000000);
  m.Str("frame");
  m.Put<std::uint64_t>(timebase);
  m.Put<std::uint32_t>(3);
  m.Put<std::uint8_t>(1);
  m.Raw({0, 0, 0});
  m.Put<std::uint32_t>(3);
  for (const auto& p : pts) {
    m.Put<std::uint32_t>(p.offset_time);
    m.Put<float>(p.x);
    m.Put<float>(p.y);
    m.Put<float>(p.z);
    m.Raw({p.reflectivity, p.tag, p.line});
  }
  bag::LidarDecodeState state;
  LidarFrame f;
  bag::DecodeLivoxCustom(
      m.bytes().data(), m.bytes().size(), MessageEncoding::kCdr, LidarStream{}, &state, &f);
  ExpectLivoxFrame(f, pts, timebase);
}

/// A livox_ros_driver2 (xfer_format 0) PointCloud2: x y z intensity F32, tag U8, line U8,
/// timestamp F64 (absolute ns) at 18, packed in 26 bytes.
bag::PointCloud2 LivoxCloud(std::size_t n, double stamp_s, bool big_endian = false) {
  bag::PointCloud2 c;
  c.seq = 11;
  c.sec = static_cast<std::uint32_t>(stamp_s);
  c.nsec = static_cast<std::uint32_t>(std::llround((stamp_s - c.sec) * 1e9));
  c.frame_id = "livox_frame";
  c.height = 1;
  c.width = static_cast<std::uint32_t>(n);
  using F = bag::PointField;
  c.fields = {{"x", 0, F::kFloat32, 1},
              {"y", 4, F::kFloat32, 1},
              {"z", 8, F::kFloat32, 1},
              {"intensity", 12, F::kFloat32, 1},
              {"tag", 16, F::kUint8, 1},
              {"line", 17, F::kUint8, 1},
              {"timestamp", 18, F::kFloat64, 1}};
  c.is_bigendian = big_endian;
  c.point_step = 26;
  c.row_step = static_cast<std::uint32_t>(26 * n);
  c.data.resize(26 * n);
  const auto put = [&](std::size_t at, const void* v, std::size_t size) {
    const auto* p = static_cast<const std::uint8_t*>(v);
    for (std::size_t k = 0; k < size; ++k) c.data[at + k] = p[big_endian ? size - 1 - k : k];
  };
  for (std::size_t i = 0; i < n; ++i) {
    const float xyzi[4] = {1.0f + i, 2.0f - i, 0.5f * i, 7.0f + i};
    for (int k = 0; k < 4; ++k) put(26 * i + 4 * k, &xyzi[k], 4);
    c.data[26 * i + 16] = 0x10;
    c.data[26 * i + 17] = static_cast<std::uint8_t>(i % 4);
    const double t = (stamp_s + 1e-4 * static_cast<double>(i)) * 1e9;
    put(26 * i + 18, &t, 8);
  }
  return c;
}

void ExpectLivoxCloudFrame(const LidarFrame& f, std::size_t n, double stamp_s) {
  ASSERT_EQ(f.scan.points.size(), n);
  EXPECT_NEAR(f.stamp_s, stamp_s, 1e-6);
  for (std::size_t i = 0; i < n; ++i) {
    EXPECT_EQ(f.scan.points[i].x(), 1.0f + i);
    EXPECT_EQ(f.scan.points[i].y(), 2.0f - i);
    EXPECT_EQ(f.scan.points[i].z(), 0.5f * i);
    EXPECT_EQ(f.scan.intensity[i], 7.0f + i);
    EXPECT_EQ(f.ring[i], i % 4);
    EXPECT_NEAR(f.scan.times[i], stamp_s + 1e-4 * static_cast<double>(i), 1e-6);
  }
}

TEST(CdrMessages, PointCloud2RoundTrips) {
  const double stamp = 1700000000.25;
  const bag::PointCloud2 c = LivoxCloud(6, stamp);
  for (const MessageEncoding enc : {MessageEncoding::kRos1, MessageEncoding::kCdr}) {
    const Bytes b = bag::Encode(c, enc);
    bag::LidarDecodeState state;
    LidarFrame f;
    bag::DecodePointCloud2(b.data(), b.size(), enc, LidarStream{}, &state, &f);
    ExpectLivoxCloudFrame(f, 6, stamp);
    EXPECT_EQ(state.time.field, "timestamp");
    EXPECT_EQ(state.time.unit, "ns");
    EXPECT_EQ(state.time.reference, "absolute");
    const bag::PointCloud2 back = bag::DecodePointCloud2Message(b.data(), b.size(), enc);
    EXPECT_EQ(back.seq, enc == MessageEncoding::kRos1 ? c.seq : 0u);
    EXPECT_EQ(back.sec, c.sec);
    EXPECT_EQ(back.nsec, c.nsec);
    EXPECT_EQ(back.frame_id, c.frame_id);
    ASSERT_EQ(back.fields.size(), c.fields.size());
    for (std::size_t i = 0; i < c.fields.size(); ++i) {
      EXPECT_EQ(back.fields[i].name, c.fields[i].name);
      EXPECT_EQ(back.fields[i].offset, c.fields[i].offset);
      EXPECT_EQ(back.fields[i].datatype, c.fields[i].datatype);
      EXPECT_EQ(back.fields[i].count, c.fields[i].count);
    }
    EXPECT_EQ(back.data, c.data);
    EXPECT_EQ(back.point_step, 26u);
    EXPECT_EQ(back.row_step, 26u * 6);
    EXPECT_TRUE(back.is_dense);
  }
}

TEST(CdrMessages, PointCloud2BigEndianBuiltByHand) {
  const double stamp = 1600000123.5;
  const bag::PointCloud2 c = LivoxCloud(4, stamp, /*big_endian=*/true);
  BigEndianCdr m;
  m.Put<std::int32_t>(static_cast<std::int32_t>(c.sec));
  m.Put<std::uint32_t>(c.nsec);
  m.Str(c.frame_id);
  m.Put<std::uint32_t>(c.height);
  m.Put<std::uint32_t>(c.width);
  m.Put<std::uint32_t>(static_cast<std::uint32_t>(c.fields.size()));
  for (const auto& f : c.fields) {
    m.Str(f.name);
    m.Put<std::uint32_t>(f.offset);
    m.Put<std::uint8_t>(f.datatype);
    m.Put<std::uint32_t>(f.count);
  }
  m.Put<std::uint8_t>(1);
  m.Put<std::uint32_t>(c.point_step);
  m.Put<std::uint32_t>(c.row_step);
  m.Put<std::uint32_t>(static_cast<std::uint32_t>(c.data.size()));
  m.Raw(c.data);
  m.Put<std::uint8_t>(1);
  bag::LidarDecodeState state;
  LidarFrame f;
  bag::DecodePointCloud2(
      m.bytes().data(), m.bytes().size(), MessageEncoding::kCdr, LidarStream{}, &state, &f);
  ExpectLivoxCloudFrame(f, 4, stamp);
  // ROS 1 keeps rejecting big-endian point data.
  const Bytes ros1 = bag::Encode(c, MessageEncoding::kRos1);
  const auto e = ErrorOf([&] {
    bag::LidarDecodeState s;
    LidarFrame g;
    bag::DecodePointCloud2(ros1.data(), ros1.size(), LidarStream{}, &s, &g);
  });
  ASSERT_TRUE(e.has_value());
  EXPECT_TRUE(Contains(e->what(), "big-endian")) << e->what();
}

MotorMessage Motor(MotorMessageType type,
                   const Bytes& b,
                   MessageEncoding enc,
                   const std::string& joint = "",
                   const bag::StampedIntLayout& layout = {}) {
  MotorMessage m;
  bag::DecodeMotor(type, layout, b.data(), b.size(), enc, joint, &m);
  return m;
}

TEST(CdrMessages, MotorMessagesRoundTrip) {
  const bag::StampedIntLayout int32 =
      bag::ParseStampedIntDefinition(bag::kStampedInt32Type.ros2_definition);
  ASSERT_TRUE(int32.valid);
  EXPECT_EQ(int32.bytes, 4);
  EXPECT_TRUE(int32.is_signed);
  for (const MessageEncoding enc : {MessageEncoding::kRos1, MessageEncoding::kCdr}) {
    EXPECT_EQ(
        Motor(MotorMessageType::kString, bag::EncodeString("Position:12.5,Speed:3", enc), enc).raw,
        12.5);
    EXPECT_EQ(Motor(MotorMessageType::kFloat64, bag::EncodeFloat64(-0.75, enc), enc).raw, -0.75);
    EXPECT_EQ(Motor(MotorMessageType::kFloat32, bag::EncodeFloat32(1.5f, enc), enc).raw, 1.5);
    const Bytes js =
        bag::EncodeJointState(5, 1700000000.5, "base", {"a", "rotor", "c"}, {0.1, 2.25, -3.0}, enc);
    MotorMessage m = Motor(MotorMessageType::kJointState, js, enc, "rotor");
    EXPECT_EQ(m.raw, 2.25);
    EXPECT_DOUBLE_EQ(m.header_s, 1700000000.5);
    EXPECT_EQ(Motor(MotorMessageType::kJointState, js, enc).raw, 0.1);
    const auto e = ErrorOf([&] { Motor(MotorMessageType::kJointState, js, enc, "nope"); });
    ASSERT_TRUE(e.has_value());
    EXPECT_EQ(e->code(), ErrorCode::kInvalidInput);
    m = Motor(MotorMessageType::kStampedInt,
              bag::EncodeStampedInt32(1, 1650000000.125, "", -32000, enc),
              enc,
              "",
              int32);
    EXPECT_EQ(m.raw, -32000);
    EXPECT_DOUBLE_EQ(m.header_s, 1650000000.125);
  }
  // CDR JointState: the positions after a 1-character name are padded to 8.
  const Bytes js = bag::EncodeJointState(0, 1.0, "", {"j"}, {4.0}, MessageEncoding::kCdr);
  // stamp 8, frame_id 4+1 (13), count at 16, name 4+2 (26), count at 28, pad to 32, double,
  // velocity and effort counts.
  EXPECT_EQ(js.size(), 4u + 32u + 8u + 8u);
}

TEST(CdrMessages, MotorMessagesBigEndianBuiltByHand) {
  {
    BigEndianCdr m;
    m.Str("Position:-45.5");
    EXPECT_EQ(Motor(MotorMessageType::kString, m.bytes(), MessageEncoding::kCdr).raw, -45.5);
  }
  {
    BigEndianCdr m;
    m.Put<double>(3.25);
    EXPECT_EQ(Motor(MotorMessageType::kFloat64, m.bytes(), MessageEncoding::kCdr).raw, 3.25);
  }
  {
    BigEndianCdr m;
    m.Put<float>(-2.5f);
    EXPECT_EQ(Motor(MotorMessageType::kFloat32, m.bytes(), MessageEncoding::kCdr).raw, -2.5);
  }
  {
    BigEndianCdr m;
    m.Put<std::int32_t>(100);
    m.Put<std::uint32_t>(250000000);
    m.Str("odom");
    m.Put<std::uint32_t>(2);
    m.Str("j0");
    m.Str("rotor");
    m.Put<std::uint32_t>(2);
    m.Put<double>(1.0);
    m.Put<double>(-1.75);
    m.Put<std::uint32_t>(0);
    m.Put<std::uint32_t>(0);
    const MotorMessage r =
        Motor(MotorMessageType::kJointState, m.bytes(), MessageEncoding::kCdr, "rotor");
    EXPECT_EQ(r.raw, -1.75);
    EXPECT_DOUBLE_EQ(r.header_s, 100.25);
  }
  // Stamped integers of every width.
  const std::pair<const char*, double> kInts[] = {
      {"int8", -3}, {"uint16", 65000}, {"uint32", 4000000000.0}, {"int64", -5e12}};
  for (const auto& [type, value] : kInts) {
    const bag::StampedIntLayout layout =
        bag::ParseStampedIntDefinition(std::string("std_msgs/Header header\n") + type + " data\n");
    ASSERT_TRUE(layout.valid) << type;
    BigEndianCdr m;
    m.Put<std::int32_t>(7);
    m.Put<std::uint32_t>(0);
    m.Str("");
    switch (layout.bytes) {
      case 1:
        m.Put<std::int8_t>(static_cast<std::int8_t>(value));
        break;
      case 2:
        m.Put<std::uint16_t>(static_cast<std::uint16_t>(value));
        break;
      case 4:
        m.Put<std::uint32_t>(static_cast<std::uint32_t>(value));
        break;
      default:
        m.Put<std::int64_t>(static_cast<std::int64_t>(value));
    }
    const MotorMessage r =
        Motor(MotorMessageType::kStampedInt, m.bytes(), MessageEncoding::kCdr, "", layout);
    EXPECT_EQ(r.raw, value) << type;
    EXPECT_EQ(r.header_s, 7.0);
  }
}

// Every decoder, on its message cut short at every byte: kParse, never a crash.
TEST(CdrMessages, TruncatedAtEveryByteIsAParseError) {
  const bag::StampedIntLayout int32 =
      bag::ParseStampedIntDefinition(bag::kStampedInt32Type.ros2_definition);
  struct Case {
    const char* name;
    Bytes bytes;
    std::function<void(const Bytes&)> decode;
  };
  const auto lidar = [](bool livox) {
    return [livox](const Bytes& b) {
      bag::LidarDecodeState s;
      LidarFrame f;
      if (livox) {
        bag::DecodeLivoxCustom(b.data(), b.size(), MessageEncoding::kCdr, LidarStream{}, &s, &f);
      } else {
        bag::DecodePointCloud2(b.data(), b.size(), MessageEncoding::kCdr, LidarStream{}, &s, &f);
      }
    };
  };
  const auto motor = [&](MotorMessageType t) {
    return [t, int32](const Bytes& b) { Motor(t, b, MessageEncoding::kCdr, "", int32); };
  };
  const MessageEncoding cdr = MessageEncoding::kCdr;
  const std::vector<Case> cases = {
      {"CustomMsg", bag::EncodeLivoxCustom(1, 5, "f", SomeLivoxPoints(3), cdr), lidar(true)},
      {"PointCloud2", bag::Encode(LivoxCloud(3, 100.0), cdr), lidar(false)},
      {"String", bag::EncodeString("Position:1", cdr), motor(MotorMessageType::kString)},
      {"JointState",
       bag::EncodeJointState(0, 1.0, "f", {"a", "b"}, {1.0, 2.0}, cdr),
       motor(MotorMessageType::kJointState)},
      {"Float64", bag::EncodeFloat64(1.0, cdr), motor(MotorMessageType::kFloat64)},
      {"Float32", bag::EncodeFloat32(1.0f, cdr), motor(MotorMessageType::kFloat32)},
      {"StampedInt32",
       bag::EncodeStampedInt32(0, 1.0, "f", 3, cdr),
       motor(MotorMessageType::kStampedInt)},
      {"PointCloud2 message",
       bag::Encode(LivoxCloud(2, 100.0), cdr),
       [](const Bytes& b) {
         bag::DecodePointCloud2Message(b.data(), b.size(), MessageEncoding::kCdr);
       }},
  };
  for (const Case& c : cases) {
    ASSERT_FALSE(ErrorOf([&] { c.decode(c.bytes); }).has_value()) << c.name;
    // PointCloud2 ends with is_dense: its decoders need the last byte too. Every message here
    // ends with a field the decoder reads.
    for (std::size_t n = 0; n < c.bytes.size(); ++n) {
      const Bytes cut(c.bytes.begin(), c.bytes.begin() + static_cast<std::ptrdiff_t>(n));
      const auto e = ErrorOf([&] { c.decode(cut); });
      ASSERT_TRUE(e.has_value()) << c.name << " cut at " << n;
      EXPECT_EQ(e->code(), ErrorCode::kParse) << c.name << " cut at " << n << ": " << e->what();
    }
  }
}

TEST(CdrMessages, HugeCountsInMessagesAreParseErrors) {
  // A CustomMsg whose points count claims 2^32 - 1 points.
  Bytes b = bag::EncodeLivoxCustom(0, 0, "", {}, MessageEncoding::kCdr);
  ASSERT_GE(b.size(), 4u);
  std::memset(&b[b.size() - 4], 0xff, 4);
  const auto e = ErrorOf([&] {
    bag::LidarDecodeState s;
    LidarFrame f;
    bag::DecodeLivoxCustom(b.data(), b.size(), MessageEncoding::kCdr, LidarStream{}, &s, &f);
  });
  ASSERT_TRUE(e.has_value());
  EXPECT_EQ(e->code(), ErrorCode::kParse);
  // A JointState with 2^32 - 1 names.
  Bytes js = bag::EncodeJointState(0, 0.0, "", {}, {}, MessageEncoding::kCdr);
  std::memset(&js[4 + 8 + 8], 0xff, 4);  // after stamp and frame_id "" (4 + 1, padded to 8)
  const auto e2 = ErrorOf([&] { Motor(MotorMessageType::kJointState, js, MessageEncoding::kCdr); });
  ASSERT_TRUE(e2.has_value());
  EXPECT_EQ(e2->code(), ErrorCode::kParse) << e2->what();
}

// ---------------------------------------------------------------------------------------------
// Type recognition and the written types.
// ---------------------------------------------------------------------------------------------

TEST(Ros2Types, LidarAndMotorTypes) {
  EXPECT_EQ(bag::LidarTypeOfRos2("livox_ros_driver2/msg/CustomMsg"),
            LidarMessageType::kLivoxCustom);
  EXPECT_EQ(bag::LidarTypeOfRos2("livox_interfaces/msg/CustomMsg"), LidarMessageType::kLivoxCustom);
  EXPECT_EQ(bag::LidarTypeOfRos2("sensor_msgs/msg/PointCloud2"), LidarMessageType::kPointCloud2);
  EXPECT_FALSE(bag::LidarTypeOfRos2("sensor_msgs/PointCloud2").has_value());
  EXPECT_FALSE(bag::LidarTypeOfRos2("my_livox/msg/CustomMsg").has_value());
  std::string copy = bag::kLivoxCustomMsgType.ros2_definition;
  EXPECT_EQ(bag::LidarTypeOfRos2("my_livox/msg/CustomMsg", copy), LidarMessageType::kLivoxCustom);
  EXPECT_FALSE(bag::LidarTypeOfRos2("my_livox/msg/Other", copy).has_value());

  EXPECT_EQ(bag::MotorTypeOfRos2("std_msgs/msg/String", ""), MotorMessageType::kString);
  EXPECT_EQ(bag::MotorTypeOfRos2("sensor_msgs/msg/JointState", ""), MotorMessageType::kJointState);
  EXPECT_EQ(bag::MotorTypeOfRos2("std_msgs/msg/Float64", ""), MotorMessageType::kFloat64);
  EXPECT_EQ(bag::MotorTypeOfRos2("std_msgs/msg/Float32", ""), MotorMessageType::kFloat32);
  EXPECT_EQ(bag::MotorTypeOfRos2("limo_msgs/msg/StampedInt32", ""), MotorMessageType::kStampedInt);
  EXPECT_TRUE(bag::StampedIntLayoutOfRos2("limo_msgs/msg/StampedInt32", "").valid);
  EXPECT_EQ(bag::MotorTypeOfRos2("rig/msg/Counts", bag::kStampedInt32Type.ros2_definition),
            MotorMessageType::kStampedInt);
  EXPECT_FALSE(bag::MotorTypeOfRos2("rig/msg/Counts", "").has_value());
  EXPECT_FALSE(bag::MotorTypeOfRos2("std_msgs/msg/Int32", "int32 data\n").has_value());
}

TEST(Ros2Types, StampedIntDefinitionsInRos2msgForm) {
  const std::string with_deps =
      std::string("std_msgs/Header header\nuint16 data\n\n") + std::string(80, '=') +
      "\nMSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\n"
      "string frame_id\n" +
      std::string(80, '=') + "\nMSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n";
  bag::StampedIntLayout l = bag::ParseStampedIntDefinition(with_deps);
  EXPECT_TRUE(l.valid);
  EXPECT_EQ(l.bytes, 2);
  EXPECT_FALSE(l.is_signed);
  l = bag::ParseStampedIntDefinition("std_msgs/msg/Header header\nint64 counts # c\n");
  EXPECT_TRUE(l.valid);
  EXPECT_EQ(l.bytes, 8);
  l = bag::ParseStampedIntDefinition("std_msgs/Header header\nfloat64 data\n");
  EXPECT_FALSE(l.valid);
}

/// The schema rosbag2 stored for `type` in an MCAP file's summary (the Schema record's data).
std::string SchemaInMcap(const std::string& path, const std::string& type) {
  std::ifstream in(path, std::ios::binary);
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  // Schema record body: id u16, name (u32 length + bytes), encoding, data.
  const std::size_t at = file.find(type + std::string("\x07\x00\x00\x00ros2msg", 11));
  if (at == std::string::npos) return "";
  std::size_t p = at + type.size() + 11;
  std::uint32_t n = 0;
  std::memcpy(&n, file.data() + p, 4);
  return file.substr(p + 4, n);
}

TEST(Ros2Types, SchemasAreInTheFormRosbag2Writes) {
  // The String schema as rosbag2 recorded it in talker.mcap (no dependencies).
  const std::string recorded =
      SchemaInMcap(kRos2Data + "/talker_mcap/talker.mcap", "std_msgs/msg/String");
  ASSERT_FALSE(recorded.empty());
  EXPECT_EQ(recorded, bag::kStringType.ros2_definition);
  const std::string sep = "\n" + std::string(80, '=') + "\nMSG: ";
  const std::string pc2 = bag::kPointCloud2Type.ros2_definition;
  const std::size_t field = pc2.find(sep + "sensor_msgs/PointField\n");
  const std::size_t header = pc2.find(sep + "std_msgs/Header\n");
  const std::size_t time = pc2.find(sep + "builtin_interfaces/Time\n");
  EXPECT_TRUE(field != std::string::npos && header != std::string::npos &&
              time != std::string::npos && field < header && header < time);
  const std::string livox = bag::kLivoxCustomMsgType.ros2_definition;
  EXPECT_LT(livox.find(sep + "livox_ros_driver2/CustomPoint\n"),
            livox.find(sep + "std_msgs/Header\n"));
  EXPECT_NE(std::string(bag::kJointStateType.ros2_definition).find(sep + "std_msgs/Header\n"),
            std::string::npos);
  // Every written type: its decoder accepts it, and the stamped type parses.
  EXPECT_EQ(bag::LidarTypeOfRos2(bag::kLivoxCustomMsgType.ros2_type),
            LidarMessageType::kLivoxCustom);
  EXPECT_EQ(bag::LidarTypeOfRos2(bag::kPointCloud2Type.ros2_type), LidarMessageType::kPointCloud2);
  EXPECT_EQ(bag::MotorTypeOfRos2(bag::kStampedInt32Type.ros2_type,
                                 bag::kStampedInt32Type.ros2_definition),
            MotorMessageType::kStampedInt);
  EXPECT_TRUE(bag::ParseStampedIntDefinition(bag::kStampedInt32Type.ros1_definition).valid);
}

#ifdef LIMO_HAVE_ROS1_MSGS
template <class T>
Bytes Ros1Serialize(const T& m) {
  Bytes b(ros::serialization::serializationLength(m));
  ros::serialization::OStream out(b.data(), static_cast<std::uint32_t>(b.size()));
  ros::serialization::serialize(out, m);
  return b;
}

template <class T>
void ExpectRos1Info(const bag::MessageTypeInfo& info) {
  EXPECT_STREQ(info.ros1_type, ros::message_traits::DataType<T>::value());
  EXPECT_STREQ(info.ros1_md5, ros::message_traits::MD5Sum<T>::value());
  EXPECT_STREQ(info.ros1_definition, ros::message_traits::Definition<T>::value());
}

TEST(Ros1Messages, TypeInfoMatchesDebiansHeaders) {
  ExpectRos1Info<sensor_msgs::PointCloud2>(bag::kPointCloud2Type);
  ExpectRos1Info<sensor_msgs::JointState>(bag::kJointStateType);
  ExpectRos1Info<std_msgs::String>(bag::kStringType);
  ExpectRos1Info<std_msgs::Float64>(bag::kFloat64Type);
  ExpectRos1Info<std_msgs::Float32>(bag::kFloat32Type);
  EXPECT_STREQ(bag::kLivoxCustomMsgType.ros1_md5, bag::kLivoxCustomMsgMd5);
  EXPECT_STREQ(bag::kStampedInt32Type.ros1_md5, bag::kStampedInt32Md5);
}

TEST(Ros1Messages, EncodingsAreByteIdenticalToRosSerialization) {
  const bag::PointCloud2 c = LivoxCloud(5, 1700000001.75);
  sensor_msgs::PointCloud2 rc;
  rc.header.seq = c.seq;
  rc.header.stamp.sec = c.sec;
  rc.header.stamp.nsec = c.nsec;
  rc.header.frame_id = c.frame_id;
  rc.height = c.height;
  rc.width = c.width;
  for (const auto& f : c.fields) {
    sensor_msgs::PointField pf;
    pf.name = f.name;
    pf.offset = f.offset;
    pf.datatype = f.datatype;
    pf.count = f.count;
    rc.fields.push_back(pf);
  }
  rc.is_bigendian = c.is_bigendian;
  rc.point_step = c.point_step;
  rc.row_step = c.row_step;
  rc.data = c.data;
  rc.is_dense = c.is_dense;
  EXPECT_EQ(bag::Encode(c, MessageEncoding::kRos1), Ros1Serialize(rc));

  sensor_msgs::JointState js;
  js.header.seq = 9;
  js.header.stamp.sec = 1700000000;
  js.header.stamp.nsec = 500000000;
  js.header.frame_id = "base";
  js.name = {"a", "rotor"};
  js.position = {0.5, -1.25};
  EXPECT_EQ(bag::EncodeJointState(9, 1700000000.5, "base", js.name, js.position),
            Ros1Serialize(js));
  std_msgs::String s;
  s.data = "Position:12.5,";
  EXPECT_EQ(bag::EncodeString(s.data), Ros1Serialize(s));
  std_msgs::Float64 d;
  d.data = -3.5;
  EXPECT_EQ(bag::EncodeFloat64(d.data), Ros1Serialize(d));
  std_msgs::Float32 f;
  f.data = 0.25f;
  EXPECT_EQ(bag::EncodeFloat32(f.data), Ros1Serialize(f));
}
#endif

// ---------------------------------------------------------------------------------------------
// Messages rosbag2 wrote: test_msgs/msg/BasicTypes and Arrays (ros2/test_interface_files),
// as played back by rosbag2's play_end_to_end test (int32_value 123; bool_values true false
// true; string_values "Complex Hello1..3").
// ---------------------------------------------------------------------------------------------

std::vector<Bytes> MessagesOfTopic(const std::string& db, int topic_id) {
  sqlite3* h = nullptr;
  std::vector<Bytes> out;
  if (sqlite3_open_v2(("file:" + db + "?immutable=1").c_str(),
                      &h,
                      SQLITE_OPEN_READONLY | SQLITE_OPEN_URI,
                      nullptr) != SQLITE_OK) {
    sqlite3_close(h);
    return out;
  }
  sqlite3_stmt* st = nullptr;
  sqlite3_prepare_v2(
      h, "SELECT data FROM messages WHERE topic_id = ? ORDER BY timestamp", -1, &st, nullptr);
  sqlite3_bind_int(st, 1, topic_id);
  while (sqlite3_step(st) == SQLITE_ROW) {
    const auto* p = static_cast<const std::uint8_t*>(sqlite3_column_blob(st, 0));
    out.emplace_back(p, p + sqlite3_column_bytes(st, 0));
  }
  sqlite3_finalize(st);
  sqlite3_close(h);
  return out;
}

struct BasicTypes {
  bool b = false;
  std::uint8_t byte = 0, chr = 0;
  float f32 = 0;
  double f64 = 0;
  std::int8_t i8 = 0;
  std::uint8_t u8 = 0;
  std::int16_t i16 = 0;
  std::uint16_t u16 = 0;
  std::int32_t i32 = 0;
  std::uint32_t u32 = 0;
  std::int64_t i64 = 0;
  std::uint64_t u64 = 0;
};

BasicTypes ReadBasicTypes(CdrReader* r) {
  BasicTypes v;
  v.b = r->Bool();
  v.byte = r->U8();
  v.chr = r->U8();
  v.f32 = r->F32();
  v.f64 = r->F64();
  v.i8 = static_cast<std::int8_t>(r->U8());
  v.u8 = r->U8();
  v.i16 = static_cast<std::int16_t>(r->U16());
  v.u16 = r->U16();
  v.i32 = r->I32();
  v.u32 = r->U32();
  v.i64 = static_cast<std::int64_t>(r->U64());
  v.u64 = r->U64();
  return v;
}

const std::string kCdrTestDb = kRos2Data + "/cdr_test_sqlite3/cdr_test_0.db3";

TEST(Rosbag2Cdr, BasicTypesFieldByField) {
  const std::vector<Bytes> msgs = MessagesOfTopic(kCdrTestDb, 1);
  ASSERT_EQ(msgs.size(), 3u);
  for (const Bytes& m : msgs) {
    CdrReader r(m.data(), m.size());
    const BasicTypes v = ReadBasicTypes(&r);
    EXPECT_EQ(v.i32, 123);
    EXPECT_FALSE(v.b);
    EXPECT_EQ(v.f64, 0.0);
    EXPECT_EQ(v.u64, 0u);
    EXPECT_EQ(r.offset(), 48u);  // u64 at 40: every primitive aligned to its size
    EXPECT_EQ(r.remaining(), 0u);
  }
}

TEST(Rosbag2Cdr, ArraysFieldByField) {
  const std::vector<Bytes> msgs = MessagesOfTopic(kCdrTestDb, 2);
  ASSERT_EQ(msgs.size(), 4u);
  for (const Bytes& m : msgs) {
    CdrReader r(m.data(), m.size());
    std::vector<bool> bools;
    for (int i = 0; i < 3; ++i) bools.push_back(r.Bool());
    EXPECT_EQ(bools, (std::vector<bool>{true, false, true}));
    for (int i = 0; i < 3; ++i) EXPECT_EQ(r.U8(), 0);      // byte_values
    for (int i = 0; i < 3; ++i) EXPECT_EQ(r.U8(), 0);      // char_values
    for (int i = 0; i < 3; ++i) EXPECT_EQ(r.F32(), 0.0f);  // float32_values
    for (int i = 0; i < 3; ++i) EXPECT_EQ(r.F64(), 0.0);   // float64_values
    for (int i = 0; i < 6; ++i) r.U8();                    // int8, uint8
    for (int i = 0; i < 6; ++i) r.U16();                   // int16, uint16
    for (int i = 0; i < 6; ++i) r.U32();                   // int32, uint32
    for (int i = 0; i < 6; ++i) EXPECT_EQ(r.U64(), 0u);    // int64, uint64
    EXPECT_EQ(r.String(), "Complex Hello1");
    EXPECT_EQ(r.String(), "Complex Hello2");
    EXPECT_EQ(r.String(), "Complex Hello3");
    for (int i = 0; i < 3; ++i) EXPECT_EQ(ReadBasicTypes(&r).i32, 0);  // basic_types_values
    for (int i = 0; i < 3; ++i) r.U8();  // Constants: structure_needs_at_least_one_member
    for (int i = 0; i < 3; ++i) {        // Defaults, with their default values
      const BasicTypes d = ReadBasicTypes(&r);
      EXPECT_TRUE(d.b);
      EXPECT_EQ(d.byte, 50);
      EXPECT_EQ(d.chr, 100);
      EXPECT_EQ(d.f32, 1.125f);
      EXPECT_EQ(d.f64, 1.125);
      EXPECT_EQ(d.i8, -50);
      EXPECT_EQ(d.u8, 200);
      EXPECT_EQ(d.i16, -1000);
      EXPECT_EQ(d.u16, 2000);
      EXPECT_EQ(d.i32, -30000);
      EXPECT_EQ(d.u32, 60000u);
      EXPECT_EQ(d.i64, -40000000);
      EXPECT_EQ(d.u64, 50000000u);
    }
    // The *_values_default arrays.
    EXPECT_EQ(r.Bool(), false);
    EXPECT_EQ(r.Bool(), true);
    EXPECT_EQ(r.Bool(), false);
    EXPECT_EQ(r.U8(), 0);
    EXPECT_EQ(r.U8(), 1);
    EXPECT_EQ(r.U8(), 255);
    EXPECT_EQ(r.U8(), 0);
    EXPECT_EQ(r.U8(), 1);
    EXPECT_EQ(r.U8(), 127);
    EXPECT_EQ(r.F32(), 1.125f);
    EXPECT_EQ(r.F32(), 0.0f);
    EXPECT_EQ(r.F32(), -1.125f);
    EXPECT_EQ(r.F64(), 3.1415);
    EXPECT_EQ(r.F64(), 0.0);
    EXPECT_EQ(r.F64(), -3.1415);
    EXPECT_EQ(static_cast<std::int8_t>(r.U8()), 0);
    EXPECT_EQ(static_cast<std::int8_t>(r.U8()), 127);
    EXPECT_EQ(static_cast<std::int8_t>(r.U8()), -128);
    EXPECT_EQ(r.U8(), 0);
    EXPECT_EQ(r.U8(), 1);
    EXPECT_EQ(r.U8(), 255);
    EXPECT_EQ(static_cast<std::int16_t>(r.U16()), 0);
    EXPECT_EQ(static_cast<std::int16_t>(r.U16()), 32767);
    EXPECT_EQ(static_cast<std::int16_t>(r.U16()), -32768);
    EXPECT_EQ(r.U16(), 0);
    EXPECT_EQ(r.U16(), 1);
    EXPECT_EQ(r.U16(), 65535);
    EXPECT_EQ(r.I32(), 0);
    EXPECT_EQ(r.I32(), 2147483647);
    EXPECT_EQ(r.I32(), -2147483647 - 1);
    EXPECT_EQ(r.U32(), 0u);
    EXPECT_EQ(r.U32(), 1u);
    EXPECT_EQ(r.U32(), 4294967295u);
    EXPECT_EQ(static_cast<std::int64_t>(r.U64()), 0);
    EXPECT_EQ(static_cast<std::int64_t>(r.U64()), 9223372036854775807LL);
    EXPECT_EQ(static_cast<std::int64_t>(r.U64()), -9223372036854775807LL - 1);
    EXPECT_EQ(r.U64(), 0u);
    EXPECT_EQ(r.U64(), 1u);
    EXPECT_EQ(r.U64(), 18446744073709551615ULL);
    EXPECT_EQ(r.String(), "");
    EXPECT_EQ(r.String(), "max value");
    EXPECT_EQ(r.String(), "min value");
    EXPECT_EQ(r.I32(), 0);  // alignment_check
    EXPECT_EQ(r.remaining(), 0u);
  }
}

// ---------------------------------------------------------------------------------------------
// The ROS 2 CDR serializer of the npm registry (@foxglove/rosmsg2-serialization): the files
// tests/npm/cdr_reference.js writes (`write`, into a fresh directory, or the one LIMO_CDR_NPM_DIR
// names) are decoded here, and ours are written beside them and read by `cdr_reference.js check`.
// Skips without node and the packages of scripts/test.sh (fails with LIMO_REQUIRE_NPM=1).
// ---------------------------------------------------------------------------------------------

Bytes ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return Bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void WriteFile(const std::string& path, const Bytes& b) {
  std::ofstream out(path, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

TEST(NpmReference, DecodesTheReferenceSerializerAndWritesOurs) {
  const char* dir_env = std::getenv("LIMO_CDR_NPM_DIR");
  std::string dir;
  if (dir_env != nullptr) {
    dir = dir_env;
  } else {
    LIMO_NEED_NPM();
    dir = (std::filesystem::temp_directory_path() /
           ("limo_test_cdr_npm_" + std::to_string(::getpid())))
              .string();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const test::CliResult r = test::RunNode("cdr_reference.js", "write " + dir, dir);
    ASSERT_EQ(r.code, 0) << r.out << r.err;
  }
  const MessageEncoding cdr = MessageEncoding::kCdr;
  // The values cdr_reference.js writes (and checks in ours).
  const std::uint64_t timebase = 1700000000123456789ULL;
  const auto pts = SomeLivoxPoints(5);
  {
    const Bytes b = ReadFile(dir + "/ref_custom_msg.cdr");
    ASSERT_FALSE(b.empty());
    bag::LidarDecodeState s;
    LidarFrame f;
    bag::DecodeLivoxCustom(b.data(), b.size(), cdr, LidarStream{}, &s, &f);
    ExpectLivoxFrame(f, pts, timebase);
    EXPECT_EQ(b, bag::EncodeLivoxCustom(0, timebase, "livox_frame", pts, cdr));
  }
  {
    const Bytes b = ReadFile(dir + "/ref_point_cloud2.cdr");
    ASSERT_FALSE(b.empty());
    bag::LidarDecodeState s;
    LidarFrame f;
    bag::DecodePointCloud2(b.data(), b.size(), cdr, LidarStream{}, &s, &f);
    ExpectLivoxCloudFrame(f, 6, 1700000000.25);
    EXPECT_EQ(b, bag::Encode(LivoxCloud(6, 1700000000.25), cdr));
  }
  const bag::StampedIntLayout int32 =
      bag::ParseStampedIntDefinition(bag::kStampedInt32Type.ros2_definition);
  {
    const Bytes b = ReadFile(dir + "/ref_joint_state.cdr");
    const MotorMessage m = Motor(MotorMessageType::kJointState, b, cdr, "rotor");
    EXPECT_EQ(m.raw, 2.25);
    EXPECT_DOUBLE_EQ(m.header_s, 1700000000.5);
    EXPECT_EQ(b,
              bag::EncodeJointState(
                  0, 1700000000.5, "base", {"a", "rotor", "c"}, {0.1, 2.25, -3.0}, cdr));
  }
  {
    const Bytes b = ReadFile(dir + "/ref_string.cdr");
    EXPECT_EQ(Motor(MotorMessageType::kString, b, cdr).raw, 12.5);
    EXPECT_EQ(b, bag::EncodeString("Position:12.5,Speed:3", cdr));
  }
  {
    const Bytes b = ReadFile(dir + "/ref_float64.cdr");
    EXPECT_EQ(Motor(MotorMessageType::kFloat64, b, cdr).raw, -0.75);
    EXPECT_EQ(b, bag::EncodeFloat64(-0.75, cdr));
  }
  {
    const Bytes b = ReadFile(dir + "/ref_float32.cdr");
    EXPECT_EQ(Motor(MotorMessageType::kFloat32, b, cdr).raw, 1.5);
    EXPECT_EQ(b, bag::EncodeFloat32(1.5f, cdr));
  }
  {
    const Bytes b = ReadFile(dir + "/ref_stamped_int32.cdr");
    const MotorMessage m = Motor(MotorMessageType::kStampedInt, b, cdr, "", int32);
    EXPECT_EQ(m.raw, -32000);
    EXPECT_DOUBLE_EQ(m.header_s, 1650000000.125);
    EXPECT_EQ(b, bag::EncodeStampedInt32(0, 1650000000.125, "", -32000, cdr));
  }
  // Ours, for the reference deserializer.
  WriteFile(dir + "/limo_custom_msg.cdr",
            bag::EncodeLivoxCustom(0, timebase, "livox_frame", pts, cdr));
  WriteFile(dir + "/limo_point_cloud2.cdr", bag::Encode(LivoxCloud(6, 1700000000.25), cdr));
  WriteFile(
      dir + "/limo_joint_state.cdr",
      bag::EncodeJointState(0, 1700000000.5, "base", {"a", "rotor", "c"}, {0.1, 2.25, -3.0}, cdr));
  WriteFile(dir + "/limo_string.cdr", bag::EncodeString("Position:12.5,Speed:3", cdr));
  WriteFile(dir + "/limo_float64.cdr", bag::EncodeFloat64(-0.75, cdr));
  WriteFile(dir + "/limo_float32.cdr", bag::EncodeFloat32(1.5f, cdr));
  WriteFile(dir + "/limo_stamped_int32.cdr",
            bag::EncodeStampedInt32(0, 1650000000.125, "", -32000, cdr));
  // The schemas, for the reference definition parser.
  const std::pair<const char*, const bag::MessageTypeInfo*> schemas[] = {
      {"custom_msg", &bag::kLivoxCustomMsgType},
      {"point_cloud2", &bag::kPointCloud2Type},
      {"joint_state", &bag::kJointStateType},
      {"string", &bag::kStringType},
      {"float64", &bag::kFloat64Type},
      {"float32", &bag::kFloat32Type},
      {"stamped_int32", &bag::kStampedInt32Type}};
  for (const auto& [name, info] : schemas) {
    const std::string text = info->ros2_definition;
    WriteFile(dir + "/limo_" + name + ".msg", Bytes(text.begin(), text.end()));
  }
  if (dir_env == nullptr) {
    const test::CliResult r = test::RunNode("cdr_reference.js", "check " + dir, dir);
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    std::filesystem::remove_all(dir);
  }
}

}  // namespace
}  // namespace limo
