// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Writing bags in any format through bag::MessageSink (storage.hpp): the assembled
// (motor-compensated) cloud in the base frame with every other topic copied, and simulated
// recordings. The messages are serialised by the encoders of messages.cpp / point_cloud2.hpp
// in the output's encoding (ROS 1 or CDR), with the types of bag::MessageTypeInfo.
#include <algorithm>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numeric>

#include "bag/internal.hpp"
#include "limo/bag/assemble_frame.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo {
namespace {

template <class T>
void Put(std::uint8_t* p, T v) {
  std::memcpy(p, &v, sizeof(T));
}

bag::MessageEncoding EncodingOf(bag::StorageFormat f) {
  return f == bag::StorageFormat::kRos1 ? bag::MessageEncoding::kRos1 : bag::MessageEncoding::kCdr;
}

/// A topic of one of the types limo writes, in `encoding`.
bag::StoredTopic TopicOf(const std::string& name,
                         const bag::MessageTypeInfo& info,
                         bag::MessageEncoding encoding) {
  bag::StoredTopic t;
  t.name = name;
  t.encoding = encoding;
  if (encoding == bag::MessageEncoding::kRos1) {
    t.type = info.ros1_type;
    t.md5sum = info.ros1_md5;
    t.definition = info.ros1_definition;
  } else {
    t.type = info.ros2_type;
    t.definition = info.ros2_definition;
  }
  return t;
}

}  // namespace

AssembleBagReport WriteAssembledBag(const std::string& input,
                                    const std::string& output,
                                    const Rig& rig,
                                    const AssembleBagOptions& options,
                                    const ProgressCallback& progress) {
  namespace fs = std::filesystem;
  if (fs::weakly_canonical(input) == fs::weakly_canonical(output))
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
  const bag::MessageSource& source = reader.source();
  // The output: as asked, else from its name, else the input's family.
  const bag::BagOutput where = bag::ChooseBagOutput(output,
                                                    options.format,
                                                    source.format() == bag::StorageFormat::kRos1
                                                        ? bag::StorageFormat::kRos1
                                                        : bag::StorageFormat::kMcap);
  const bag::MessageEncoding encoding = EncodingOf(where.format);
  bag::SinkOptions sink_options;
  sink_options.compression = options.compression;
  sink_options.rosbag2_directory = where.rosbag2_directory;
  const std::unique_ptr<bag::MessageSink> sink =
      bag::OpenMessageSink(output, where.format, sink_options);

  // Every topic but the one this run writes, in the output's encoding (converted by definition
  // when the input's differs, or left out with a note when it cannot be).
  AssembleBagReport report;
  const std::vector<bag::StoredTopic>& topics = source.topics();
  std::vector<std::size_t> out_topic(topics.size(), SIZE_MAX);
  std::vector<std::unique_ptr<bag::Transcoder>> convert(topics.size());
  std::size_t lidar = SIZE_MAX;
  for (std::size_t i = 0; i < topics.size(); ++i) {
    const bag::StoredTopic& t = topics[i];
    if (t.name == streams.lidar_topic) lidar = i;
    if (t.name == options.topic) continue;  // replaced by this run's output
    if (t.name == streams.lidar_topic && !options.copy_lidar) continue;
    if (t.encoding == encoding) {
      out_topic[i] = sink->AddTopic(t);
      continue;
    }
    std::string why;
    convert[i] = bag::MakeTranscoder(t, encoding, &why);
    if (!convert[i]) {
      report.not_copied.push_back(t.name + " (" + t.type + "): " + why);
      continue;
    }
    out_topic[i] = sink->AddTopic(convert[i]->output_topic());
  }
  const std::size_t cloud_topic =
      sink->AddTopic(TopicOf(options.topic, bag::kPointCloud2Type, encoding));

  bag::LidarDecodeState state;
  LidarFrame frame;
  bag::FrameAssemblyScratch scratch;
  bag::PointCloud2 cloud;
  std::vector<std::uint8_t> converted;
  const std::size_t total = source.Count(
      {}, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max());
  const std::size_t step = std::max<std::size_t>(1, total / 200);
  std::size_t done = 0;
  source.Read(
      {},
      std::numeric_limits<std::int64_t>::min(),
      std::numeric_limits<std::int64_t>::max(),
      [&](const bag::StoredMessage& m) {
        if (progress && ++done % step == 0)
          progress(std::min(1.0, static_cast<double>(done) / total));
        const bool is_lidar = m.topic == lidar;
        if (out_topic[m.topic] != SIZE_MAX) {
          if (convert[m.topic]) {
            convert[m.topic]->Convert(m.data, m.size, &converted);
            sink->Write(
                out_topic[m.topic], m.log_ns, m.publish_ns, converted.data(), converted.size());
          } else {
            sink->Write(out_topic[m.topic], m.log_ns, m.publish_ns, m.data, m.size);
          }
          if (!is_lidar) ++report.copied;
        }
        if (!is_lidar) return true;
        frame.receive_s = bag::NsToSeconds(m.log_ns);
        try {
          if (streams.lidar_type == LidarMessageType::kLivoxCustom) {
            bag::DecodeLivoxCustom(
                m.data, m.size, topics[lidar].encoding, rig.lidar, &state, &frame);
          } else {
            bag::DecodePointCloud2(
                m.data, m.size, topics[lidar].encoding, rig.lidar, &state, &frame);
          }
        } catch (const Error& e) {
          throw Error(e.code(), "bag " + input + ": " + e.what());
        }
        // range limits, then eq. 1 with the motor angle interpolated per point
        if (!bag::AssembleFrame(frame,
                                motor,
                                rig,
                                options,
                                static_cast<std::uint32_t>(report.frames),
                                &cloud,
                                &report,
                                &scratch)) {
          return true;
        }
        const std::vector<std::uint8_t> bytes = bag::Encode(cloud, encoding);
        sink->Write(cloud_topic, m.log_ns, m.log_ns, bytes.data(), bytes.size());
        ++report.frames;
        report.points += cloud.width;
        return true;
      });
  sink->Finish();
  report.format = where.format;
  if (progress) progress(1.0);
  return report;
}

// ---------------------------------------------------------------------------------------------
// Simulated recordings.
// ---------------------------------------------------------------------------------------------

namespace {

/// The serialised LiDAR message of points [begin, end) of `scan`, stamped at its first point.
std::vector<std::uint8_t> LidarMessage(const SimulatedBagOptions& o,
                                       bag::MessageEncoding encoding,
                                       const Scan& scan,
                                       std::size_t begin,
                                       std::size_t end,
                                       std::uint32_t seq) {
  const double t0 = scan.times[begin];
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
    return bag::EncodeLivoxCustom(seq, timebase_ns, "livox_frame", pts, encoding);
  }
  // PointCloud2 as livox_ros_driver2 (xfer_format 0) writes it: x y z intensity, tag, line,
  // timestamp (float64 absolute ns), packed in 26 bytes.
  constexpr std::uint32_t kStep = 26;
  using PF = bag::PointField;
  bag::PointCloud2 c = bag::EmptyCloud(seq,
                                       t0,
                                       "livox_frame",
                                       end - begin,
                                       {bag::CloudField("x", 0, PF::kFloat32),
                                        bag::CloudField("y", 4, PF::kFloat32),
                                        bag::CloudField("z", 8, PF::kFloat32),
                                        bag::CloudField("intensity", 12, PF::kFloat32),
                                        bag::CloudField("tag", 16, PF::kUint8),
                                        bag::CloudField("line", 17, PF::kUint8),
                                        bag::CloudField("timestamp", 18, PF::kFloat64)},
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
  return bag::Encode(c, encoding);
}

/// The serialised motor message of encoder sample `k`.
std::vector<std::uint8_t> MotorMessageBytes(const SimulatedBagOptions& o,
                                            bag::MessageEncoding encoding,
                                            const EncoderSamples& encoder,
                                            const Rig& rig,
                                            std::int64_t cpr,
                                            std::size_t k) {
  const double rad = rig.motor.ToRadians(encoder.angles[k]);
  const double t = encoder.times[k];
  const auto seq = static_cast<std::uint32_t>(k);
  switch (o.motor) {
    case MotorMessageType::kString:
      return bag::EncodeString(Format("Position:%.9f,Speed:0", RadToDeg(rad)), encoding);
    case MotorMessageType::kJointState:
      return bag::EncodeJointState(seq, t, "", {"motor_joint"}, {rad}, encoding);
    case MotorMessageType::kFloat64:
      return bag::EncodeFloat64(rad, encoding);
    case MotorMessageType::kFloat32:
      return bag::EncodeFloat32(static_cast<float>(std::remainder(rad, kTwoPi)), encoding);
    case MotorMessageType::kStampedInt: {
      const double turns = rad / kTwoPi;
      const auto counts = static_cast<std::int64_t>(std::llround(turns * static_cast<double>(cpr)));
      const std::int64_t wrapped = ((counts % cpr) + cpr) % cpr;
      return bag::EncodeStampedInt32(seq, t, "", static_cast<std::int32_t>(wrapped), encoding);
    }
  }
  throw Error(ErrorCode::kInvalidConfig, "simulated bag: unknown motor message type");
}

const bag::MessageTypeInfo& MotorTypeInfo(MotorMessageType m) {
  switch (m) {
    case MotorMessageType::kString:
      return bag::kStringType;
    case MotorMessageType::kJointState:
      return bag::kJointStateType;
    case MotorMessageType::kFloat64:
      return bag::kFloat64Type;
    case MotorMessageType::kFloat32:
      return bag::kFloat32Type;
    case MotorMessageType::kStampedInt:
      break;
  }
  return bag::kStampedInt32Type;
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
  const bag::BagOutput where = bag::ChooseBagOutput(path, o.format, bag::StorageFormat::kMcap);
  const bag::MessageEncoding encoding = EncodingOf(where.format);
  const bool livox_v1 =
      o.lidar == LidarMessageType::kLivoxCustom && o.lidar_datatype == "livox_ros_driver/CustomMsg";
  if (livox_v1 && encoding == bag::MessageEncoding::kCdr) {
    throw Error(ErrorCode::kInvalidConfig,
                "simulated bag: livox_ros_driver (v1) has no ROS 2 version; write "
                "livox_ros_driver2/msg/CustomMsg (--bag-lidar livox) or a ROS 1 bag");
  }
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

  bag::SinkOptions sink_options;
  sink_options.compression = o.compression;
  sink_options.rosbag2_directory = where.rosbag2_directory;
  const std::unique_ptr<bag::MessageSink> sink =
      bag::OpenMessageSink(path, where.format, sink_options);
  bag::StoredTopic lidar_topic = TopicOf(
      o.lidar_topic,
      o.lidar == LidarMessageType::kLivoxCustom ? bag::kLivoxCustomMsgType : bag::kPointCloud2Type,
      encoding);
  if (livox_v1) lidar_topic.type = o.lidar_datatype;  // the same bytes and MD5 as driver2's
  const std::size_t lidar_id = sink->AddTopic(lidar_topic);
  const std::size_t motor_id =
      sink->AddTopic(TopicOf(o.motor_topic, MotorTypeInfo(o.motor), encoding));
  // Motor: one message per encoder sample, received at its stamp; LiDAR: frames of frame_s, in
  // point order, received at their last point. Written in receive-time order.
  std::size_t k = 0, begin = 0;
  std::uint32_t seq = 0;
  const double t_start = scan.times.front();
  while (k < encoder.size() || begin < scan.size()) {
    std::size_t end = begin;
    if (begin < scan.size()) {
      const double frame_end = t_start + (seq + 1) * o.frame_s;
      end = begin + 1;
      while (end < scan.size() && scan.times[end] < frame_end) ++end;
    }
    const bool lidar_next =
        begin < scan.size() && (k >= encoder.size() || scan.times[end - 1] < encoder.times[k]);
    if (lidar_next) {
      const std::vector<std::uint8_t> bytes = LidarMessage(o, encoding, scan, begin, end, seq++);
      const std::int64_t t = bag::SecondsToNs(scan.times[end - 1]);
      sink->Write(lidar_id, t, t, bytes.data(), bytes.size());
      begin = end;
    } else {
      const std::vector<std::uint8_t> bytes = MotorMessageBytes(o, encoding, encoder, rig, cpr, k);
      const std::int64_t t = bag::SecondsToNs(encoder.times[k]);
      sink->Write(motor_id, t, t, bytes.data(), bytes.size());
      ++k;
    }
  }
  sink->Finish();
  return out;
}

}  // namespace limo
