// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "bag_fixtures.hpp"

#include <gtest/gtest.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Float32.h>
#include <std_msgs/Float64.h>
#include <std_msgs/String.h>
#include <unistd.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>

#include "bag/raw_message.hpp"
#include "limo/bag/messages.hpp"

namespace limo::test {
namespace {

namespace fs = std::filesystem;
constexpr double kPi = 3.14159265358979323846;
constexpr const char* kLivoxMd5 = "e4d6829bdfe657cb6c21a746c86b21a6";

template <class T>
void Put(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

sensor_msgs::PointField Field(const char* name, std::uint32_t offset, std::uint8_t type) {
  sensor_msgs::PointField f;
  f.name = name;
  f.offset = offset;
  f.datatype = type;
  f.count = 1;
  return f;
}

}  // namespace

sensor_msgs::PointCloud2 MakePointCloud2(LidarKind kind, const SyntheticFrame& frame) {
  using PF = sensor_msgs::PointField;
  sensor_msgs::PointCloud2 c;
  c.header.stamp = RosTime(HeaderStamp(kind, frame));
  c.header.frame_id = "sensor";
  const auto n = static_cast<std::uint32_t>(frame.points.size());
  c.height = 1;
  c.width = n;
  switch (kind) {
    case LidarKind::kLivoxPointCloud2:
      c.fields = {Field("x", 0, PF::FLOAT32),
                  Field("y", 4, PF::FLOAT32),
                  Field("z", 8, PF::FLOAT32),
                  Field("intensity", 12, PF::FLOAT32),
                  Field("tag", 16, PF::UINT8),
                  Field("line", 17, PF::UINT8),
                  Field("timestamp", 18, PF::FLOAT64)};
      c.point_step = 26;
      break;
    case LidarKind::kOuster:
      // organised: 4 rows (beams)
      c.height = 4;
      c.width = n / 4;
      c.fields = {Field("x", 0, PF::FLOAT32),
                  Field("y", 4, PF::FLOAT32),
                  Field("z", 8, PF::FLOAT32),
                  Field("intensity", 16, PF::FLOAT32),
                  Field("t", 20, PF::UINT32),
                  Field("reflectivity", 24, PF::UINT16),
                  Field("ring", 26, PF::UINT16),
                  Field("ambient", 28, PF::UINT16),
                  Field("range", 32, PF::UINT32)};
      c.point_step = 48;
      break;
    case LidarKind::kVelodyne:
      c.fields = {Field("x", 0, PF::FLOAT32),
                  Field("y", 4, PF::FLOAT32),
                  Field("z", 8, PF::FLOAT32),
                  Field("intensity", 16, PF::FLOAT32),
                  Field("ring", 20, PF::UINT16),
                  Field("time", 24, PF::FLOAT32)};
      c.point_step = 32;
      break;
    case LidarKind::kHesai:
      c.fields = {Field("x", 0, PF::FLOAT32),
                  Field("y", 4, PF::FLOAT32),
                  Field("z", 8, PF::FLOAT32),
                  Field("intensity", 16, PF::FLOAT32),
                  Field("timestamp", 24, PF::FLOAT64),
                  Field("ring", 32, PF::UINT16)};
      c.point_step = 48;
      break;
    case LidarKind::kLivoxV1:
    case LidarKind::kLivoxV2:
      throw std::logic_error("MakeCloud: CustomMsg is not a PointCloud2");
  }
  c.is_bigendian = false;
  c.row_step = c.point_step * c.width;
  c.is_dense = false;
  c.data.assign(static_cast<std::size_t>(c.row_step) * c.height, 0);
  const Nanos stamp = HeaderStamp(kind, frame);
  std::uint8_t* d = c.data.data();
  for (const SyntheticPoint& p : frame.points) {
    Put(d, p.x);
    Put(d + 4, p.y);
    Put(d + 8, p.z);
    switch (kind) {
      case LidarKind::kLivoxPointCloud2:
        Put(d + 12, p.intensity);
        Put(d + 16, std::uint8_t{0x10});
        Put(d + 17, static_cast<std::uint8_t>(p.ring));
        Put(d + 18, static_cast<double>(p.time));
        break;
      case LidarKind::kOuster:
        Put(d + 16, p.intensity);
        Put(d + 20, static_cast<std::uint32_t>(p.time - stamp));
        Put(d + 24, static_cast<std::uint16_t>(p.intensity));
        Put(d + 26, p.ring);
        Put(d + 28, std::uint16_t{77});
        Put(d + 32, p.range_mm);
        break;
      case LidarKind::kVelodyne:
        Put(d + 16, p.intensity);
        Put(d + 20, p.ring);
        Put(d + 24, static_cast<float>(1e-9 * static_cast<double>(p.time - stamp)));
        break;
      case LidarKind::kHesai:
        Put(d + 16, p.intensity);
        Put(d + 24, Seconds(p.time));
        Put(d + 32, p.ring);
        break;
      default:
        break;
    }
    d += c.point_step;
  }
  return c;
}

std::string MakeTempDir(const std::string& tag) {
  static std::atomic<int> counter{0};
  const fs::path dir =
      fs::path(::testing::TempDir()) /
      ("limo_test_bag_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + "_" + tag);
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

double Seconds(Nanos t) {
  return bag::ToSeconds(static_cast<std::uint32_t>(t / kSecond),
                        static_cast<std::uint32_t>(t % kSecond));
}

ros::Time RosTime(Nanos t) {
  return ros::Time(static_cast<std::uint32_t>(t / kSecond),
                   static_cast<std::uint32_t>(t % kSecond));
}

const char* Name(LidarKind k) {
  switch (k) {
    case LidarKind::kLivoxV1:
      return "LivoxV1";
    case LidarKind::kLivoxV2:
      return "LivoxV2";
    case LidarKind::kLivoxPointCloud2:
      return "LivoxPointCloud2";
    case LidarKind::kOuster:
      return "Ouster";
    case LidarKind::kVelodyne:
      return "Velodyne";
    case LidarKind::kHesai:
      return "Hesai";
  }
  return "?";
}

std::vector<LidarKind> AllLidarKinds() {
  return {LidarKind::kLivoxV1,
          LidarKind::kLivoxV2,
          LidarKind::kLivoxPointCloud2,
          LidarKind::kOuster,
          LidarKind::kVelodyne,
          LidarKind::kHesai};
}

const char* Name(MotorKind k) {
  switch (k) {
    case MotorKind::kString:
      return "String";
    case MotorKind::kJointState:
      return "JointState";
    case MotorKind::kFloat64:
      return "Float64";
    case MotorKind::kFloat32:
      return "Float32";
    case MotorKind::kStampedInt:
      return "StampedInt";
  }
  return "?";
}

double RawMotorValue(MotorKind kind, double angle_rad) {
  switch (kind) {
    case MotorKind::kString:
      return angle_rad * 180.0 / kPi;
    case MotorKind::kJointState:
    case MotorKind::kFloat64:
      return angle_rad;
    case MotorKind::kFloat32:
      return static_cast<double>(static_cast<float>(angle_rad));
    case MotorKind::kStampedInt: {
      const auto counts = static_cast<std::int64_t>(
          std::llround(angle_rad / (2.0 * kPi) * static_cast<double>(kCountsPerRev)));
      return static_cast<double>(((counts % kCountsPerRev) + kCountsPerRev) % kCountsPerRev);
    }
  }
  return 0.0;
}

MotorModel MotorModelFor(MotorKind kind) {
  MotorModel m;
  switch (kind) {
    case MotorKind::kString:
      m.units = AngleUnits::kDeg;
      break;
    case MotorKind::kStampedInt:
      m.units = AngleUnits::kCounts;
      m.counts_per_rev = kCountsPerRev;
      break;
    default:
      m.units = AngleUnits::kRad;
      break;
  }
  return m;
}

SyntheticRecording MakeRecording(const RecordingOptions& o) {
  SyntheticRecording rec;
  std::mt19937 rng(o.seed);
  std::uniform_real_distribution<double> u(-2.5, 2.5);
  const Nanos n = o.points_per_frame;
  for (int k = 0; k < o.frames; ++k) {
    SyntheticFrame f;
    const Nanos frame_start = o.start + k * o.frame_period;
    for (Nanos i = 0; i < n; ++i) {
      SyntheticPoint p;
      p.time = frame_start + i * o.frame_period / n;
      const double a = u(rng), b = u(rng);
      switch (i % 3) {
        case 0:
          p.x = 4.0f;
          p.y = static_cast<float>(a);
          p.z = static_cast<float>(b);
          break;
        case 1:
          p.x = static_cast<float>(a + 1.0);
          p.y = -3.0f;
          p.z = static_cast<float>(b);
          break;
        default:
          p.x = static_cast<float>(a + 1.0);
          p.y = static_cast<float>(b);
          p.z = -1.2f;
          break;
      }
      p.intensity = static_cast<float>((i * 37 + k) % 256);
      p.ring = static_cast<std::uint16_t>(i % 4);
      if (o.zero_every > 0 && i % o.zero_every == o.zero_every - 1) {
        p.x = p.y = p.z = 0.0f;
        p.intensity = 0.0f;
      }
      p.range_mm = static_cast<std::uint32_t>(std::llround(
          1000.0 * std::sqrt(static_cast<double>(p.x) * p.x + static_cast<double>(p.y) * p.y +
                             static_cast<double>(p.z) * p.z)));
      f.points.push_back(p);
    }
    f.receive = f.points.back().time + o.lidar_latency;
    rec.frames.push_back(std::move(f));
  }
  const Nanos first = o.start - o.motor_lead;
  const Nanos last = rec.frames.back().points.back().time + o.motor_lead;
  const auto step = static_cast<Nanos>(std::llround(1e9 / o.motor_rate_hz));
  for (Nanos t = first; t <= last; t += step) {
    MotorSample s;
    s.stamp = t;
    s.receive = t + o.motor_latency;
    s.angle_rad = 0.3 + o.motor_speed_rad_s * 1e-9 * static_cast<double>(t - o.start);
    rec.motor.push_back(s);
  }
  return rec;
}

Scan ExpectedScan(const std::vector<SyntheticFrame>& frames) {
  Scan s;
  for (const SyntheticFrame& f : frames) {
    for (const SyntheticPoint& p : f.points) {
      if (p.zero()) continue;
      s.points.emplace_back(p.x, p.y, p.z);
      s.times.push_back(Seconds(p.time));
      s.intensity.push_back(p.intensity);
    }
  }
  return s;
}

Nanos HeaderStamp(LidarKind kind, const SyntheticFrame& frame, Nanos livox_header_offset) {
  switch (kind) {
    case LidarKind::kLivoxV1:
    case LidarKind::kLivoxV2:
      return frame.points.front().time + livox_header_offset;
    case LidarKind::kVelodyne:
      return frame.points.back().time;
    default:
      return frame.points.front().time;
  }
}

std::vector<std::uint8_t> PointCloud2Bytes(LidarKind kind, const SyntheticFrame& frame) {
  return Serialize(MakePointCloud2(kind, frame));
}

std::vector<std::uint8_t> LivoxBytes(const SyntheticFrame& frame, Nanos header_offset) {
  const Nanos timebase = frame.points.front().time;
  std::vector<bag::LivoxPoint> pts;
  for (const SyntheticPoint& p : frame.points) {
    bag::LivoxPoint q;
    q.offset_time = static_cast<std::uint32_t>(p.time - timebase);
    q.x = p.x;
    q.y = p.y;
    q.z = p.z;
    q.reflectivity = static_cast<std::uint8_t>(p.intensity);
    q.tag = 0x10;
    q.line = static_cast<std::uint8_t>(p.ring);
    pts.push_back(q);
  }
  std::vector<std::uint8_t> bytes =
      bag::EncodeLivoxCustom(0, static_cast<std::uint64_t>(timebase), "livox_frame", pts);
  if (header_offset != 0) {
    // header.stamp (sec, nsec) at bytes 4..11, after seq
    const Nanos stamp = timebase + header_offset;
    Put(bytes.data() + 4, static_cast<std::uint32_t>(stamp / kSecond));
    Put(bytes.data() + 8, static_cast<std::uint32_t>(stamp % kSecond));
  }
  return bytes;
}

std::vector<std::uint8_t> MotorBytes(MotorKind kind,
                                     const MotorSample& sample,
                                     std::uint32_t seq,
                                     const JointLayout& joints) {
  const double raw = RawMotorValue(kind, sample.angle_rad);
  switch (kind) {
    case MotorKind::kString: {
      std_msgs::String s;
      char buf[80];
      std::snprintf(buf, sizeof(buf), "Position:%.17g,Speed:3.0", raw);
      s.data = buf;
      return Serialize(s);
    }
    case MotorKind::kJointState: {
      sensor_msgs::JointState j;
      j.header.seq = seq;
      j.header.stamp = RosTime(sample.stamp);
      j.header.frame_id = "";
      j.name = joints.names;
      for (std::size_t i = 0; i < joints.names.size(); ++i)
        j.position.push_back(joints.names[i] == joints.motor ? raw : 100.0 + i);
      return Serialize(j);  // velocity and effort stay empty
    }
    case MotorKind::kFloat64: {
      std_msgs::Float64 f;
      f.data = raw;
      return Serialize(f);
    }
    case MotorKind::kFloat32: {
      std_msgs::Float32 f;
      f.data = static_cast<float>(raw);
      return Serialize(f);
    }
    case MotorKind::kStampedInt:
      return bag::EncodeStampedInt32(
          seq, Seconds(sample.stamp), "encoder", static_cast<std::int32_t>(raw));
  }
  return {};
}

// ---------------------------------------------------------------------------------------------

BagWriter::BagWriter(const std::string& path) {
  bag_.open(path, rosbag::bagmode::Write);
  open_ = true;
}

BagWriter::~BagWriter() {
  try {
    Close();
  } catch (...) {
  }
}

void BagWriter::Close() {
  if (open_) bag_.close();
  open_ = false;
}

void BagWriter::WriteLidar(const std::string& topic,
                           LidarKind kind,
                           const std::vector<SyntheticFrame>& frames,
                           Nanos livox_header_offset) {
  for (const SyntheticFrame& f : frames) {
    if (kind == LidarKind::kLivoxV1 || kind == LidarKind::kLivoxV2) {
      WriteRaw(topic,
               f.receive,
               kind == LidarKind::kLivoxV1 ? "livox_ros_driver/CustomMsg"
                                           : "livox_ros_driver2/CustomMsg",
               kLivoxMd5,
               bag::kLivoxCustomMsgDefinition,
               LivoxBytes(f, livox_header_offset));
    } else {
      bag_.write(topic, RosTime(f.receive), MakePointCloud2(kind, f));
    }
  }
}

void BagWriter::WriteMotor(const std::string& topic,
                           MotorKind kind,
                           const std::vector<MotorSample>& samples,
                           const JointLayout& joints) {
  std::uint32_t seq = 0;
  for (const MotorSample& s : samples) {
    const ros::Time t = RosTime(s.receive);
    const double raw = RawMotorValue(kind, s.angle_rad);
    switch (kind) {
      case MotorKind::kString: {
        std_msgs::String m;
        char buf[80];
        std::snprintf(buf, sizeof(buf), "Position:%.17g,Speed:3.0", raw);
        m.data = buf;
        bag_.write(topic, t, m);
        break;
      }
      case MotorKind::kJointState: {
        sensor_msgs::JointState j;
        j.header.seq = seq;
        j.header.stamp = RosTime(s.stamp);
        j.name = joints.names;
        for (std::size_t i = 0; i < joints.names.size(); ++i)
          j.position.push_back(joints.names[i] == joints.motor ? raw : 100.0 + i);
        bag_.write(topic, t, j);
        break;
      }
      case MotorKind::kFloat64: {
        std_msgs::Float64 m;
        m.data = raw;
        bag_.write(topic, t, m);
        break;
      }
      case MotorKind::kFloat32: {
        std_msgs::Float32 m;
        m.data = static_cast<float>(raw);
        bag_.write(topic, t, m);
        break;
      }
      case MotorKind::kStampedInt:
        WriteRaw(topic,
                 s.receive,
                 "fast_lio/StampedInt32",
                 bag::kStampedInt32Md5,
                 bag::kStampedInt32Definition,
                 MotorBytes(kind, s, seq));
        break;
    }
    ++seq;
  }
}

void BagWriter::WriteRaw(const std::string& topic,
                         Nanos receive,
                         const std::string& datatype,
                         const std::string& md5sum,
                         const std::string& definition,
                         const std::vector<std::uint8_t>& bytes) {
  const detail::RawMessage m{datatype, md5sum, definition, bytes};
  bag_.write(topic, RosTime(receive), m);
}

void WriteBag(const std::string& path, const SyntheticRecording& rec, const BagLayout& layout) {
  BagWriter w(path);
  w.WriteMotor(layout.motor_topic, layout.motor, rec.motor, layout.joints);
  w.WriteLidar(layout.lidar_topic, layout.lidar, rec.frames, layout.livox_header_offset);
  w.Close();
}

Rig RigFor(const BagLayout& layout) {
  Rig rig;
  rig.extrinsic.roll_rad = 0.02;
  rig.extrinsic.pitch_rad = -1.0;
  rig.extrinsic.yaw_rad = 0.1;
  rig.extrinsic.translation = Eigen::Vector3d(0.03, -0.02, 0.1);
  rig.motor = MotorModelFor(layout.motor);
  rig.lidar.topic = layout.lidar_topic;
  rig.motor_stream.topic = layout.motor_topic;
  if (layout.motor == MotorKind::kJointState) rig.motor_stream.joint = layout.joints.motor;
  return rig;
}

Error CatchError(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const Error& e) {
    return e;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected a limo::Error, got " << e.what();
    return Error(ErrorCode::kNotConverged, "<wrong exception type>");
  }
  ADD_FAILURE() << "expected a limo::Error";
  return Error(ErrorCode::kNotConverged, "<no error thrown>");
}

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

std::string ReadFileBytes(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(f), std::istreambuf_iterator<char>());
}

void WriteFileBytes(const std::string& path, const std::string& bytes) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace limo::test
