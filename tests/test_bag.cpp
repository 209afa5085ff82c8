// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Tests of the bag layer: the byte-level decoders, and bags written with the rosbag C++ writer in
// every LiDAR and motor layout (bag_fixtures.hpp) read back through the public API, as ROS 1 bags
// and converted to ROS 2 (MCAP and sqlite3, files and rosbag2 directories).

#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/query.h>
#include <rosbag/view.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <map>
#include <string>
#include <vector>

#include "bag/internal.hpp"
#include "bag_fixtures.hpp"
#include "limo/bag/assemble_frame.hpp"
#include "limo/bag/bag.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/storage.hpp"
#include "limo/bag/transcode.hpp"
#include "limo/core/error.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/sim/simulate.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;
using test::CatchError;
using test::Contains;
using test::kMilli;
using test::kSecond;
using test::LidarKind;
using test::MotorKind;
using test::Nanos;
using test::Seconds;

constexpr double kRadToDeg = 180.0 / M_PI;

InputConfig AllPoints() {
  InputConfig in;
  in.max_points = 0;
  return in;
}

std::size_t CountZero(const std::vector<test::SyntheticFrame>& frames) {
  std::size_t n = 0;
  for (const auto& f : frames)
    for (const auto& p : f.points) n += p.zero() ? 1 : 0;
  return n;
}

/// Every point equal (float32 exact), times within tol, intensity equal.
void ExpectScansEqual(const Scan& got, const Scan& want, double time_tol) {
  ASSERT_EQ(got.size(), want.size());
  ASSERT_EQ(got.times.size(), want.size());
  ASSERT_EQ(got.intensity.size(), want.intensity.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    ASSERT_EQ(got.points[i], want.points[i]) << "point " << i;
    ASSERT_NEAR(got.times[i], want.times[i], time_tol) << "point " << i;
    if (!want.intensity.empty()) {
      ASSERT_EQ(got.intensity[i], want.intensity[i]) << "point " << i;
    }
  }
}

/// A prefix of `bytes`, in a buffer of exactly that size (reads past it are caught by ASan).
std::vector<std::uint8_t> Prefix(const std::vector<std::uint8_t>& bytes, std::size_t n) {
  return std::vector<std::uint8_t>(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
}

/// Where a test bag is stored.
enum class Storage { kRos1, kMcapDirectory, kMcapLz4File, kMcapUnchunkedFile, kSqlite3Directory };
const char* Name(Storage s) {
  switch (s) {
    case Storage::kRos1:
      return "Ros1";
    case Storage::kMcapDirectory:
      return "McapDir";
    case Storage::kMcapLz4File:
      return "McapLz4";
    case Storage::kMcapUnchunkedFile:
      return "McapUnchunked";
    case Storage::kSqlite3Directory:
      return "Sqlite3Dir";
  }
  return "?";
}

/// The ROS 1 bag `ros1` as `storage` beside it (every topic converted to CDR by its definition,
/// as `limo assemble --out-format mcap` does); returns the new path (`ros1` for kRos1).
std::string Stored(const std::string& ros1, Storage storage) {
  if (storage == Storage::kRos1) return ros1;
  const std::string out =
      ros1 + "." + Name(storage) +
      (storage == Storage::kMcapLz4File || storage == Storage::kMcapUnchunkedFile ? ".mcap" : "");
  bag::SinkOptions o;
  o.rosbag2_directory = storage == Storage::kMcapDirectory || storage == Storage::kSqlite3Directory;
  if (storage == Storage::kMcapLz4File) {
    o.compression = "lz4";
    o.chunk_bytes = 4096;  // many chunks
  }
  if (storage == Storage::kMcapUnchunkedFile) o.chunk_bytes = 0;
  const auto source = bag::OpenMessageSource(ros1);
  const auto sink =
      bag::OpenMessageSink(out,
                           storage == Storage::kSqlite3Directory ? bag::StorageFormat::kSqlite3
                                                                 : bag::StorageFormat::kMcap,
                           o);
  std::vector<std::unique_ptr<bag::Transcoder>> convert;
  std::vector<std::size_t> ids;
  for (const bag::StoredTopic& t : source->topics()) {
    std::string why;
    convert.push_back(bag::MakeTranscoder(t, bag::MessageEncoding::kCdr, &why));
    if (!convert.back()) throw std::runtime_error(t.name + ": " + why);
    ids.push_back(sink->AddTopic(convert.back()->output_topic()));
  }
  std::vector<std::uint8_t> bytes;
  source->Read({},
               std::numeric_limits<std::int64_t>::min(),
               std::numeric_limits<std::int64_t>::max(),
               [&](const bag::StoredMessage& m) {
                 convert[m.topic]->Convert(m.data, m.size, &bytes);
                 sink->Write(ids[m.topic], m.log_ns, m.publish_ns, bytes.data(), bytes.size());
                 return true;
               });
  sink->Finish();
  return out;
}

test::RecordingOptions SmallRecording() {
  test::RecordingOptions o;
  o.frames = 5;
  o.points_per_frame = 240;
  return o;
}

// ---------------------------------------------------------------------------------------------
// Decoders on bytes

TEST(LivoxDecode, RoundTripWithHeaderAndTimebaseBases) {
  test::RecordingOptions o;
  o.frames = 1;
  o.points_per_frame = 40;
  o.zero_every = 7;
  const test::SyntheticFrame frame = test::MakeRecording(o).frames[0];
  const Nanos offset = 250 * kMilli;  // header.stamp - timebase
  const std::vector<std::uint8_t> bytes = test::LivoxBytes(frame, offset);
  const Scan want = test::ExpectedScan({frame});
  ASSERT_EQ(want.size(), 35u);

  LidarStream lidar;
  lidar.livox_time_base = LivoxTimeBase::kHeader;
  bag::LidarDecodeState state;
  LidarFrame f;
  bag::DecodeLivoxCustom(bytes.data(), bytes.size(), lidar, &state, &f);
  EXPECT_EQ(f.dropped_zero, 5u);
  EXPECT_EQ(f.dropped_nonfinite, 0u);
  EXPECT_NEAR(f.stamp_s, Seconds(frame.points.front().time + offset), 1e-9);
  Scan shifted = want;
  for (double& t : shifted.times) t += 0.25;
  ExpectScansEqual(f.scan, shifted, 1e-6);
  EXPECT_EQ(state.time.field, "offset_time");
  EXPECT_EQ(state.time.datatype, "uint32");
  EXPECT_EQ(state.time.unit, "ns");
  EXPECT_EQ(state.time.reference, "relative to header.stamp");
  // ring = line, in order
  std::vector<std::uint16_t> rings;
  for (const auto& p : frame.points)
    if (!p.zero()) rings.push_back(p.ring);
  EXPECT_EQ(f.ring, rings);

  lidar.livox_time_base = LivoxTimeBase::kTimebase;
  bag::LidarDecodeState state2;
  bag::DecodeLivoxCustom(bytes.data(), bytes.size(), lidar, &state2, &f);
  ExpectScansEqual(f.scan, want, 1e-6);
  EXPECT_EQ(state2.time.reference, "relative to timebase");
  EXPECT_EQ(f.dropped_zero, 5u);  // reset per frame, not accumulated
}

TEST(LivoxDecode, TruncatedAtEveryLengthIsAParseError) {
  test::RecordingOptions o;
  o.frames = 1;
  o.points_per_frame = 6;
  const std::vector<std::uint8_t> bytes = test::LivoxBytes(test::MakeRecording(o).frames[0]);
  for (std::size_t n = 0; n < bytes.size(); ++n) {
    const std::vector<std::uint8_t> cut = Prefix(bytes, n);
    bag::LidarDecodeState state;
    LidarFrame f;
    const Error e = CatchError([&] { bag::DecodeLivoxCustom(cut.data(), n, {}, &state, &f); });
    ASSERT_EQ(e.code(), ErrorCode::kParse) << "length " << n << ": " << e.what();
  }
  // A point array claiming 2^32-1 points is rejected before anything is allocated.
  std::vector<std::uint8_t> corrupt = bytes;
  const std::size_t count_at = bytes.size() - 6 * 19 - 4;
  const std::uint32_t huge = 0xffffffffu;
  std::memcpy(corrupt.data() + count_at, &huge, 4);
  bag::LidarDecodeState state;
  LidarFrame f;
  const Error e =
      CatchError([&] { bag::DecodeLivoxCustom(corrupt.data(), corrupt.size(), {}, &state, &f); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "corrupt")) << e.what();
}

TEST(PointCloud2Decode, TruncatedAtEveryLengthIsAParseError) {
  test::RecordingOptions o;
  o.frames = 1;
  o.points_per_frame = 4;
  const test::SyntheticFrame frame = test::MakeRecording(o).frames[0];
  for (LidarKind kind : {LidarKind::kLivoxPointCloud2,
                         LidarKind::kOuster,
                         LidarKind::kVelodyne,
                         LidarKind::kHesai}) {
    const std::vector<std::uint8_t> bytes = test::PointCloud2Bytes(kind, frame);
    {
      bag::LidarDecodeState state;
      LidarFrame f;
      bag::DecodePointCloud2(bytes.data(), bytes.size(), {}, &state, &f);
      ASSERT_EQ(f.scan.size(), 4u) << test::Name(kind);
    }
    for (std::size_t n = 0; n < bytes.size(); ++n) {
      const std::vector<std::uint8_t> cut = Prefix(bytes, n);
      bag::LidarDecodeState state;
      LidarFrame f;
      const Error e = CatchError([&] { bag::DecodePointCloud2(cut.data(), n, {}, &state, &f); });
      ASSERT_EQ(e.code(), ErrorCode::kParse)
          << test::Name(kind) << " length " << n << " of " << bytes.size() << ": " << e.what();
    }
  }
}

TEST(PointCloud2Decode, RejectsBadLayouts) {
  test::RecordingOptions o;
  o.frames = 1;
  o.points_per_frame = 8;
  const test::SyntheticFrame frame = test::MakeRecording(o).frames[0];
  const sensor_msgs::PointCloud2 good = test::MakePointCloud2(LidarKind::kHesai, frame);
  const auto decode = [](const sensor_msgs::PointCloud2& c, const LidarStream& lidar = {}) {
    return CatchError([&] {
      const std::vector<std::uint8_t> b = test::Serialize(c);
      bag::LidarDecodeState state;
      LidarFrame f;
      bag::DecodePointCloud2(b.data(), b.size(), lidar, &state, &f);
    });
  };
  {
    sensor_msgs::PointCloud2 c = good;
    c.is_bigendian = true;
    const Error e = decode(c);
    EXPECT_EQ(e.code(), ErrorCode::kParse);
    EXPECT_TRUE(Contains(e.what(), "big-endian")) << e.what();
  }
  {
    sensor_msgs::PointCloud2 c = good;
    c.fields.erase(c.fields.begin() + 2);  // z
    const Error e = decode(c);
    EXPECT_EQ(e.code(), ErrorCode::kParse);
    EXPECT_TRUE(Contains(e.what(), "x y z")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "intensity timestamp ring")) << e.what();  // lists fields
  }
  {
    sensor_msgs::PointCloud2 c = good;
    c.fields[0].datatype = sensor_msgs::PointField::UINT16;  // x not floating point
    EXPECT_EQ(decode(c).code(), ErrorCode::kParse);
  }
  {
    sensor_msgs::PointCloud2 c = good;
    c.fields[1].offset = c.point_step - 2;  // y outside the point
    EXPECT_EQ(decode(c).code(), ErrorCode::kParse);
  }
  {
    sensor_msgs::PointCloud2 c = good;
    c.data.resize(c.data.size() - 1);  // shorter than width * point_step
    const Error e = decode(c);
    EXPECT_EQ(e.code(), ErrorCode::kParse);
    EXPECT_TRUE(Contains(e.what(), "too short")) << e.what();
  }
  {
    sensor_msgs::PointCloud2 c = good;
    c.row_step = c.point_step * c.width - 1;
    EXPECT_EQ(decode(c).code(), ErrorCode::kParse);
  }
  {
    sensor_msgs::PointCloud2 c = good;
    c.height = 2;  // claims twice the points the data holds
    EXPECT_EQ(decode(c).code(), ErrorCode::kParse);
  }
  {
    sensor_msgs::PointCloud2 c = good;
    c.fields.erase(c.fields.begin() + 4);  // timestamp
    const Error e = decode(c);
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
    EXPECT_TRUE(Contains(e.what(), "time field")) << e.what();
  }
  {
    LidarStream lidar;
    lidar.time_field = "offset_time";
    const Error e = decode(good, lidar);
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
    EXPECT_TRUE(Contains(e.what(), "'offset_time'")) << e.what();
  }
  // and the good one decodes
  const std::vector<std::uint8_t> b = test::Serialize(good);
  bag::LidarDecodeState state;
  LidarFrame f;
  bag::DecodePointCloud2(b.data(), b.size(), {}, &state, &f);
  EXPECT_EQ(f.scan.size(), 8u);
}

TEST(PointCloud2Decode, AllZeroFrameDecidesNothing) {
  test::RecordingOptions o;
  o.frames = 1;
  o.points_per_frame = 4;
  o.zero_every = 1;  // every point a no-return
  const test::SyntheticFrame frame = test::MakeRecording(o).frames[0];
  const std::vector<std::uint8_t> b = test::PointCloud2Bytes(LidarKind::kOuster, frame);
  bag::LidarDecodeState state;
  LidarFrame f;
  bag::DecodePointCloud2(b.data(), b.size(), {}, &state, &f);
  EXPECT_EQ(f.scan.size(), 0u);
  EXPECT_EQ(f.dropped_zero, 4u);
  EXPECT_FALSE(state.decided);
}

TEST(MotorDecode, ValuesAndStampsOfEveryType) {
  test::MotorSample s;
  s.stamp = 1700000000 * kSecond + 987654321;
  s.receive = s.stamp + 3 * kMilli;
  s.angle_rad = 1.2345678901234;
  const bag::StampedIntLayout int32_layout =
      bag::ParseStampedIntDefinition(bag::kStampedInt32Definition);
  ASSERT_TRUE(int32_layout.valid);
  for (MotorKind kind : {MotorKind::kString,
                         MotorKind::kJointState,
                         MotorKind::kFloat64,
                         MotorKind::kFloat32,
                         MotorKind::kStampedInt}) {
    const std::vector<std::uint8_t> b = test::MotorBytes(kind, s, 3);
    MotorMessage m;
    bag::DecodeMotor(
        static_cast<MotorMessageType>(kind), int32_layout, b.data(), b.size(), "motor_joint", &m);
    EXPECT_EQ(m.raw, test::RawMotorValue(kind, s.angle_rad)) << test::Name(kind);
    if (kind == MotorKind::kJointState || kind == MotorKind::kStampedInt) {
      EXPECT_NEAR(m.header_s, Seconds(s.stamp), 1e-6) << test::Name(kind);
    } else {
      EXPECT_TRUE(std::isnan(m.header_s)) << test::Name(kind);
    }
  }
  EXPECT_EQ(test::RawMotorValue(MotorKind::kStampedInt, s.angle_rad),
            std::llround(s.angle_rad / (2.0 * M_PI) * 65536.0));
  // JointState: the first joint when none is named; a missing joint names the ones there are.
  const std::vector<std::uint8_t> j = test::MotorBytes(MotorKind::kJointState, s);
  MotorMessage m;
  bag::DecodeMotor(MotorMessageType::kJointState, {}, j.data(), j.size(), "", &m);
  EXPECT_EQ(m.raw, 100.0);
  bag::DecodeMotor(MotorMessageType::kJointState, {}, j.data(), j.size(), "camera_joint", &m);
  EXPECT_EQ(m.raw, 102.0);
  const Error e = CatchError([&] {
    bag::DecodeMotor(MotorMessageType::kJointState, {}, j.data(), j.size(), "spinner", &m);
  });
  EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  for (const char* name : {"spinner", "base_link_joint", "motor_joint", "camera_joint"})
    EXPECT_TRUE(Contains(e.what(), name)) << e.what();
  // JointState with a name but no position for it
  sensor_msgs::JointState js;
  js.name = {"a", "motor_joint"};
  js.position = {1.0};
  const std::vector<std::uint8_t> short_js = test::Serialize(js);
  EXPECT_EQ(
      CatchError([&] {
        bag::DecodeMotor(
            MotorMessageType::kJointState, {}, short_js.data(), short_js.size(), "motor_joint", &m);
      }).code(),
      ErrorCode::kInvalidInput);
  // A String without a number
  std_msgs::String text;
  text.data = "Speed:fast";
  const std::vector<std::uint8_t> t = test::Serialize(text);
  const Error te = CatchError(
      [&] { bag::DecodeMotor(MotorMessageType::kString, {}, t.data(), t.size(), "", &m); });
  EXPECT_EQ(te.code(), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Contains(te.what(), "Speed:fast")) << te.what();
}

TEST(MotorDecode, TruncatedMessagesAreParseErrors) {
  test::MotorSample s;
  s.stamp = 1700000000 * kSecond + 5;
  s.angle_rad = 0.5;
  const bag::StampedIntLayout layout = bag::ParseStampedIntDefinition(bag::kStampedInt32Definition);
  for (MotorKind kind : {MotorKind::kString,
                         MotorKind::kJointState,
                         MotorKind::kFloat64,
                         MotorKind::kFloat32,
                         MotorKind::kStampedInt}) {
    const std::vector<std::uint8_t> b = test::MotorBytes(kind, s);
    // JointState: velocity and effort (two empty arrays, 8 bytes) are never read
    const std::size_t needed = kind == MotorKind::kJointState ? b.size() - 8 : b.size();
    for (std::size_t n = 0; n < needed; ++n) {
      const std::vector<std::uint8_t> cut = Prefix(b, n);
      MotorMessage m;
      const Error e = CatchError([&] {
        bag::DecodeMotor(
            static_cast<MotorMessageType>(kind), layout, cut.data(), n, "motor_joint", &m);
      });
      ASSERT_EQ(e.code(), ErrorCode::kParse) << test::Name(kind) << " length " << n;
    }
  }
}

TEST(ParsePositionString, Forms) {
  double v = -1.0;
  EXPECT_TRUE(bag::ParsePositionString("Position:12.5,Speed:3", &v));
  EXPECT_EQ(v, 12.5);
  v = -1.0;
  EXPECT_TRUE(bag::ParsePositionString("12.5", &v));
  EXPECT_EQ(v, 12.5);
  EXPECT_TRUE(bag::ParsePositionString("Position: -7.25 ,Speed:3", &v));
  EXPECT_EQ(v, -7.25);
  EXPECT_TRUE(bag::ParsePositionString("angle:1e-3", &v));
  EXPECT_EQ(v, 1e-3);
  v = 99.0;
  EXPECT_FALSE(bag::ParsePositionString("Position:,", &v));
  EXPECT_FALSE(bag::ParsePositionString("abc", &v));
  EXPECT_FALSE(bag::ParsePositionString("", &v));
  EXPECT_FALSE(bag::ParsePositionString("Position:12.5abc", &v));
  EXPECT_FALSE(bag::ParsePositionString("Position:nan", &v));
  EXPECT_FALSE(bag::ParsePositionString("Position:inf", &v));
  EXPECT_EQ(v, 99.0);  // untouched on failure
}

TEST(ParseStampedIntDefinition, ValidAndInvalid) {
  const std::string header_def =
      "\n================================================================================\n"
      "MSG: std_msgs/Header\n"
      "uint32 seq\n"
      "time stamp\n"
      "string frame_id\n";
  bag::StampedIntLayout l =
      bag::ParseStampedIntDefinition("Header header\nint32 data\n" + header_def);
  EXPECT_TRUE(l.valid);
  EXPECT_EQ(l.bytes, 4);
  EXPECT_TRUE(l.is_signed);
  l = bag::ParseStampedIntDefinition(bag::kStampedInt32Definition);
  EXPECT_TRUE(l.valid);
  EXPECT_EQ(l.bytes, 4);
  l = bag::ParseStampedIntDefinition(
      "# encoder counts\n\nstd_msgs/Header header   # when\n  uint16 count # per turn\n" +
      header_def);
  EXPECT_TRUE(l.valid);
  EXPECT_EQ(l.bytes, 2);
  EXPECT_FALSE(l.is_signed);
  l = bag::ParseStampedIntDefinition("Header header\nint32 FULL_TURN=65536\nuint64 counts\n");
  EXPECT_TRUE(l.valid);  // constants are not fields
  EXPECT_EQ(l.bytes, 8);
  EXPECT_FALSE(l.is_signed);
  l = bag::ParseStampedIntDefinition("Header header\nint8 c\n");
  EXPECT_TRUE(l.valid);
  EXPECT_EQ(l.bytes, 1);
  EXPECT_TRUE(l.is_signed);

  for (const std::string& bad : {std::string("Header header\nint32 data\nint32 more\n"),
                                 std::string("Header header\nfloat64 data\n"),
                                 std::string("Header header\nfloat32 data\n") + header_def,
                                 std::string("int32 data\n"),
                                 std::string("int32 data\nHeader header\n"),
                                 std::string("Header header\n") + header_def,
                                 std::string("Header header\nint32[] data\n"),
                                 std::string("")}) {
    EXPECT_FALSE(bag::ParseStampedIntDefinition(bad).valid) << bad;
  }
}

// ---------------------------------------------------------------------------------------------
// Every LiDAR layout read back from a bag

struct KindCase {
  LidarKind lidar;
  MotorKind motor;
  const char* field;
  const char* datatype;
  const char* unit;
  const char* reference;
};

class BagKinds : public ::testing::TestWithParam<std::tuple<KindCase, Storage>> {};

TEST_P(BagKinds, PointsTimesAndEncoderReadBackExactly) {
  const KindCase& k = std::get<0>(GetParam());
  const Storage storage = std::get<1>(GetParam());
  const std::string ros1 = test::MakeTempDir(test::Name(k.lidar)) + "/rec.bag";
  test::RecordingOptions o = SmallRecording();
  o.zero_every = 11;
  const test::SyntheticRecording rec = test::MakeRecording(o);
  test::BagLayout layout;
  layout.lidar = k.lidar;
  layout.motor = k.motor;
  test::WriteBag(ros1, rec, layout);
  const std::string path = Stored(ros1, storage);
  const bool ros2 = storage != Storage::kRos1;
  const Rig rig = test::RigFor(layout);

  const BagData data = ReadBag(path, rig, AllPoints());
  const Scan want = test::ExpectedScan(rec.frames);
  ExpectScansEqual(data.scan, want, 1e-6);
  const BagReadInfo& info = data.info;
  EXPECT_EQ(info.points, want.size());
  EXPECT_EQ(info.lidar_messages, rec.frames.size());
  EXPECT_EQ(info.dropped_zero, CountZero(rec.frames));
  EXPECT_GT(info.dropped_zero, 0u);
  EXPECT_EQ(info.dropped_nonfinite, 0u);
  EXPECT_FALSE(info.stopped_at_max_points);
  EXPECT_NEAR(info.window_begin_s, Seconds(rec.frames.front().receive), 1e-9);
  EXPECT_NEAR(info.window_end_s, Seconds(rec.frames.back().receive), 1e-9);
  // streams
  const bool livox = k.lidar == LidarKind::kLivoxV1 || k.lidar == LidarKind::kLivoxV2;
  EXPECT_EQ(info.streams.lidar_topic, "/lidar");
  EXPECT_EQ(info.streams.lidar_type,
            livox ? LidarMessageType::kLivoxCustom : LidarMessageType::kPointCloud2);
  const std::string datatype = k.lidar == LidarKind::kLivoxV1   ? "livox_ros_driver/CustomMsg"
                               : k.lidar == LidarKind::kLivoxV2 ? "livox_ros_driver2/CustomMsg"
                                                                : "sensor_msgs/PointCloud2";
  EXPECT_EQ(info.streams.lidar_datatype, ros2 ? bag::Ros2TypeName(datatype) : datatype);
  EXPECT_EQ(info.streams.motor_topic, "/motor");
  EXPECT_EQ(info.streams.motor_type, static_cast<MotorMessageType>(k.motor));
  const bool header = k.motor == MotorKind::kJointState || k.motor == MotorKind::kStampedInt;
  EXPECT_EQ(info.streams.motor_stamp, header ? StampSource::kHeader : StampSource::kReceive);
  // how the times were read
  EXPECT_EQ(info.time.field, k.field);
  EXPECT_EQ(info.time.datatype, k.datatype);
  EXPECT_EQ(info.time.unit, k.unit);
  EXPECT_EQ(info.time.reference, k.reference);
  // encoder: raw values in the recorded units, stamped by header or receive time
  ASSERT_EQ(data.encoder.size(), rec.motor.size());
  EXPECT_EQ(info.motor_messages, rec.motor.size());
  EXPECT_EQ(info.motor_duplicates, 0u);
  EXPECT_EQ(info.motor_reordered, 0u);
  for (std::size_t i = 0; i < rec.motor.size(); ++i) {
    const test::MotorSample& s = rec.motor[i];
    ASSERT_NEAR(data.encoder.times[i], Seconds(header ? s.stamp : s.receive), 1e-6) << i;
    ASSERT_EQ(data.encoder.angles[i], test::RawMotorValue(k.motor, s.angle_rad)) << i;
  }

  // Frame by frame: header stamps, receive times, rings, per-frame no-return counts.
  const BagReader reader(path);
  const BagSummary& sum = reader.summary();
  ASSERT_EQ(sum.topics.size(), 2u);
  EXPECT_EQ(sum.topics[0].name, "/lidar");  // sorted by name
  EXPECT_TRUE(sum.topics[0].lidar.has_value());
  EXPECT_FALSE(sum.topics[0].motor.has_value());
  EXPECT_EQ(sum.topics[0].messages, rec.frames.size());
  EXPECT_EQ(sum.topics[1].name, "/motor");
  EXPECT_TRUE(sum.topics[1].motor.has_value());
  EXPECT_FALSE(sum.topics[1].lidar.has_value());
  EXPECT_EQ(sum.topics[1].messages, rec.motor.size());
  EXPECT_EQ(sum.messages, rec.frames.size() + rec.motor.size());
  EXPECT_NEAR(sum.start_s, Seconds(rec.motor.front().receive), 1e-9);
  EXPECT_NEAR(sum.end_s, Seconds(rec.motor.back().receive), 1e-9);
  const BagStreams streams = reader.Resolve(rig.lidar, rig.motor_stream);
  std::size_t index = 0;
  reader.ForEachLidarFrame(streams, rig.lidar, -HUGE_VAL, HUGE_VAL, [&](LidarFrame& f) {
    const test::SyntheticFrame& sf = rec.frames.at(index++);
    EXPECT_NEAR(f.receive_s, Seconds(sf.receive), 1e-9);
    EXPECT_NEAR(f.stamp_s, Seconds(test::HeaderStamp(k.lidar, sf)), 1e-9);
    std::vector<std::uint16_t> rings;
    for (const auto& p : sf.points)
      if (!p.zero()) rings.push_back(p.ring);
    EXPECT_EQ(f.ring, rings);
    EXPECT_EQ(f.dropped_zero, CountZero({sf}));
    return true;
  });
  EXPECT_EQ(index, rec.frames.size());
}

INSTANTIATE_TEST_SUITE_P(EveryLidarLayout,
                         BagKinds,
                         ::testing::Combine(::testing::Values(KindCase{LidarKind::kLivoxV1,
                                                                       MotorKind::kString,
                                                                       "offset_time",
                                                                       "uint32",
                                                                       "ns",
                                                                       "relative to header.stamp"},
                                                              KindCase{LidarKind::kLivoxV2,
                                                                       MotorKind::kJointState,
                                                                       "offset_time",
                                                                       "uint32",
                                                                       "ns",
                                                                       "relative to header.stamp"},
                                                              KindCase{LidarKind::kLivoxPointCloud2,
                                                                       MotorKind::kFloat64,
                                                                       "timestamp",
                                                                       "float64",
                                                                       "ns",
                                                                       "absolute"},
                                                              KindCase{LidarKind::kOuster,
                                                                       MotorKind::kFloat32,
                                                                       "t",
                                                                       "uint32",
                                                                       "ns",
                                                                       "relative to header.stamp"},
                                                              KindCase{LidarKind::kVelodyne,
                                                                       MotorKind::kStampedInt,
                                                                       "time",
                                                                       "float32",
                                                                       "s",
                                                                       "relative to header.stamp"},
                                                              KindCase{LidarKind::kHesai,
                                                                       MotorKind::kString,
                                                                       "timestamp",
                                                                       "float64",
                                                                       "s",
                                                                       "absolute"}),
                                            ::testing::Values(Storage::kRos1,
                                                              Storage::kMcapDirectory,
                                                              Storage::kMcapLz4File,
                                                              Storage::kMcapUnchunkedFile,
                                                              Storage::kSqlite3Directory)),
                         [](const ::testing::TestParamInfo<std::tuple<KindCase, Storage>>& p) {
                           const KindCase& k = std::get<0>(p.param);
                           return std::string(test::Name(k.lidar)) + "_" + test::Name(k.motor) +
                                  "_" + Name(std::get<1>(p.param));
                         });

// ---------------------------------------------------------------------------------------------
// Motor stamps and time-field overrides

/// Encoder times of a bag read with `stamp`.
std::vector<double> EncoderTimes(const std::string& path, Rig rig, StampSource stamp) {
  rig.motor_stream.stamp = stamp;
  return ReadBag(path, rig, AllPoints()).encoder.times;
}

TEST(BagMotorStamp, AutoHeaderAndReceive) {
  const std::string dir = test::MakeTempDir("stamps");
  const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  std::vector<double> header, receive;
  for (const auto& s : rec.motor) {
    header.push_back(Seconds(s.stamp));
    receive.push_back(Seconds(s.receive));
  }
  const auto expect_times = [](const std::vector<double>& got, const std::vector<double>& want) {
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < want.size(); ++i) ASSERT_NEAR(got[i], want[i], 1e-6) << i;
  };
  for (MotorKind kind : {MotorKind::kString,
                         MotorKind::kJointState,
                         MotorKind::kFloat64,
                         MotorKind::kFloat32,
                         MotorKind::kStampedInt}) {
    SCOPED_TRACE(test::Name(kind));
    const std::string path = dir + "/" + test::Name(kind) + ".bag";
    test::BagLayout layout;
    layout.motor = kind;
    test::WriteBag(path, rec, layout);
    const Rig rig = test::RigFor(layout);
    const bool has_header = kind == MotorKind::kJointState || kind == MotorKind::kStampedInt;
    expect_times(EncoderTimes(path, rig, StampSource::kAuto), has_header ? header : receive);
    expect_times(EncoderTimes(path, rig, StampSource::kReceive), receive);
    if (has_header) {
      expect_times(EncoderTimes(path, rig, StampSource::kHeader), header);
    } else {
      const Error e = CatchError([&] { EncoderTimes(path, rig, StampSource::kHeader); });
      EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
      EXPECT_TRUE(Contains(e.what(), "no header")) << e.what();
    }
  }
}

/// Reads a bag of `kind` with the LiDAR settings `lidar` (topic filled in).
BagData ReadWith(const std::string& path, const test::BagLayout& layout, LidarStream lidar) {
  Rig rig = test::RigFor(layout);
  lidar.topic = layout.lidar_topic;
  rig.lidar = lidar;
  return ReadBag(path, rig, AllPoints());
}

TEST(BagTimeOverrides, FieldUnitAndReferenceChangeTheInterpretation) {
  const std::string dir = test::MakeTempDir("overrides");
  const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  const Scan want = test::ExpectedScan(rec.frames);
  // per point: its frame's header stamp, its raw time and range, in ReadBag's order
  const auto per_point = [&](LidarKind kind,
                             const std::function<double(Nanos, const test::SyntheticPoint&)>& f) {
    std::vector<double> out;
    for (const auto& fr : rec.frames)
      for (const auto& p : fr.points)
        if (!p.zero()) out.push_back(f(test::HeaderStamp(kind, fr), p));
    return out;
  };
  const auto expect_times = [](const BagData& d, const std::vector<double>& t, double tol) {
    ASSERT_EQ(d.scan.size(), t.size());
    for (std::size_t i = 0; i < t.size(); ++i) ASSERT_NEAR(d.scan.times[i], t[i], tol) << i;
  };

  test::BagLayout hesai;
  hesai.lidar = LidarKind::kHesai;
  const std::string hesai_path = dir + "/hesai.bag";
  test::WriteBag(hesai_path, rec, hesai);
  {
    // an absolute field read as relative: header.stamp + absolute time (about 3.4e9 s)
    LidarStream l;
    l.time_reference = TimeReference::kRelative;
    const BagData d = ReadWith(hesai_path, hesai, l);
    EXPECT_EQ(d.info.time.reference, "relative to header.stamp");
    expect_times(d,
                 per_point(LidarKind::kHesai,
                           [](Nanos stamp, const test::SyntheticPoint& p) {
                             return Seconds(stamp) + Seconds(p.time);
                           }),
                 1e-5);
    // forced absolute: as detected
    l.time_reference = TimeReference::kAbsolute;
    expect_times(ReadWith(hesai_path, hesai, l), want.times, 1e-6);
    // the same field read as milliseconds
    l.time_reference = TimeReference::kAbsolute;
    l.time_unit = TimeUnit::kMilliseconds;
    const BagData ms = ReadWith(hesai_path, hesai, l);
    EXPECT_EQ(ms.info.time.unit, "ms");
    expect_times(
        ms,
        per_point(LidarKind::kHesai,
                  [](Nanos, const test::SyntheticPoint& p) { return 1e-3 * Seconds(p.time); }),
        1e-6);
  }

  test::BagLayout ouster;
  ouster.lidar = LidarKind::kOuster;
  const std::string ouster_path = dir + "/ouster.bag";
  test::WriteBag(ouster_path, rec, ouster);
  {
    // t read as microseconds instead of nanoseconds
    LidarStream l;
    l.time_unit = TimeUnit::kMicroseconds;
    const BagData d = ReadWith(ouster_path, ouster, l);
    EXPECT_EQ(d.info.time.field, "t");
    EXPECT_EQ(d.info.time.unit, "us");
    EXPECT_EQ(d.info.time.reference, "relative to header.stamp");
    expect_times(d,
                 per_point(LidarKind::kOuster,
                           [](Nanos stamp, const test::SyntheticPoint& p) {
                             return Seconds(stamp) + 1e-6 * static_cast<double>(p.time - stamp);
                           }),
                 1e-6);
    // another field named as the time field: range [mm] taken as ns after the header stamp
    LidarStream r;
    r.time_field = "range";
    const BagData dr = ReadWith(ouster_path, ouster, r);
    EXPECT_EQ(dr.info.time.field, "range");
    EXPECT_EQ(dr.info.time.datatype, "uint32");
    EXPECT_EQ(dr.info.time.unit, "ns");
    expect_times(dr,
                 per_point(LidarKind::kOuster,
                           [](Nanos stamp, const test::SyntheticPoint& p) {
                             return Seconds(stamp) + 1e-9 * p.range_mm;
                           }),
                 1e-6);
  }

  test::BagLayout velodyne;
  velodyne.lidar = LidarKind::kVelodyne;
  const std::string velodyne_path = dir + "/velodyne.bag";
  test::WriteBag(velodyne_path, rec, velodyne);
  {
    // negative relative times read as absolute: small negative numbers
    LidarStream l;
    l.time_reference = TimeReference::kAbsolute;
    const BagData d = ReadWith(velodyne_path, velodyne, l);
    EXPECT_EQ(d.info.time.reference, "absolute");
    expect_times(d,
                 per_point(LidarKind::kVelodyne,
                           [](Nanos stamp, const test::SyntheticPoint& p) {
                             return 1e-9 * static_cast<double>(p.time - stamp);
                           }),
                 1e-6);
    // a field it does not have
    LidarStream t;
    t.time_field = "t";
    const Error e = CatchError([&] { ReadWith(velodyne_path, velodyne, t); });
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
    EXPECT_TRUE(Contains(e.what(), "lidar.time_field")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "x y z intensity ring time")) << e.what();
  }

  // Livox CustomMsg with a header stamp 40 ms after the timebase (a driver stamping ROS time)
  test::BagLayout livox;
  livox.livox_header_offset = 40 * kMilli;
  const std::string livox_path = dir + "/livox.bag";
  test::WriteBag(livox_path, rec, livox);
  {
    LidarStream l;  // header (default)
    const BagData d = ReadWith(livox_path, livox, l);
    EXPECT_EQ(d.info.time.reference, "relative to header.stamp");
    std::vector<double> shifted = want.times;
    for (double& t : shifted) t += 0.04;
    expect_times(d, shifted, 1e-6);
    l.livox_time_base = LivoxTimeBase::kTimebase;
    const BagData tb = ReadWith(livox_path, livox, l);
    EXPECT_EQ(tb.info.time.reference, "relative to timebase");
    expect_times(tb, want.times, 1e-6);
  }
}

// ---------------------------------------------------------------------------------------------
// Topic resolution

TEST(BagTopics, ResolutionByTypeAndName) {
  const std::string dir = test::MakeTempDir("topics");
  const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  const std::string path = dir + "/two_lidars.bag";
  {
    test::BagWriter w(path);
    w.WriteLidar("/livox/lidar", LidarKind::kLivoxV2, rec.frames);
    w.WriteLidar("/ouster/points", LidarKind::kOuster, rec.frames);
    w.WriteMotor("/rotorpos", MotorKind::kString, rec.motor);
    w.WriteRaw("/status",
               rec.motor.front().receive,
               "my_msgs/Status",
               "0123456789abcdef0123456789abcdef",
               "uint8 level\n",
               {1});
    w.Close();
  }
  Rig rig;
  rig.motor.units = AngleUnits::kDeg;
  {
    const Error e = CatchError([&] { ReadBag(path, rig, AllPoints()); });
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
    EXPECT_TRUE(Contains(e.what(), "/livox/lidar")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "/ouster/points")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "lidar.topic")) << e.what();
    EXPECT_FALSE(Contains(e.what(), "/status")) << e.what();  // not a candidate
  }
  {
    Rig r = rig;
    r.lidar.topic = "/ouster/points";
    const BagData d = ReadBag(path, r, AllPoints());
    EXPECT_EQ(d.info.streams.lidar_topic, "/ouster/points");
    EXPECT_EQ(d.info.streams.lidar_type, LidarMessageType::kPointCloud2);
    EXPECT_EQ(d.info.streams.motor_topic, "/rotorpos");  // the only motor topic
    EXPECT_EQ(d.info.time.field, "t");
    EXPECT_EQ(d.scan.size(), test::ExpectedScan(rec.frames).size());
    r.lidar.topic = "/livox/lidar";
    EXPECT_EQ(ReadBag(path, r, AllPoints()).info.streams.lidar_type,
              LidarMessageType::kLivoxCustom);
  }
  {
    Rig r = rig;
    r.lidar.topic = "/velodyne_points";
    const Error e = CatchError([&] { ReadBag(path, r, AllPoints()); });
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
    EXPECT_TRUE(Contains(e.what(), "no topic /velodyne_points")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "/status")) << e.what();  // all topics listed
  }
  {
    Rig r = rig;
    r.lidar.topic = "/livox/lidar";
    r.motor_stream.topic = "/ouster/points";  // a LiDAR topic as the motor
    const Error e = CatchError([&] { ReadBag(path, r, AllPoints()); });
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
    EXPECT_TRUE(Contains(e.what(), "sensor_msgs/PointCloud2")) << e.what();
    EXPECT_TRUE(Contains(e.what(), "/rotorpos")) << e.what();  // the candidate
    r.motor_stream.topic = "/status";
    EXPECT_EQ(CatchError([&] { ReadBag(path, r, AllPoints()); }).code(), ErrorCode::kInvalidInput);
    r.motor_stream.topic = "/rotorpos";
    r.lidar.topic = "/rotorpos";  // a motor topic as the LiDAR
    EXPECT_EQ(CatchError([&] { ReadBag(path, r, AllPoints()); }).code(), ErrorCode::kInvalidInput);
  }
  // no LiDAR topic at all; no motor topic at all
  const std::string motor_only = dir + "/motor_only.bag";
  {
    test::BagWriter w(motor_only);
    w.WriteMotor("/rotorpos", MotorKind::kString, rec.motor);
  }
  EXPECT_TRUE(Contains(CatchError([&] { ReadBag(motor_only, rig, AllPoints()); }).what(),
                       "no LiDAR topic"));
  const std::string lidar_only = dir + "/lidar_only.bag";
  {
    test::BagWriter w(lidar_only);
    w.WriteLidar("/livox/lidar", LidarKind::kLivoxV2, rec.frames);
  }
  const Error e = CatchError([&] { ReadBag(lidar_only, rig, AllPoints()); });
  EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Contains(e.what(), "no motor topic")) << e.what();
}

TEST(BagTopics, JointStateJointSelection) {
  const std::string dir = test::MakeTempDir("joints");
  const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  test::BagLayout layout;
  layout.motor = MotorKind::kJointState;
  const std::string path = dir + "/joints.bag";
  test::WriteBag(path, rec, layout);
  Rig rig = test::RigFor(layout);
  // named: the motor joint (velocity and effort are empty in every message)
  const BagData d = ReadBag(path, rig, AllPoints());
  ASSERT_EQ(d.encoder.size(), rec.motor.size());
  EXPECT_EQ(d.encoder.angles[7], rec.motor[7].angle_rad);
  // unnamed: the first joint
  rig.motor_stream.joint.clear();
  EXPECT_EQ(ReadBag(path, rig, AllPoints()).encoder.angles[7], 100.0);
  // missing
  rig.motor_stream.joint = "spinner";
  const Error e = CatchError([&] { ReadBag(path, rig, AllPoints()); });
  EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  for (const char* name : {"'spinner'", "base_link_joint", "motor_joint", "camera_joint"})
    EXPECT_TRUE(Contains(e.what(), name)) << e.what();
}

// ---------------------------------------------------------------------------------------------
// The read window

TEST(BagWindow, MaxPointsStopsExactlyAtTheFirstNPoints) {
  const std::string path = test::MakeTempDir("max_points") + "/rec.bag";
  const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  test::WriteBag(path, rec, {});
  const Rig rig = test::RigFor({});
  const Scan all = test::ExpectedScan(rec.frames);
  for (const std::size_t n : {std::size_t{1}, std::size_t{500}, std::size_t{480}}) {
    InputConfig in;
    in.max_points = n;
    const BagData d = ReadBag(path, rig, in);
    Scan want;
    want.points.assign(all.points.begin(), all.points.begin() + n);
    want.times.assign(all.times.begin(), all.times.begin() + n);
    want.intensity.assign(all.intensity.begin(), all.intensity.begin() + n);
    ExpectScansEqual(d.scan, want, 1e-6);
    EXPECT_TRUE(d.info.stopped_at_max_points);
    EXPECT_EQ(d.info.points, n);
    EXPECT_EQ(d.info.lidar_messages, (n + 239) / 240) << n;
  }
  // more than the bag holds: everything, not stopped
  InputConfig in;
  in.max_points = all.size() + 1;
  const BagData d = ReadBag(path, rig, in);
  EXPECT_EQ(d.scan.size(), all.size());
  EXPECT_FALSE(d.info.stopped_at_max_points);
}

TEST(BagWindow, StartAndDurationSelectByBagTime) {
  const std::string path = test::MakeTempDir("window") + "/rec.bag";
  const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  test::WriteBag(path, rec, {});
  const Rig rig = test::RigFor({});
  const double bag_start = Seconds(rec.motor.front().receive);  // the motor starts first
  ASSERT_NEAR(BagReader(path).summary().start_s, bag_start, 1e-9);
  InputConfig in = AllPoints();
  in.start_s = Seconds(rec.frames[1].receive) - 0.05 - bag_start;
  in.duration_s = 0.2;  // frames 1 and 2 (frame 3 is received 0.25 s after the window opens)
  const BagData d = ReadBag(path, rig, in);
  ExpectScansEqual(d.scan, test::ExpectedScan({rec.frames[1], rec.frames[2]}), 1e-6);
  EXPECT_EQ(d.info.lidar_messages, 2u);
  EXPECT_NEAR(d.info.window_begin_s, Seconds(rec.frames[1].receive), 1e-9);
  EXPECT_NEAR(d.info.window_end_s, Seconds(rec.frames[2].receive), 1e-9);
  // to the end
  in.duration_s = 0.0;
  EXPECT_EQ(ReadBag(path, rig, in).info.lidar_messages, 4u);
  // the motor samples around the window come along
  EXPECT_EQ(d.encoder.size(), rec.motor.size());
  // beyond the end
  in.start_s = 100.0;
  const Error e = CatchError([&] { ReadBag(path, rig, in); });
  EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Contains(e.what(), "beyond")) << e.what();
  // a window between two messages holds none
  in.start_s = Seconds(rec.frames[1].receive) + 0.01 - bag_start;
  in.duration_s = 0.05;
  const Error none = CatchError([&] { ReadBag(path, rig, in); });
  EXPECT_EQ(none.code(), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Contains(none.what(), "no /lidar message in the window")) << none.what();
}

TEST(BagWindow, MaxPointsStreamsInsteadOfReadingTheWholeBag) {
  const std::string path = test::MakeTempDir("streaming") + "/long.bag";
  test::RecordingOptions o;
  o.frames = 400;
  o.points_per_frame = 100;
  const test::SyntheticRecording rec = test::MakeRecording(o);
  test::WriteBag(path, rec, {});
  InputConfig in;
  in.max_points = 250;
  std::vector<double> progress;
  const BagData d = ReadBag(path, test::RigFor({}), in, [&](double f) { progress.push_back(f); });
  EXPECT_EQ(d.scan.size(), 250u);
  EXPECT_EQ(d.info.lidar_messages, 3u);
  EXPECT_TRUE(d.info.stopped_at_max_points);
  EXPECT_NEAR(d.info.window_end_s, Seconds(rec.frames[2].receive), 1e-9);
  // only the motor samples within 2 s of the three messages read
  EXPECT_LT(d.info.motor_messages, rec.motor.size() / 2);
  EXPECT_NEAR(d.encoder.times.back(), Seconds(rec.frames[2].receive) + 2.0, 0.01);
  ASSERT_FALSE(progress.empty());
  EXPECT_EQ(progress.back(), 1.0);
  for (std::size_t i = 0; i < progress.size(); ++i) {
    EXPECT_GE(progress[i], 0.0);
    EXPECT_LE(progress[i], 1.0);
    if (i > 0) {
      EXPECT_GE(progress[i], progress[i - 1]);
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Bag and plain files give the same calibration

SimulationConfig SmallSimulation(std::uint64_t seed, std::size_t points) {
  SimulationConfig c;
  c.seed = seed;
  c.num_points = points;
  c.point_rate_hz = 20000.0;  // 10x slower firing: the motor turns more than once in the scan
  return c;
}

/// A bag name and the storage WriteSimulatedBag gives it.
struct SimulatedStorage {
  const char* name;  ///< the path's last part (its extension chooses the storage)
  bag::StorageFormat format;
};

class BagVsFiles : public ::testing::TestWithParam<SimulatedStorage> {};

TEST_P(BagVsFiles, SameCalibrationBitForBit) {
  const std::string dir = test::MakeTempDir("bag_vs_files");
  const Simulation sim = Simulate(SmallSimulation(11, 60000));
  // more than one motor turn in the scan
  ASSERT_GT(sim.scan.times.back() - sim.scan.times.front(), 2.0 * M_PI / 2.513274);
  const std::string path = dir + "/" + GetParam().name;
  const Rig rig = WriteSimulatedBag(path, sim.scan, sim.encoder, sim.initial, {});
  EXPECT_EQ(bag::DetectStorageFormat(path), GetParam().format);
  EXPECT_EQ(rig.motor.units, AngleUnits::kDeg);
  const BagData bag = ReadBag(path, rig, AllPoints());
  ASSERT_EQ(bag.scan.size(), sim.scan.size());
  ASSERT_EQ(bag.encoder.size(), sim.encoder.size());
  for (std::size_t i = 0; i < sim.scan.size(); i += 97) {
    ASSERT_LT((bag.scan.points[i] - sim.scan.points[i]).norm(), 1e-5) << i;
    ASSERT_NEAR(bag.scan.times[i], sim.scan.times[i], 1e-6) << i;
  }

  const std::string pcd = dir + "/scan.pcd", csv = dir + "/encoder.csv";
  WritePointCloud(pcd, bag.scan, CloudFormat::kPcdBinary);
  WriteEncoderCsv(csv, bag.encoder);
  const Scan file_scan = ReadPointCloud(pcd);
  const EncoderSamples file_encoder = ReadEncoderCsv(csv);
  ExpectScansEqual(file_scan, bag.scan, 0.0);
  ASSERT_EQ(file_encoder.times, bag.encoder.times);
  ASSERT_EQ(file_encoder.angles, bag.encoder.angles);

  CalibrationConfig config;
  config.solver.threads = 2;
  const CalibrationResult a = Calibrate(bag.scan, bag.encoder, rig, config);
  const CalibrationResult b = Calibrate(file_scan, file_encoder, rig, config);
  EXPECT_EQ(a.rig.extrinsic.roll_rad, b.rig.extrinsic.roll_rad);
  EXPECT_EQ(a.rig.extrinsic.pitch_rad, b.rig.extrinsic.pitch_rad);
  EXPECT_EQ(a.rig.extrinsic.translation, b.rig.extrinsic.translation);
  EXPECT_EQ(a.final_cost, b.final_cost);
  // and the bag's calibration finds the simulated truth
  const Extrinsic& e = a.rig.extrinsic;
  const Extrinsic& t = sim.truth.extrinsic;
  EXPECT_NEAR(e.roll_rad * kRadToDeg, t.roll_rad * kRadToDeg, 0.05);
  EXPECT_NEAR(e.pitch_rad * kRadToDeg, t.pitch_rad * kRadToDeg, 0.05);
  EXPECT_NEAR(e.translation.x(), t.translation.x(), 0.002);
  EXPECT_NEAR(e.translation.y(), t.translation.y(), 0.002);
  // the start was far enough from the truth for that to mean something
  EXPECT_GT(std::abs(sim.initial.extrinsic.pitch_rad - t.pitch_rad) +
                std::abs(sim.initial.extrinsic.roll_rad - t.roll_rad),
            0.3 / kRadToDeg);
}

INSTANTIATE_TEST_SUITE_P(EveryStorage,
                         BagVsFiles,
                         ::testing::Values(SimulatedStorage{"sim.bag", bag::StorageFormat::kRos1},
                                           SimulatedStorage{"sim", bag::StorageFormat::kMcap},
                                           SimulatedStorage{"sim.db3",
                                                            bag::StorageFormat::kSqlite3}),
                         [](const ::testing::TestParamInfo<SimulatedStorage>& p) {
                           return std::string(bag::ToString(p.param.format));
                         });

// ---------------------------------------------------------------------------------------------
// Broken bags and streams that do not fit

TEST(BagErrors, MissingFileIsIo) {
  const std::string dir = test::MakeTempDir("missing");
  EXPECT_EQ(CatchError([&] { ReadBag(dir + "/nope.bag", Rig{}, {}); }).code(), ErrorCode::kIo);
  // a directory is read as a rosbag2 bag: an empty one is not a bag
  const Error e = CatchError([&] { BagReader r(dir); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_NE(std::string(e.what()).find("not a rosbag2 directory"), std::string::npos) << e.what();
  EXPECT_EQ(CatchError([&] { InspectBag(dir + "/nope.bag", Rig{}, false); }).code(),
            ErrorCode::kIo);
}

TEST(BagErrors, GarbageAndTruncatedBagsAreParseErrors) {
  const std::string dir = test::MakeTempDir("truncated");
  const std::string path = dir + "/rec.bag";
  const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  test::WriteBag(path, rec, {});
  const std::string bytes = test::ReadFileBytes(path);
  const Rig rig = test::RigFor({});
  for (const double fraction : {0.5, 0.1, 0.9, 0.999}) {
    const std::string cut = dir + "/cut.bag";
    test::WriteFileBytes(cut, bytes.substr(0, static_cast<std::size_t>(fraction * bytes.size())));
    const Error e = CatchError([&] { ReadBag(cut, rig, AllPoints()); });
    EXPECT_EQ(e.code(), ErrorCode::kParse) << fraction << ": " << e.what();
    EXPECT_TRUE(Contains(e.what(), cut)) << e.what();
  }
  const std::string garbage = dir + "/garbage.bag";
  test::WriteFileBytes(garbage, "#ROSBAG V2.0\nthis is not a bag at all");
  EXPECT_EQ(CatchError([&] { BagReader r(garbage); }).code(), ErrorCode::kParse);
  test::WriteFileBytes(garbage, "PCD v0.7\n");
  EXPECT_EQ(CatchError([&] { BagReader r(garbage); }).code(), ErrorCode::kParse);
  test::WriteFileBytes(garbage, "");
  EXPECT_EQ(CatchError([&] { BagReader r(garbage); }).code(), ErrorCode::kParse);
}

TEST(BagErrors, Ros2FilesCutAtAnyByteReadAPrefixOrFail) {
  const std::string dir = test::MakeTempDir("ros2_cut");
  const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  const std::string ros1 = dir + "/rec.bag";
  test::WriteBag(ros1, rec, {});
  const Rig rig = test::RigFor({});
  const std::size_t all = ReadBag(ros1, rig, AllPoints()).scan.size();
  for (const Storage storage : {Storage::kMcapLz4File, Storage::kMcapUnchunkedFile}) {
    const std::string bytes = test::ReadFileBytes(Stored(ros1, storage));
    std::size_t read = 0, failed = 0;
    for (std::size_t n = 0; n < bytes.size(); n += 97) {
      const std::string cut = dir + "/cut.mcap";
      fs::remove(cut);
      test::WriteFileBytes(cut, bytes.substr(0, n));
      try {
        const BagData d = ReadBag(cut, rig, AllPoints());
        EXPECT_LE(d.scan.size(), all) << n;  // a prefix, never more
        EXPECT_FALSE(d.info.warnings.empty()) << n;
        ++read;
      } catch (const Error& e) {
        EXPECT_TRUE(e.code() == ErrorCode::kParse || e.code() == ErrorCode::kInvalidInput)
            << n << ": " << e.what();
        ++failed;
      }
    }
    EXPECT_GT(read, 0u) << Name(storage);
    EXPECT_GT(failed, 0u) << Name(storage);
  }
}

TEST(BagErrors, Ros2MessageThatDoesNotMatchItsTypeIsAParseError) {
  const std::string dir = test::MakeTempDir("ros2_mismatch");
  const std::string path = dir + "/bad.mcap";
  {
    bag::SinkOptions o;
    o.rosbag2_directory = false;
    const auto sink = bag::OpenMessageSink(path, bag::StorageFormat::kMcap, o);
    bag::StoredTopic lidar, motor;
    lidar.name = "/lidar";
    lidar.type = bag::kLivoxCustomMsgType.ros2_type;
    lidar.definition = bag::kLivoxCustomMsgType.ros2_definition;
    lidar.encoding = bag::MessageEncoding::kCdr;
    motor = lidar;
    motor.name = "/motor";
    motor.type = bag::kStringType.ros2_type;
    motor.definition = bag::kStringType.ros2_definition;
    const std::size_t l = sink->AddTopic(lidar), m = sink->AddTopic(motor);
    std::vector<bag::LivoxPoint> points(10);
    for (std::size_t i = 0; i < points.size(); ++i) {
      points[i].x = 1.0f + i;
      points[i].offset_time = static_cast<std::uint32_t>(1000 * i);
    }
    const Nanos t0 = 1700000000 * kSecond;
    for (int k = 0; k < 20; ++k) {
      const auto s =
          bag::EncodeString("Position:" + std::to_string(10 * k), bag::MessageEncoding::kCdr);
      sink->Write(m, t0 + k * 10 * kMilli, t0 + k * 10 * kMilli, s.data(), s.size());
    }
    const auto good = bag::EncodeLivoxCustom(
        0, static_cast<std::uint64_t>(t0), "livox", points, bag::MessageEncoding::kCdr);
    sink->Write(l, t0 + 50 * kMilli, t0, good.data(), good.size());
    sink->Write(l, t0 + 60 * kMilli, t0, good.data(), good.size() - 7);  // cut
    sink->Finish();
  }
  Rig rig;
  rig.motor.units = AngleUnits::kDeg;
  const Error e = CatchError([&] { ReadBag(path, rig, AllPoints()); });
  EXPECT_EQ(e.code(), ErrorCode::kParse) << e.what();
  EXPECT_TRUE(Contains(e.what(), "/lidar message 2")) << e.what();
  EXPECT_TRUE(Contains(e.what(), path)) << e.what();
}

TEST(BagErrors, UnindexedBagAsksForReindex) {
  const std::string dir = test::MakeTempDir("unindexed");
  const std::string path = dir + "/rec.bag";
  test::WriteBag(path, test::MakeRecording(SmallRecording()), {});
  std::string bytes = test::ReadFileBytes(path);
  const std::size_t at = bytes.find("index_pos=");
  ASSERT_NE(at, std::string::npos);
  ASSERT_LT(at, 4096u);  // in the file header record
  std::uint64_t index_pos = 0;
  std::memcpy(&index_pos, bytes.data() + at + 10, 8);
  ASSERT_GT(index_pos, 0u);
  ASSERT_LT(index_pos, bytes.size());
  std::memset(bytes.data() + at + 10, 0, 8);  // what an interrupted recording leaves
  const std::string broken = dir + "/unindexed.bag";
  test::WriteFileBytes(broken, bytes);
  const Error e = CatchError([&] { ReadBag(broken, test::RigFor({}), AllPoints()); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "reindex")) << e.what();
  EXPECT_TRUE(Contains(e.what(), broken)) << e.what();
}

TEST(BagErrors, MotorCoveringHalfTheLidarSpanFailsTheCalibration) {
  const std::string path = test::MakeTempDir("half_motor") + "/rec.bag";
  test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  const Nanos middle =
      (rec.frames.front().points.front().time + rec.frames.back().points.back().time) / 2;
  rec.motor.erase(std::remove_if(rec.motor.begin(),
                                 rec.motor.end(),
                                 [&](const test::MotorSample& s) { return s.stamp > middle; }),
                  rec.motor.end());
  test::WriteBag(path, rec, {});
  const Rig rig = test::RigFor({});
  const BagData d = ReadBag(path, rig, AllPoints());  // reading is fine
  const Error e = CatchError([&] { Calibrate(d.scan, d.encoder, rig, CalibrationConfig{}); });
  EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Contains(e.what(), "does not cover the LiDAR's time span")) << e.what();
}

TEST(BagErrors, NoMotorMessagesAroundTheWindow) {
  const std::string path = test::MakeTempDir("no_motor") + "/rec.bag";
  test::RecordingOptions o = SmallRecording();
  o.frames = 60;  // 6 s of LiDAR
  o.points_per_frame = 8;
  test::SyntheticRecording rec = test::MakeRecording(o);
  const Nanos cut = rec.frames.front().points.front().time + 1 * kSecond;
  rec.motor.erase(std::remove_if(rec.motor.begin(),
                                 rec.motor.end(),
                                 [&](const test::MotorSample& s) { return s.stamp > cut; }),
                  rec.motor.end());
  test::WriteBag(path, rec, {});
  InputConfig in = AllPoints();
  in.start_s = 4.5;  // the motor stopped publishing 3.5 s earlier
  const Error e = CatchError([&] { ReadBag(path, test::RigFor({}), in); });
  EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Contains(e.what(), "/motor has 0 usable message(s)")) << e.what();
  EXPECT_TRUE(Contains(e.what(), "must cover the LiDAR's time span")) << e.what();
  in.start_s = 0.0;
  EXPECT_NO_THROW(ReadBag(path, test::RigFor({}), in));
}

// ---------------------------------------------------------------------------------------------
// ToEncoderSamples

TEST(ToEncoderSamples, SortsReorderedAndDropsDuplicateStamps) {
  const auto msg = [](double receive, double header, double raw) {
    MotorMessage m;
    m.receive_s = receive;
    m.header_s = header;
    m.raw = raw;
    return m;
  };
  const std::vector<MotorMessage> in = {msg(1.0, 10.0, 1.0),
                                        msg(2.0, 12.0, 2.0),
                                        msg(2.0, 11.0, 2.5),  // repeats the receive time
                                        msg(4.0, 13.0, 4.0),
                                        msg(3.0, 13.0, 3.0),  // goes back; repeats the header
                                        msg(5.0, 14.0, 5.0)};
  std::size_t dup = 99, reordered = 99;
  EncoderSamples e = ToEncoderSamples(in, StampSource::kReceive, &dup, &reordered);
  EXPECT_EQ(e.times, (std::vector<double>{1, 2, 3, 4, 5}));
  EXPECT_EQ(e.angles, (std::vector<double>{1, 2, 3, 4, 5}));  // the first of equal stamps kept
  EXPECT_EQ(dup, 1u);
  EXPECT_EQ(reordered, 1u);
  e = ToEncoderSamples(in, StampSource::kHeader, &dup, &reordered);
  EXPECT_EQ(e.times, (std::vector<double>{10, 11, 12, 13, 14}));
  EXPECT_EQ(e.angles, (std::vector<double>{1, 2.5, 2, 4, 5}));
  EXPECT_EQ(dup, 1u);
  EXPECT_EQ(reordered, 1u);
  // in order: nothing to fix
  e = ToEncoderSamples({msg(1, 1, 0), msg(2, 2, 0)}, StampSource::kReceive, &dup, &reordered);
  EXPECT_EQ(e.size(), 2u);
  EXPECT_EQ(dup, 0u);
  EXPECT_EQ(reordered, 0u);
  EXPECT_EQ(ToEncoderSamples({}, StampSource::kReceive).size(), 0u);
  // a header stamp read from a type without one
  MotorMessage no_header;
  no_header.receive_s = 1.0;
  EXPECT_EQ(CatchError([&] { ToEncoderSamples({no_header}, StampSource::kHeader); }).code(),
            ErrorCode::kInvalidInput);
  EXPECT_EQ(CatchError([&] {
              ToEncoderSamples({msg(1, 1, std::numeric_limits<double>::infinity())},
                               StampSource::kReceive);
            }).code(),
            ErrorCode::kInvalidInput);
}

// ---------------------------------------------------------------------------------------------
// The assembled bag

TEST(AssembledBag, BaseFrameCloudsAndEveryOtherTopicCopied) {
  const std::string dir = test::MakeTempDir("assembled");
  const std::string in = dir + "/in.bag", out = dir + "/out.bag";
  test::RecordingOptions o = SmallRecording();
  o.zero_every = 13;
  const test::SyntheticRecording rec = test::MakeRecording(o);
  test::BagLayout layout;
  layout.lidar_topic = "/livox/lidar";
  layout.motor_topic = "/rotorpos";
  {
    test::BagWriter w(in);
    w.WriteMotor(layout.motor_topic, layout.motor, rec.motor);
    w.WriteLidar(layout.lidar_topic, layout.lidar, rec.frames);
    for (int i = 0; i < 3; ++i) {
      w.WriteRaw("/status",
                 rec.motor[10 * i].receive,
                 "my_msgs/Status",
                 "0123456789abcdef0123456789abcdef",
                 "uint8 level\n",
                 {static_cast<std::uint8_t>(i)});
    }
  }
  const Rig rig = test::RigFor(layout);
  const AssembleBagReport report = WriteAssembledBag(in, out, rig, {});
  EXPECT_EQ(report.frames, rec.frames.size());
  EXPECT_EQ(report.points, test::ExpectedScan(rec.frames).size());
  EXPECT_EQ(report.dropped_no_motor, 0u);
  EXPECT_EQ(report.dropped_range, 0u);
  EXPECT_EQ(report.copied, rec.motor.size() + 3);
  EXPECT_FALSE(fs::exists(out + ".partial"));

  // every input topic is there with its message count, plus the assembled topic
  std::map<std::string, std::size_t> counts;
  const BagReader out_reader(out);
  for (const BagTopic& t : out_reader.summary().topics) counts[t.name] = t.messages;
  EXPECT_EQ(counts,
            (std::map<std::string, std::size_t>{{"/limo/points", rec.frames.size()},
                                                {"/livox/lidar", rec.frames.size()},
                                                {"/rotorpos", rec.motor.size()},
                                                {"/status", 3}}));

  // the reference: AssembleScan of each input frame
  const BagReader reader(in);
  const BagStreams streams = reader.Resolve(rig.lidar, rig.motor_stream);
  const MotorTrajectory motor(
      ToEncoderSamples(reader.ReadMotor(streams, rig.motor_stream, -HUGE_VAL, HUGE_VAL),
                       streams.motor_stamp),
      rig.motor);
  std::vector<Scan> want;
  std::vector<double> receive;
  reader.ForEachLidarFrame(streams, rig.lidar, -HUGE_VAL, HUGE_VAL, [&](LidarFrame& f) {
    want.push_back(AssembleScan(f.scan, motor, rig, 0.1));
    receive.push_back(f.receive_s);
    return true;
  });
  ASSERT_EQ(want.size(), rec.frames.size());

  rosbag::Bag bag;
  bag.open(out, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery("/limo/points"));
  std::size_t k = 0;
  for (const rosbag::MessageInstance& m : view) {
    ASSERT_LT(k, want.size());
    const auto c = m.instantiate<sensor_msgs::PointCloud2>();
    ASSERT_TRUE(c);
    EXPECT_EQ(c->header.frame_id, "base");
    EXPECT_NEAR(m.getTime().toSec(), receive[k], 1e-9);  // received with its input message
    std::vector<std::string> names;
    for (const auto& f : c->fields) names.push_back(f.name);
    EXPECT_EQ(names, (std::vector<std::string>{"x", "y", "z", "intensity", "time", "ring"}));
    ASSERT_EQ(c->height, 1u);
    ASSERT_EQ(c->width, want[k].size());
    ASSERT_EQ(c->fields[4].datatype, sensor_msgs::PointField::FLOAT32);
    const double stamp = c->header.stamp.toSec();
    EXPECT_NEAR(stamp, want[k].times.front(), 1e-6);  // the first point's time
    for (std::size_t i = 0; i < want[k].size(); ++i) {
      const std::uint8_t* p = c->data.data() + i * c->point_step;
      float v[5];
      for (int j = 0; j < 5; ++j) std::memcpy(&v[j], p + c->fields[j].offset, 4);
      const Eigen::Vector3d got(v[0], v[1], v[2]);
      ASSERT_LT((got - want[k].points[i]).norm(), 1e-4) << "frame " << k << " point " << i;
      ASSERT_EQ(v[3], want[k].intensity[i]);
      ASSERT_NEAR(stamp + v[4], want[k].times[i], 1e-6);
    }
    ++k;
  }
  EXPECT_EQ(k, rec.frames.size());
  bag.close();

  // The output reads back as a LiDAR stream with relative float32 times.
  Rig base = rig;
  base.lidar.topic = "/limo/points";
  const BagData d = ReadBag(out, base, AllPoints());
  EXPECT_EQ(d.info.time.field, "time");
  EXPECT_EQ(d.info.time.datatype, "float32");
  EXPECT_EQ(d.info.time.reference, "relative to header.stamp");
  EXPECT_EQ(d.scan.size(), report.points);

  // copy_lidar off: the original LiDAR topic is left out
  const std::string lean = dir + "/lean.bag";
  AssembleBagOptions opt;
  opt.copy_lidar = false;
  opt.topic = "/assembled";
  WriteAssembledBag(in, lean, rig, opt);
  counts.clear();
  const BagReader lean_reader(lean);
  for (const BagTopic& t : lean_reader.summary().topics) counts[t.name] = t.messages;
  EXPECT_EQ(counts.count("/livox/lidar"), 0u);
  EXPECT_EQ(counts["/assembled"], rec.frames.size());
  EXPECT_EQ(counts["/status"], 3u);
}

/// The assembled clouds of `path` on `topic`, read back as a LiDAR stream.
Scan AssembledClouds(const std::string& path, Rig rig, const std::string& topic) {
  rig.lidar.topic = topic;
  return ReadBag(path, rig, AllPoints()).scan;
}

/// The bytes of every message on `topic`.
std::vector<std::vector<std::uint8_t>> MessagesOf(const std::string& path,
                                                  const std::string& topic) {
  const auto source = bag::OpenMessageSource(path);
  std::size_t index = SIZE_MAX;
  for (std::size_t i = 0; i < source->topics().size(); ++i)
    if (source->topics()[i].name == topic) index = i;
  std::vector<std::vector<std::uint8_t>> out;
  if (index == SIZE_MAX) return out;
  source->Read({index},
               std::numeric_limits<std::int64_t>::min(),
               std::numeric_limits<std::int64_t>::max(),
               [&](const bag::StoredMessage& m) {
                 out.emplace_back(m.data, m.data + m.size);
                 return true;
               });
  return out;
}

TEST(AssembledBag, EveryStorageCarriesTheSameCloudsAndTopics) {
  const std::string dir = test::MakeTempDir("assembled_ros2");
  const std::string in = dir + "/in.bag";
  test::RecordingOptions o = SmallRecording();
  o.zero_every = 13;
  const test::SyntheticRecording rec = test::MakeRecording(o);
  test::BagLayout layout;
  layout.lidar_topic = "/livox/lidar";
  layout.motor_topic = "/rotorpos";
  {
    test::BagWriter w(in);
    w.WriteMotor(layout.motor_topic, layout.motor, rec.motor);
    w.WriteLidar(layout.lidar_topic, layout.lidar, rec.frames);
    for (int i = 0; i < 3; ++i) {
      w.WriteRaw("/status",
                 rec.motor[10 * i].receive,
                 "my_msgs/Status",
                 "0123456789abcdef0123456789abcdef",
                 "uint8 level\nstring note\n",
                 {static_cast<std::uint8_t>(i), 2, 0, 0, 0, 'o', 'k'});
    }
  }
  const Rig rig = test::RigFor(layout);
  const std::string ros1_out = dir + "/out.bag";
  WriteAssembledBag(in, ros1_out, rig, {});
  const Scan want = AssembledClouds(ros1_out, rig, "/limo/points");
  ASSERT_GT(want.size(), 0u);
  const std::string in_mcap = Stored(in, Storage::kMcapDirectory);

  struct Case {
    std::string input, output;
    std::optional<bag::StorageFormat> asked;
    bag::StorageFormat expected;
  };
  const std::vector<Case> cases = {
      {in, dir + "/ros1_to_mcap", bag::StorageFormat::kMcap, bag::StorageFormat::kMcap},
      {in, dir + "/ros1_to.mcap", std::nullopt, bag::StorageFormat::kMcap},
      {in_mcap, dir + "/mcap_to_mcap", std::nullopt, bag::StorageFormat::kMcap},
      {in_mcap, dir + "/mcap_to.bag", std::nullopt, bag::StorageFormat::kRos1},
      {in_mcap, dir + "/mcap_to.db3", std::nullopt, bag::StorageFormat::kSqlite3},
      {in_mcap,
       dir + "/mcap_to_sqlite3",
       bag::StorageFormat::kSqlite3,
       bag::StorageFormat::kSqlite3},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.output);
    AssembleBagOptions opt;
    opt.format = c.asked;
    const AssembleBagReport r = WriteAssembledBag(c.input, c.output, rig, opt);
    EXPECT_EQ(r.format, c.expected);
    EXPECT_TRUE(r.not_copied.empty());
    EXPECT_EQ(r.frames, rec.frames.size());
    EXPECT_EQ(r.copied, rec.motor.size() + 3);
    EXPECT_EQ(bag::DetectStorageFormat(c.output), c.expected);
    EXPECT_EQ(fs::is_directory(c.output),
              fs::path(c.output).extension().empty() && c.expected != bag::StorageFormat::kRos1);
    std::map<std::string, std::size_t> counts;
    const BagReader reader(c.output);
    for (const BagTopic& t : reader.summary().topics) counts[t.name] = t.messages;
    EXPECT_EQ(counts,
              (std::map<std::string, std::size_t>{{"/limo/points", rec.frames.size()},
                                                  {"/livox/lidar", rec.frames.size()},
                                                  {"/rotorpos", rec.motor.size()},
                                                  {"/status", 3}}));
    // the same base-frame points, times and intensities in every storage
    ExpectScansEqual(AssembledClouds(c.output, rig, "/limo/points"), want, 0.0);
    // the unknown topic, converted by its definition: ROS 1 bytes back where ROS 1 is written
    const auto status = MessagesOf(c.output, "/status");
    ASSERT_EQ(status.size(), 3u);
    if (c.expected == bag::StorageFormat::kRos1) {
      EXPECT_EQ(status, MessagesOf(in, "/status"));
    } else {
      EXPECT_EQ(status, MessagesOf(in_mcap, "/status"));
    }
  }
}

TEST(AssembledBag, FramesAreWrittenInTimeOrder) {
  // a frame whose points are not in time order (e.g. an Ouster cloud in ring order)
  LidarFrame f;
  const double t0 = 1700000000.0;
  for (int i = 0; i < 50; ++i) {
    const double t = t0 + 0.002 * ((i * 37) % 50);
    f.scan.points.emplace_back(5.0 + 0.01 * i, 1.0, 0.5);
    f.scan.times.push_back(t);
    f.scan.intensity.push_back(static_cast<float>(i));
    f.ring.push_back(static_cast<std::uint16_t>(i % 4));
  }
  EncoderSamples enc;
  for (int k = 0; k <= 20; ++k) {
    enc.times.push_back(t0 - 0.5 + 0.1 * k);
    enc.angles.push_back(0.25 * k);
  }
  Rig rig;
  rig.motor.units = AngleUnits::kRad;
  const MotorTrajectory motor(enc, rig.motor);
  bag::PointCloud2 cloud;
  ASSERT_TRUE(bag::AssembleFrame(f, motor, rig, {}, 0, &cloud));
  ASSERT_EQ(cloud.width, 50u);
  float last = -1.0f;
  std::vector<float> intensity;
  for (std::uint32_t i = 0; i < cloud.width; ++i) {
    float time = 0.0f, in = 0.0f;
    std::memcpy(&time, cloud.data.data() + i * cloud.point_step + 16, 4);
    std::memcpy(&in, cloud.data.data() + i * cloud.point_step + 12, 4);
    EXPECT_GE(time, last) << i;
    last = time;
    intensity.push_back(in);
  }
  EXPECT_NEAR(last, 0.002 * 49, 1e-6);  // the last point is the latest
  // each point kept its own intensity: point i of the input has time (i * 37) % 50
  for (std::uint32_t i = 0; i < cloud.width; ++i) {
    const int input = static_cast<int>(intensity[i]);
    EXPECT_EQ((input * 37) % 50, static_cast<int>(i));
  }
}

TEST(AssembledBag, ALatchedRos1TopicIsTransientLocalInRos2) {
  const std::string dir = test::MakeTempDir("latched");
  bag::StoredTopic t;
  t.name = "/tf_static";
  t.type = "my_msgs/msg/Status";
  t.encoding = bag::MessageEncoding::kCdr;
  t.definition = "uint8 level\n";
  t.latched = true;
  for (const auto format : {bag::StorageFormat::kMcap, bag::StorageFormat::kSqlite3}) {
    const std::string path = dir + "/" + bag::ToString(format);
    {
      const auto sink = bag::OpenMessageSink(path, format);
      const std::uint8_t cdr[] = {0, 1, 0, 0, 7};
      sink->Write(sink->AddTopic(t), 1000, 1000, cdr, sizeof cdr);
      sink->Finish();
    }
    const auto source = bag::OpenMessageSource(path);
    ASSERT_EQ(source->topics().size(), 1u);
    EXPECT_TRUE(Contains(source->topics()[0].qos, "durability: 1")) << source->topics()[0].qos;
    EXPECT_TRUE(Contains(source->topics()[0].qos, "depth: 1\n")) << source->topics()[0].qos;
  }
}

TEST(AssembledBag, ATopicWithoutADefinitionCannotChangeEncoding) {
  bag::StoredTopic t;
  t.name = "/status";
  t.type = "my_msgs/msg/Status";
  t.encoding = bag::MessageEncoding::kCdr;
  std::string why;
  EXPECT_EQ(bag::MakeTranscoder(t, bag::MessageEncoding::kRos1, &why), nullptr);
  EXPECT_TRUE(Contains(why, "no message definition")) << why;
  t.definition = "uint8 level\n";
  EXPECT_NE(bag::MakeTranscoder(t, bag::MessageEncoding::kRos1, &why), nullptr);
}

TEST(AssembledBag, NoFileIsLeftWhenWritingFails) {
  const std::string dir = test::MakeTempDir("assembled_fail");
  const std::string in = dir + "/in.bag";
  test::WriteBag(in, test::MakeRecording(SmallRecording()), {});
  const Rig rig = test::RigFor({});
  const std::string out = dir + "/no_such_dir/out.bag";
  EXPECT_EQ(CatchError([&] { WriteAssembledBag(in, out, rig, {}); }).code(), ErrorCode::kIo);
  EXPECT_FALSE(fs::exists(out));
  EXPECT_FALSE(fs::exists(out + ".partial"));
  // a bad option, and the input as the output
  const std::string out2 = dir + "/out.bag";
  AssembleBagOptions bad;
  bad.compression = "zip";
  EXPECT_EQ(CatchError([&] { WriteAssembledBag(in, out2, rig, bad); }).code(),
            ErrorCode::kInvalidConfig);
  EXPECT_FALSE(fs::exists(out2));
  EXPECT_FALSE(fs::exists(out2 + ".partial"));
  EXPECT_EQ(CatchError([&] { WriteAssembledBag(in, in, rig, {}); }).code(),
            ErrorCode::kInvalidConfig);
  // a LiDAR message that does not decode, half way through: nothing left behind either
  const std::string corrupt = dir + "/corrupt.bag";
  {
    const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
    test::BagWriter w(corrupt);
    w.WriteMotor("/motor", MotorKind::kString, rec.motor);
    w.WriteLidar("/lidar", LidarKind::kLivoxV2, {rec.frames[0], rec.frames[1]});
    std::vector<std::uint8_t> cut = test::LivoxBytes(rec.frames[2]);
    cut.resize(cut.size() / 2);
    w.WriteRaw("/lidar",
               rec.frames[2].receive,
               "livox_ros_driver2/CustomMsg",
               "e4d6829bdfe657cb6c21a746c86b21a6",
               bag::kLivoxCustomMsgDefinition,
               cut);
  }
  const Error e = CatchError([&] { WriteAssembledBag(corrupt, out2, rig, {}); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_FALSE(fs::exists(out2));
  EXPECT_FALSE(fs::exists(out2 + ".partial"));
  EXPECT_EQ(CatchError([&] { ReadBag(corrupt, rig, AllPoints()); }).code(), ErrorCode::kParse);
  // the same into a rosbag2 directory and a single MCAP / sqlite3 file: no directory, no file,
  // no temporary left beside them
  for (const std::string name : {"out_mcap", "out.mcap", "out.db3"}) {
    AssembleBagOptions ros2;
    ros2.format =
        name == std::string("out.db3") ? bag::StorageFormat::kSqlite3 : bag::StorageFormat::kMcap;
    const Error e2 = CatchError([&] { WriteAssembledBag(corrupt, dir + "/" + name, rig, ros2); });
    EXPECT_EQ(e2.code(), ErrorCode::kParse) << name;
    for (const auto& entry : fs::directory_iterator(dir))
      EXPECT_EQ(entry.path().filename().string().rfind("out", 0), std::string::npos)
          << "left behind: " << entry.path();
  }
  // an existing output is never overwritten
  const std::string taken = dir + "/taken";
  fs::create_directory(taken);
  AssembleBagOptions mcap;
  mcap.format = bag::StorageFormat::kMcap;
  EXPECT_EQ(CatchError([&] { WriteAssembledBag(in, taken, rig, mcap); }).code(), ErrorCode::kIo);
  EXPECT_TRUE(fs::is_empty(taken));
}

// ---------------------------------------------------------------------------------------------
// InspectBag

std::string Joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + "\n";
  return s;
}

bool AnyContains(const std::vector<std::string>& v, const std::string& needle) {
  return std::any_of(v.begin(), v.end(), [&](const std::string& s) { return Contains(s, needle); });
}

TEST(InspectBag, SimulatedBagIsClean) {
  const std::string path = test::MakeTempDir("inspect_sim") + "/sim.bag";
  SimulationConfig c = SmallSimulation(3, 30000);  // 1.5 s
  c.motor_speed_rad_s = 5.0;                       // more than a turn
  const Simulation sim = Simulate(c);
  const Rig rig = WriteSimulatedBag(path, sim.scan, sim.encoder, sim.initial, {});
  const BagInspection ins = InspectBag(path, rig, false);
  ASSERT_TRUE(ins.streams.has_value()) << ins.streams_error;
  EXPECT_EQ(ins.streams->lidar_topic, "/livox/lidar");
  EXPECT_EQ(ins.streams->motor_topic, "/rotorpos");
  EXPECT_NEAR(ins.motor_speed_mean, 5.0, 0.05);
  EXPECT_GT(ins.motor_speed_min, 4.5);
  EXPECT_LT(ins.motor_speed_max, 5.5);
  EXPECT_EQ(ins.motor_direction, "counter-clockwise");
  EXPECT_NEAR(ins.motor_rate_hz, 500.0, 5.0);
  EXPECT_NEAR(ins.lidar_rate_hz, 10.0, 0.2);
  EXPECT_EQ(ins.lidar_points, sim.scan.size());
  EXPECT_NEAR(ins.points_per_message, 2000.0, 1.0);
  EXPECT_NEAR(ins.lidar_point_span_s, sim.scan.times.back() - sim.scan.times.front(), 1e-6);
  EXPECT_NEAR(
      ins.motor_rotation_rad, 5.0 * (sim.encoder.times.back() - sim.encoder.times.front()), 0.05);
  EXPECT_LT(ins.motor_max_gap_s, 0.003);
  EXPECT_NEAR(ins.stamp_offset_s, 0.0, 0.001);
  EXPECT_EQ(ins.time.field, "offset_time");
  EXPECT_TRUE(ins.warnings.empty()) << Joined(ins.warnings);
  // with the rig given: the rig's units, same speed
  const BagInspection given = InspectBag(path, rig, true);
  EXPECT_NEAR(given.motor_speed_mean, ins.motor_speed_mean, 1e-9);
  EXPECT_TRUE(Contains(given.motor_units_assumed, "the rig's")) << given.motor_units_assumed;
}

/// Inspects a recording written with `layout`.
BagInspection InspectRecording(const test::SyntheticRecording& rec,
                               const test::BagLayout& layout,
                               const std::string& tag) {
  const std::string path = test::MakeTempDir(tag) + "/rec.bag";
  test::WriteBag(path, rec, layout);
  return InspectBag(path, test::RigFor(layout), true);
}

test::RecordingOptions TurningRecording() {
  test::RecordingOptions o;
  o.frames = 20;  // 2 s
  o.points_per_frame = 40;
  o.motor_speed_rad_s = 4.0;
  o.lidar_latency = 0;
  o.motor_latency = 0;
  return o;
}

TEST(InspectBag, WarnsAboutAStillMotor) {
  test::RecordingOptions o = TurningRecording();
  const BagInspection turning = InspectRecording(test::MakeRecording(o), {}, "inspect_turning");
  EXPECT_EQ(turning.motor_direction, "counter-clockwise");
  EXPECT_FALSE(AnyContains(turning.warnings, "does not turn")) << Joined(turning.warnings);
  o.motor_speed_rad_s = 0.0;
  const BagInspection still = InspectRecording(test::MakeRecording(o), {}, "inspect_still");
  EXPECT_EQ(still.motor_direction, "stopped");
  EXPECT_TRUE(AnyContains(still.warnings, "does not turn")) << Joined(still.warnings);
  o.motor_speed_rad_s = -4.0;
  const BagInspection cw = InspectRecording(test::MakeRecording(o), {}, "inspect_cw");
  EXPECT_EQ(cw.motor_direction, "clockwise");
  EXPECT_NEAR(cw.motor_speed_mean, -4.0, 0.04);
}

TEST(InspectBag, WarnsAboutAnEncoderGap) {
  test::SyntheticRecording rec = test::MakeRecording(TurningRecording());
  const BagInspection clean = InspectRecording(rec, {}, "inspect_nogap");
  EXPECT_FALSE(AnyContains(clean.warnings, "encoder gap")) << Joined(clean.warnings);
  const Nanos from = rec.frames[5].points.front().time;
  rec.motor.erase(std::remove_if(rec.motor.begin(),
                                 rec.motor.end(),
                                 [&](const test::MotorSample& s) {
                                   return s.stamp > from && s.stamp < from + 500 * kMilli;
                                 }),
                  rec.motor.end());
  const BagInspection gap = InspectRecording(rec, {}, "inspect_gap");
  EXPECT_TRUE(AnyContains(gap.warnings, "encoder gap")) << Joined(gap.warnings);
  EXPECT_NEAR(gap.motor_max_gap_s, 0.5, 0.005);
}

TEST(InspectBag, WarnsAboutDifferentClocks) {
  test::SyntheticRecording rec = test::MakeRecording(TurningRecording());
  test::BagLayout layout;
  layout.motor = MotorKind::kJointState;
  const BagInspection same = InspectRecording(rec, layout, "inspect_clock");
  EXPECT_NEAR(same.stamp_offset_s, 0.0, 1e-6);
  EXPECT_FALSE(AnyContains(same.warnings, "different clocks")) << Joined(same.warnings);
  for (auto& s : rec.motor) s.stamp -= 100 * kSecond;  // encoder stamped by another clock
  const BagInspection apart = InspectRecording(rec, layout, "inspect_clocks");
  EXPECT_NEAR(apart.stamp_offset_s, 100.0, 1e-3);
  EXPECT_NEAR(apart.motor_latency_s, 100.0, 1e-3);
  EXPECT_TRUE(AnyContains(apart.warnings, "different clocks")) << Joined(apart.warnings);
}

TEST(InspectBag, UnresolvedStreamsAreReportedNotThrown) {
  const std::string dir = test::MakeTempDir("inspect_topics");
  const test::SyntheticRecording rec = test::MakeRecording(SmallRecording());
  const std::string path = dir + "/two.bag";
  {
    test::BagWriter w(path);
    w.WriteLidar("/a", LidarKind::kLivoxV2, rec.frames);
    w.WriteLidar("/b", LidarKind::kHesai, rec.frames);
    w.WriteMotor("/motor", MotorKind::kString, rec.motor);
  }
  const BagInspection ins = InspectBag(path, Rig{}, false);
  EXPECT_FALSE(ins.streams.has_value());
  EXPECT_TRUE(Contains(ins.streams_error, "/a")) << ins.streams_error;
  EXPECT_TRUE(Contains(ins.streams_error, "/b")) << ins.streams_error;
  EXPECT_EQ(ins.summary.topics.size(), 3u);
}

}  // namespace
}  // namespace limo
