// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The assemble role of the ROS 2 node: each LiDAR frame, once the encoder covers its points, in
// the base frame (p_B = Rz(theta(t)) T_motor_lidar p_L, theta interpolated per point) as the
// PointCloud2 `limo assemble --out-bag` writes (bag::LiveAssembler, bag::AssembleFrame) on
// limo/points; the calibration is the rig's at start and each result on limo/calibration
// afterwards. base -> motor from the encoder on /tf, motor -> lidar of the calibration in use on
// /tf_static. The same steps as the ROS 1 limo_assemble_node.

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/io/rig_yaml.hpp"
#include "node_roles.hpp"
#include "std_msgs.h"

namespace limo::ros2::detail {
namespace {

constexpr std::size_t kLatencyKept = 2000;

void Keep(std::vector<double>* v, double ms) {
  if (v->size() >= kLatencyKept) v->erase(v->begin());
  v->push_back(ms);
}

/// "median m ms, p99 p ms, max x ms" of the kept per-frame times.
std::string Latency(std::vector<double> v, double max_ms) {
  if (v.empty()) return "n/a";
  std::sort(v.begin(), v.end());
  return Format("median %.2f ms, p99 %.2f ms, max %.2f ms",
                v[v.size() / 2],
                v[std::min(v.size() - 1, v.size() * 99 / 100)],
                max_ms);
}

/// /tf keeps many transforms (tf2_ros's dynamic broadcaster: reliable, volatile, depth 100).
QosProfile TfQos() {
  QosProfile q = DefaultQos();
  q.depth = 100;
  return q;
}

}  // namespace

AssembleRole::AssembleRole(NodeContext& context,
                           const AssembleRoleSettings& settings,
                           const Rig& rig,
                           const std::string& result_topic,
                           const std::string& lidar_topic,
                           const std::string& motor_topic)
    : context_(context),
      settings_(settings),
      assembler_(settings.assembler, rig, StampSource::kReceive),
      result_topic_(result_topic) {
  QosProfile cloud_qos = settings_.output_qos;
  cloud_qos.durability = QosProfile::Durability::kVolatile;
  cloud_writer_ = context_.Writer(
      DescriptorOf("sensor_msgs/msg/PointCloud2"), settings_.assembler.cloud.topic, cloud_qos);
  tf_writer_ = context_.Writer(DescriptorOf("tf2_msgs/msg/TFMessage"), "/tf", TfQos());
  if (settings_.publish_lidar_tf) {
    static_tf_writer_ =
        context_.Writer(DescriptorOf("tf2_msgs/msg/TFMessage"), "/tf_static", LatchedQos());
    PublishLidarTf();
  }
  if (settings_.follow_calibration) {
    calibration_reader_ =
        context_.Reader(DescriptorOf("std_msgs/msg/String"), result_topic_, LatchedQos());
  }
  Log(NodeLogLevel::kInfo,
      Format("listening on LiDAR %s and motor %s; publishing %s (frame %s)%s",
             lidar_topic.c_str(),
             motor_topic.c_str(),
             FullyQualifiedName(settings_.assembler.cloud.topic, context_.settings.node_namespace)
                 .c_str(),
             settings_.assembler.cloud.frame_id.c_str(),
             settings_.follow_calibration
                 ? (", following " +
                    FullyQualifiedName(result_topic_, context_.settings.node_namespace))
                       .c_str()
                 : ""));
}

void AssembleRole::Log(NodeLogLevel level, const std::string& line) const {
  context_.Log(level, "assemble", line);
}

void AssembleRole::OnLidar(LidarFrame&& frame, double received_s, double decode_s) {
  input_points_ += frame.scan.size();
  assembler_.AddLidar(std::move(frame), received_s, decode_s);
  Tick(SteadyNow());
}

void AssembleRole::OnMotor(const MotorMessage& message, StampSource stamp) {
  assembler_.SetMotorStamp(stamp);
  assembler_.AddMotor(message);
  // base -> motor: Rz(theta) at LiDAR time (stamp - time offset: points look theta up at
  // t + time_offset_s).
  const MotorModel& m = assembler_.rig().motor;
  const double t =
      (stamp == StampSource::kHeader ? message.header_s : message.receive_s) - m.time_offset_s;
  const double period = settings_.tf_rate_hz > 0.0 ? 1.0 / settings_.tf_rate_hz : 0.0;
  if (!(t - last_tf_s_ >= period) || !(t > 0.0)) return;
  last_tf_s_ = t;
  StampedTransform tf;
  tf.stamp_s = t;
  tf.parent = settings_.assembler.cloud.frame_id;
  tf.child = context_.settings.motor_frame;
  tf.transform.linear() = RotZ(m.sign * m.ToRadians(message.raw) + m.offset_rad);
  try {
    WriteTransforms(tf_writer_, {tf});
  } catch (const Error& e) {
    Log(NodeLogLevel::kError, e.what());
  }
}

void AssembleRole::OnCalibration() {
  if (!calibration_reader_) return;
  std::string latest;
  for (;;) {
    void* samples[4] = {};
    dds_sample_info_t info[4];
    const dds_return_t n = dds_take(calibration_reader_, samples, info, 4, 4);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      const auto* s = static_cast<const std_msgs_msg_dds__String_*>(samples[i]);
      if (info[i].valid_data && s->data) latest = s->data;
    }
    dds_return_loan(calibration_reader_, samples, n);
  }
  if (latest.empty()) return;
  const std::string topic = FullyQualifiedName(result_topic_, context_.settings.node_namespace);
  try {
    const Rig rig = ParseRig(latest, topic);
    assembler_.SetRig(rig);
    ++calibrations_;
    const Extrinsic& e = rig.extrinsic;
    Log(NodeLogLevel::kInfo,
        Format("using the calibration from %s: roll %.4f pitch %.4f yaw %.4f deg, x %.5f y %.5f "
               "z %.5f m, time offset %.5f s",
               topic.c_str(),
               RadToDeg(e.roll_rad),
               RadToDeg(e.pitch_rad),
               RadToDeg(e.yaw_rad),
               e.translation.x(),
               e.translation.y(),
               e.translation.z(),
               rig.motor.time_offset_s));
    if (settings_.publish_lidar_tf) PublishLidarTf();
  } catch (const std::exception& e) {
    Log(NodeLogLevel::kError,
        "ignored an unreadable calibration on " + topic + ": " + std::string(e.what()));
  }
}

void AssembleRole::PublishLidarTf() {
  try {
    WriteTransforms(static_tf_writer_,
                    {LidarTransform(context_.settings, assembler_.rig(), SystemNow())});
  } catch (const Error& e) {
    Log(NodeLogLevel::kError, e.what());
  }
}

void AssembleRole::Tick(double now_s) {
  assembler_.Flush(
      now_s,
      [&](bag::LiveAssembler::Output& out) {
        const double before_publish = SteadyNow();
        try {
          WritePointCloud2(cloud_writer_, out.cloud);
        } catch (const Error& e) {
          Log(NodeLogLevel::kError, e.what());
          return;
        }
        const double done = SteadyNow();
        // processing: decode + assemble + publish; total: from the sample's take
        const double processing = 1e3 * (out.decode_s + out.assemble_s + done - before_publish);
        const double total = 1e3 * (done - out.received_s);
        Keep(&processing_ms_, processing);
        Keep(&total_ms_, total);
        max_processing_ms_ = std::max(max_processing_ms_, processing);
        max_total_ms_ = std::max(max_total_ms_, total);
      },
      [&](const std::string& warning) { Log(NodeLogLevel::kWarn, warning); });
  if (settings_.stats_period_s > 0.0 && now_s >= next_stats_s_) {
    if (next_stats_s_ > 0.0) {
      const std::string line = Summary();
      if (!line.empty()) Log(NodeLogLevel::kInfo, line);
    }
    next_stats_s_ = now_s + settings_.stats_period_s;
  }
}

std::string AssembleRole::Summary() const {
  const bag::LiveAssembler::Stats& s = assembler_.stats();
  return Format(
      "assembled %zu frames, %zu points (%.0f per frame); per frame: processing (decode, "
      "assemble, publish) %s; take to publish %s; dropped frames: %zu waiting for the encoder, "
      "%zu too old, %zu empty; points without a motor angle %zu; %zu calibration update(s)",
      s.frames,
      s.points,
      s.frames ? static_cast<double>(input_points_) / static_cast<double>(s.frames) : 0.0,
      Latency(processing_ms_, max_processing_ms_).c_str(),
      Latency(total_ms_, max_total_ms_).c_str(),
      s.dropped_waiting,
      s.dropped_old,
      s.dropped_empty,
      s.points_dropped.dropped_no_motor,
      calibrations_);
}

}  // namespace limo::ros2::detail
