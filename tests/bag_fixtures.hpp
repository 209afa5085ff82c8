// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Test fixtures of the bag layer: small synthetic recordings (points on a few planes, a motor
// turning at constant speed) and real ROS1 bags written from them with the rosbag C++ writer,
// in every LiDAR and motor message layout the readers decode.
//
// Every time is an integer number of nanoseconds since the epoch, so that each encoding (ROS
// time, Livox timebase + offset_time, relative or absolute PointCloud2 fields) is exact or
// within the resolution of its field.

#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <sensor_msgs/PointCloud2.h>

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/core/types.hpp"

namespace limo::test {

using Nanos = std::int64_t;
inline constexpr Nanos kSecond = 1000000000;
inline constexpr Nanos kMilli = 1000000;

/// A fresh, empty directory for one test: unique per process and call.
std::string MakeTempDir(const std::string& tag);

/// Seconds as the decoders compute them: sec + 1e-9 * nsec.
double Seconds(Nanos t);
ros::Time RosTime(Nanos t);

/// The LiDAR layouts of real drivers.
enum class LidarKind {
  kLivoxV1,           ///< livox_ros_driver/CustomMsg
  kLivoxV2,           ///< livox_ros_driver2/CustomMsg (same bytes and MD5)
  kLivoxPointCloud2,  ///< livox_ros_driver2 PointCloud2: timestamp float64 absolute ns, packed
  kOuster,            ///< t uint32 ns relative to header.stamp (scan start), PCL-aligned, 48 B
  kVelodyne,          ///< time float32 s relative to header.stamp (last point), 32 B
  kHesai,             ///< timestamp float64 absolute s, ring uint16
};
const char* Name(LidarKind k);
std::vector<LidarKind> AllLidarKinds();

/// The motor message types of real rigs.
enum class MotorKind {
  kString,      ///< std_msgs/String "Position:<deg>,Speed:..." (receive time)
  kJointState,  ///< sensor_msgs/JointState, several joints, velocity and effort empty
  kFloat64,     ///< std_msgs/Float64 [rad] (receive time)
  kFloat32,     ///< std_msgs/Float32 [rad] (receive time)
  kStampedInt,  ///< fast_lio/StampedInt32: Header + int32 counts (wrapping at kCountsPerRev)
};
const char* Name(MotorKind k);

/// Counts per turn of the stamped-int motor.
inline constexpr std::int64_t kCountsPerRev = 65536;

/// The recorded value of a motor angle in a message of `kind`, as the reader returns it:
/// degrees (String), radians (JointState, Float64), radians rounded to float (Float32),
/// counts wrapped into [0, kCountsPerRev) (stamped int).
double RawMotorValue(MotorKind kind, double angle_rad);
/// The motor model that reads those raw values back as radians.
MotorModel MotorModelFor(MotorKind kind);

struct SyntheticPoint {
  float x = 0, y = 0, z = 0;
  float intensity = 0;  ///< an integer in [0, 255]: exact as a Livox reflectivity
  std::uint16_t ring = 0;
  Nanos time = 0;  ///< absolute
  std::uint32_t range_mm = 0;
  bool zero() const { return x == 0.0f && y == 0.0f && z == 0.0f; }
};

struct SyntheticFrame {
  Nanos receive = 0;  ///< bag time of the message
  std::vector<SyntheticPoint> points;
};

struct MotorSample {
  Nanos stamp = 0;    ///< header stamp (types with a header)
  Nanos receive = 0;  ///< bag time
  double angle_rad = 0.0;
};

struct SyntheticRecording {
  std::vector<SyntheticFrame> frames;
  std::vector<MotorSample> motor;
};

struct RecordingOptions {
  Nanos start = 1700000000 * kSecond + 123456789;  ///< first point
  int frames = 5;
  Nanos frame_period = 100 * kMilli;
  int points_per_frame = 240;        ///< a multiple of 4 (Ouster rows)
  int zero_every = 0;                ///< every n-th point (n > 0) is a (0, 0, 0) no-return
  Nanos lidar_latency = 2 * kMilli;  ///< receive time - last point time
  double motor_rate_hz = 250.0;
  double motor_speed_rad_s = 2.0;
  Nanos motor_lead = 300 * kMilli;   ///< the motor stream starts this early and ends this late
  Nanos motor_latency = 3 * kMilli;  ///< receive time - header stamp
  std::uint32_t seed = 7;
};

/// Points on three planes (x = 4, y = -3, z = -1.2 in L) and a motor at constant speed.
SyntheticRecording MakeRecording(const RecordingOptions& o = {});

/// The points a reader keeps (no-returns dropped), in bag order, times in seconds.
Scan ExpectedScan(const std::vector<SyntheticFrame>& frames);

/// The header.stamp a LiDAR message of `kind` carries for `frame`: the first point's time,
/// except Velodyne (the last point's time) and Livox CustomMsg (timebase + header_offset).
Nanos HeaderStamp(LidarKind kind, const SyntheticFrame& frame, Nanos livox_header_offset = 0);

/// Joint names of the JointState messages; the motor is `joint`, the others carry other values.
struct JointLayout {
  std::vector<std::string> names = {"base_link_joint", "motor_joint", "camera_joint"};
  std::string motor = "motor_joint";
};

/// A ROS1 bag being written (rosbag::Bag in write mode).
class BagWriter {
 public:
  explicit BagWriter(const std::string& path);
  ~BagWriter();
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  /// One message per frame, received at frame.receive.
  /// @param livox_header_offset CustomMsg only: header.stamp - timebase (the driver writes 0)
  void WriteLidar(const std::string& topic,
                  LidarKind kind,
                  const std::vector<SyntheticFrame>& frames,
                  Nanos livox_header_offset = 0);
  /// One message per sample, received at sample.receive.
  void WriteMotor(const std::string& topic,
                  MotorKind kind,
                  const std::vector<MotorSample>& samples,
                  const JointLayout& joints = {});
  /// A message given by its serialised bytes and run-time type.
  void WriteRaw(const std::string& topic,
                Nanos receive,
                const std::string& datatype,
                const std::string& md5sum,
                const std::string& definition,
                const std::vector<std::uint8_t>& bytes);
  rosbag::Bag& bag() { return bag_; }
  void Close();

 private:
  rosbag::Bag bag_;
  bool open_ = false;
};

struct BagLayout {
  LidarKind lidar = LidarKind::kLivoxV2;
  std::string lidar_topic = "/lidar";
  MotorKind motor = MotorKind::kString;
  std::string motor_topic = "/motor";
  JointLayout joints;
  Nanos livox_header_offset = 0;
};

/// Writes `rec` as a bag with one LiDAR and one motor topic.
void WriteBag(const std::string& path, const SyntheticRecording& rec, const BagLayout& layout);

/// The rig that reads a bag of `layout` (topics named, motor model for its units).
Rig RigFor(const BagLayout& layout);

/// The serialised bytes of a ROS message.
template <class M>
std::vector<std::uint8_t> Serialize(const M& m) {
  std::vector<std::uint8_t> bytes(ros::serialization::serializationLength(m));
  ros::serialization::OStream s(bytes.data(), static_cast<std::uint32_t>(bytes.size()));
  ros::serialization::serialize(s, m);
  return bytes;
}

/// The PointCloud2 of `frame` in `kind`'s layout (not for CustomMsg).
sensor_msgs::PointCloud2 MakePointCloud2(LidarKind kind, const SyntheticFrame& frame);
/// Its serialised bytes.
std::vector<std::uint8_t> PointCloud2Bytes(LidarKind kind, const SyntheticFrame& frame);
/// The serialised CustomMsg of `frame`.
std::vector<std::uint8_t> LivoxBytes(const SyntheticFrame& frame, Nanos header_offset = 0);
/// The serialised motor message of `sample`.
std::vector<std::uint8_t> MotorBytes(MotorKind kind,
                                     const MotorSample& sample,
                                     std::uint32_t seq = 0,
                                     const JointLayout& joints = {});

/// Runs fn and returns the limo::Error it throws (a test failure if it throws none).
Error CatchError(const std::function<void()>& fn);
bool Contains(const std::string& haystack, const std::string& needle);

/// File helpers.
std::string ReadFileBytes(const std::string& path);
void WriteFileBytes(const std::string& path, const std::string& bytes);

}  // namespace limo::test
