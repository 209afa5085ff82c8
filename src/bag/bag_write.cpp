// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Writing bags: the assembled (motor-compensated) cloud in the base frame, and simulated
// recordings. Messages without a generated C++ type (Livox CustomMsg, stamped integers) are
// written from their bytes through RawMessage, whose ROS traits carry the type at run time.
#include <rosbag/bag.h>
#include <rosbag/exceptions.h>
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
#include <numeric>

#include "bag/internal.hpp"
#include "bag/raw_message.hpp"
#include "limo/bag/assemble_frame.hpp"
#include "limo/bag/messages.hpp"
#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo {
namespace {

/// A bag written to `<path>.partial` and renamed over `path` by Commit(); removed otherwise.
class PendingBag {
 public:
  PendingBag(const std::string& path, const std::string& compression)
      : path_(path), tmp_(path + ".partial") {
    // Checked before the file is created: a throwing constructor runs no destructor, which
    // would leave <path>.partial behind.
    if (compression != "none" && compression != "lz4" && compression != "bz2") {
      throw Error(ErrorCode::kInvalidConfig,
                  "bag compression must be none, lz4 or bz2, got '" + compression + "'");
    }
    try {
      bag_.open(tmp_, rosbag::bagmode::Write);
      if (compression == "lz4") {
        bag_.setCompression(rosbag::compression::LZ4);
      } else if (compression == "bz2") {
        bag_.setCompression(rosbag::compression::BZ2);
      }
    } catch (const std::exception& e) {
      throw Error(ErrorCode::kIo, "cannot write bag " + path + ": " + e.what());
    }
  }
  ~PendingBag() {
    if (committed_) return;
    try {
      bag_.close();
    } catch (...) {
    }
    std::error_code ec;
    std::filesystem::remove(tmp_, ec);
  }
  rosbag::Bag& bag() { return bag_; }
  void Commit() {
    try {
      bag_.close();
    } catch (const std::exception& e) {
      throw Error(ErrorCode::kIo, "cannot write bag " + path_ + ": " + e.what());
    }
    std::error_code ec;
    std::filesystem::rename(tmp_, path_, ec);
    if (ec) throw Error(ErrorCode::kIo, "cannot write bag " + path_ + ": " + ec.message());
    committed_ = true;
  }

 private:
  std::string path_, tmp_;
  rosbag::Bag bag_;
  bool committed_ = false;
};

ros::Time Stamp(double s) { return ros::Time(s); }

template <class T>
void Put(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

}  // namespace

AssembleBagReport WriteAssembledBag(const std::string& input,
                                    const std::string& output,
                                    const Rig& rig,
                                    const AssembleBagOptions& options,
                                    const ProgressCallback& progress) {
  if (std::filesystem::weakly_canonical(input) == std::filesystem::weakly_canonical(output))
    throw Error(ErrorCode::kInvalidConfig, "the output bag must differ from the input bag");
  const BagReader reader(input);
  const BagStreams streams = reader.Resolve(rig.lidar, rig.motor_stream);
  const EncoderSamples encoder = ToEncoderSamples(
      reader.ReadMotor(
          streams, rig.motor_stream, -std::numeric_limits<double>::infinity(), HUGE_VAL),
      streams.motor_stamp);
  if (encoder.size() < 2) {
    throw Error(ErrorCode::kInvalidInput,
                "bag " + input + ": the motor topic " + streams.motor_topic + " has " +
                    std::to_string(encoder.size()) + " usable message(s)");
  }
  const MotorTrajectory motor(encoder, rig.motor);
  AssembleBagReport report;
  PendingBag out(output, options.compression);
  rosbag::Bag in;
  bag::LidarDecodeState state;
  LidarFrame frame;
  std::vector<std::uint8_t> buffer;
  bag::FrameAssemblyScratch scratch;
  try {
    in.open(input, rosbag::bagmode::Read);
    rosbag::View view(in);
    const std::size_t total = view.size();
    const std::size_t step = std::max<std::size_t>(1, total / 200);
    std::size_t done = 0;
    for (const rosbag::MessageInstance& m : view) {
      if (progress && ++done % step == 0) progress(static_cast<double>(done) / total);
      const std::string& topic = m.getTopic();
      if (topic == options.topic) continue;  // replaced by this run's output
      const bool is_lidar = topic == streams.lidar_topic;
      if (!is_lidar || options.copy_lidar) {
        out.bag().write(topic, m.getTime(), m, m.getConnectionHeader());
        if (!is_lidar) ++report.copied;
      }
      if (!is_lidar) continue;
      buffer.resize(m.size());
      ros::serialization::OStream os(buffer.data(), static_cast<std::uint32_t>(buffer.size()));
      m.write(os);
      if (streams.lidar_type == LidarMessageType::kLivoxCustom) {
        bag::DecodeLivoxCustom(buffer.data(), buffer.size(), rig.lidar, &state, &frame);
      } else {
        bag::DecodePointCloud2(buffer.data(), buffer.size(), rig.lidar, &state, &frame);
      }
      // range limits, then eq. 1 with the motor angle interpolated per point
      sensor_msgs::PointCloud2 cloud;
      if (!bag::AssembleFrame(frame,
                              motor,
                              rig,
                              options,
                              static_cast<std::uint32_t>(report.frames),
                              &cloud,
                              &report,
                              &scratch)) {
        continue;
      }
      out.bag().write(options.topic, m.getTime(), cloud);
      ++report.frames;
      report.points += cloud.width;
    }
  } catch (const Error& e) {
    throw Error(e.code(), "bag " + input + ": " + e.what());
  } catch (...) {
    detail::Rethrow(input);
  }
  out.Commit();
  if (progress) progress(1.0);
  return report;
}

// ---------------------------------------------------------------------------------------------
// Simulated recordings.
// ---------------------------------------------------------------------------------------------

namespace {

void WriteLidarFrame(rosbag::Bag* bag,
                     const SimulatedBagOptions& o,
                     const Scan& scan,
                     std::size_t begin,
                     std::size_t end,
                     std::uint32_t seq) {
  const double t0 = scan.times[begin];
  const double t_last = scan.times[end - 1];
  const auto intensity = [&](std::size_t i) {
    return scan.intensity.empty() ? 0.0f : scan.intensity[i];
  };
  if (o.lidar == LidarMessageType::kLivoxCustom) {
    // timebase in whole ns: the first point's time rounded; offsets from it.
    const double whole = std::floor(t0);
    const auto timebase_ns = static_cast<std::uint64_t>(whole) * 1000000000ULL +
                             static_cast<std::uint64_t>(std::llround((t0 - whole) * 1e9));
    const double base = static_cast<double>(timebase_ns / 1000000000ULL) +
                        1e-9 * static_cast<double>(timebase_ns % 1000000000ULL);
    std::vector<bag::LivoxPoint> pts(end - begin);
    for (std::size_t i = begin; i < end; ++i) {
      bag::LivoxPoint& p = pts[i - begin];
      p.offset_time =
          static_cast<std::uint32_t>(std::max(0.0, std::round((scan.times[i] - base) * 1e9)));
      p.x = static_cast<float>(scan.points[i].x());
      p.y = static_cast<float>(scan.points[i].y());
      p.z = static_cast<float>(scan.points[i].z());
      p.reflectivity = static_cast<std::uint8_t>(std::clamp(intensity(i), 0.0f, 255.0f));
      p.tag = 0x10;
      p.line = static_cast<std::uint8_t>((i - begin) % 4);
    }
    detail::RawMessage msg{o.lidar_datatype,
                           bag::kLivoxCustomMsgMd5,
                           bag::kLivoxCustomMsgDefinition,
                           bag::EncodeLivoxCustom(seq, timebase_ns, "livox_frame", pts)};
    bag->write(o.lidar_topic, Stamp(t_last), msg);
    return;
  }
  // PointCloud2 as livox_ros_driver2 (xfer_format 0) writes it: x y z intensity, tag, line,
  // timestamp (float64 absolute ns), packed in 26 bytes.
  constexpr std::uint32_t kStep = 26;
  using PF = sensor_msgs::PointField;
  sensor_msgs::PointCloud2 c = bag::EmptyCloud(seq,
                                               t0,
                                               "livox_frame",
                                               end - begin,
                                               {bag::CloudField("x", 0, PF::FLOAT32),
                                                bag::CloudField("y", 4, PF::FLOAT32),
                                                bag::CloudField("z", 8, PF::FLOAT32),
                                                bag::CloudField("intensity", 12, PF::FLOAT32),
                                                bag::CloudField("tag", 16, PF::UINT8),
                                                bag::CloudField("line", 17, PF::UINT8),
                                                bag::CloudField("timestamp", 18, PF::FLOAT64)},
                                               kStep);
  std::uint8_t* d = c.data.data();
  for (std::size_t i = begin; i < end; ++i, d += kStep) {
    Put(d, static_cast<float>(scan.points[i].x()));
    Put(d + 4, static_cast<float>(scan.points[i].y()));
    Put(d + 8, static_cast<float>(scan.points[i].z()));
    Put(d + 12, intensity(i));
    Put(d + 16, std::uint8_t{0x10});
    Put(d + 17, static_cast<std::uint8_t>((i - begin) % 4));
    Put(d + 18, scan.times[i] * 1e9);
  }
  bag->write(o.lidar_topic, Stamp(t_last), c);
}

}  // namespace

Rig WriteSimulatedBag(const std::string& path,
                      const Scan& scan,
                      const EncoderSamples& encoder,
                      const Rig& rig,
                      const SimulatedBagOptions& o) {
  if (scan.size() == 0 || scan.times.size() != scan.size())
    throw Error(ErrorCode::kInvalidInput, "simulated bag: empty or inconsistent scan");
  if (!(o.frame_s > 0.0))
    throw Error(ErrorCode::kInvalidConfig, "simulated bag: frame_s must be > 0");
  Rig out = rig;
  out.lidar = LidarStream{};
  out.lidar.topic = o.lidar_topic;
  out.motor_stream = MotorStream{};
  out.motor_stream.topic = o.motor_topic;
  const std::int64_t cpr = rig.motor.counts_per_rev > 0 ? rig.motor.counts_per_rev : 65536;
  switch (o.motor) {
    case MotorMessageType::kString:
      out.motor.units = AngleUnits::kDeg;
      break;
    case MotorMessageType::kStampedInt:
      out.motor.units = AngleUnits::kCounts;
      out.motor.counts_per_rev = cpr;
      break;
    default:
      out.motor.units = AngleUnits::kRad;
      break;
  }
  if (o.motor == MotorMessageType::kJointState) out.motor_stream.joint = "motor_joint";

  PendingBag pending(path, "none");
  rosbag::Bag& bag = pending.bag();
  try {
    // Motor: one message per encoder sample, received at its stamp.
    for (std::size_t k = 0; k < encoder.size(); ++k) {
      const double rad = rig.motor.ToRadians(encoder.angles[k]);
      const double t = encoder.times[k];
      const auto seq = static_cast<std::uint32_t>(k);
      switch (o.motor) {
        case MotorMessageType::kString: {
          std_msgs::String s;
          s.data = Format("Position:%.9f,Speed:0", RadToDeg(rad));
          bag.write(o.motor_topic, Stamp(t), s);
          break;
        }
        case MotorMessageType::kJointState: {
          sensor_msgs::JointState j;
          j.header.seq = seq;
          j.header.stamp = Stamp(t);
          j.name = {"motor_joint"};
          j.position = {rad};
          bag.write(o.motor_topic, Stamp(t), j);
          break;
        }
        case MotorMessageType::kFloat64: {
          std_msgs::Float64 f;
          f.data = rad;
          bag.write(o.motor_topic, Stamp(t), f);
          break;
        }
        case MotorMessageType::kFloat32: {
          std_msgs::Float32 f;
          f.data = static_cast<float>(std::remainder(rad, kTwoPi));
          bag.write(o.motor_topic, Stamp(t), f);
          break;
        }
        case MotorMessageType::kStampedInt: {
          const double turns = rad / kTwoPi;
          const auto counts =
              static_cast<std::int64_t>(std::llround(turns * static_cast<double>(cpr)));
          const std::int64_t wrapped = ((counts % cpr) + cpr) % cpr;
          detail::RawMessage msg{
              "fast_lio/StampedInt32",
              bag::kStampedInt32Md5,
              bag::kStampedInt32Definition,
              bag::EncodeStampedInt32(seq, t, "", static_cast<std::int32_t>(wrapped))};
          bag.write(o.motor_topic, Stamp(t), msg);
          break;
        }
      }
    }
    // LiDAR: frames of frame_s, in point order.
    std::size_t begin = 0;
    std::uint32_t seq = 0;
    const double t_start = scan.times.front();
    while (begin < scan.size()) {
      const double frame_end = t_start + (seq + 1) * o.frame_s;
      std::size_t end = begin + 1;
      while (end < scan.size() && scan.times[end] < frame_end) ++end;
      WriteLidarFrame(&bag, o, scan, begin, end, seq++);
      begin = end;
    }
  } catch (const Error&) {
    throw;
  } catch (const std::exception& e) {
    throw Error(ErrorCode::kIo, "cannot write bag " + path + ": " + e.what());
  }
  pending.Commit();
  return out;
}

}  // namespace limo
