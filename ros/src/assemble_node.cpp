// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// limo_assemble_node: the live panoramic cloud. Each LiDAR frame is held until the encoder covers
// its points, then assembled into the base frame (p_B = Rz(theta(t)) T_motor_lidar p_L, theta
// interpolated per point) and published as the PointCloud2 `limo assemble --out-bag` writes
// (bag::LiveAssembler, bag::AssembleFrame; ToRosMessage). The calibration is the rig file's at
// start and each result limo_calibrate_node publishes on limo/calibration afterwards. Publishes
// base -> motor from the encoder on /tf, and motor -> lidar of the calibration in use on
// /tf_static. Logs the per-frame latency.
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <tf2_ros/transform_broadcaster.h>
#include <topic_tools/shape_shifter.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <string>
#include <vector>

#include "limo/bag/live.hpp"
#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/io/result_summary.hpp"
#include "limo/io/rig_yaml.hpp"
#include "ros_streams.hpp"

namespace limo::ros_nodes {
namespace {

using bag::LiveAssembler;

using ShapeShifterEvent = ros::MessageEvent<topic_tools::ShapeShifter const>;

/// The node's own settings (parameter = field; the cloud's are AssembleBagOptions').
struct AssembleNodeSettings {
  std::string motor_frame = kDefaultMotorFrame;
  std::string lidar_frame = kDefaultLidarFrame;
  double tf_rate_hz = 100.0;       ///< [Hz] base -> motor at most this often (0: every sample)
  bool publish_lidar_tf = true;    ///< also motor -> lidar of the calibration in use (static)
  bool follow_calibration = true;  ///< take up the results published on limo/calibration
  double stats_period_s = 10.0;    ///< [s] how often the latency is logged
};

double WallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

geometry_msgs::TransformStamped Transform(const std::string& parent,
                                          const std::string& child,
                                          const ros::Time& stamp,
                                          const Eigen::Matrix3d& R,
                                          const Eigen::Vector3d& t) {
  const Eigen::Quaterniond q(R);
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = stamp;
  tf.header.frame_id = parent;
  tf.child_frame_id = child;
  tf.transform.translation.x = t.x();
  tf.transform.translation.y = t.y();
  tf.transform.translation.z = t.z();
  tf.transform.rotation.x = q.x();
  tf.transform.rotation.y = q.y();
  tf.transform.rotation.z = q.z();
  tf.transform.rotation.w = q.w();
  return tf;
}

/// Per-frame times [ms] over the last frames: median, 99th percentile and maximum.
class LatencyLog {
 public:
  void Add(double ms) {
    last_.push_back(ms);
    if (last_.size() > kKept) last_.pop_front();
    max_ = std::max(max_, ms);
  }
  std::string Line() const {
    if (last_.empty()) return "n/a";
    std::vector<double> v(last_.begin(), last_.end());
    std::sort(v.begin(), v.end());
    return Format("median %.2f ms, p99 %.2f ms, max %.2f ms",
                  v[v.size() / 2],
                  v[std::min(v.size() - 1, v.size() * 99 / 100)],
                  max_);
  }

 private:
  static constexpr std::size_t kKept = 2000;
  std::deque<double> last_;
  double max_ = 0.0;
};

class AssembleNode {
 public:
  AssembleNode(ros::NodeHandle& nh, ros::NodeHandle& pnh);
  /// What was assembled and how fast, in a line (empty before the first frame).
  std::string Stats() const;

 private:
  void OnLidar(const ShapeShifterEvent& event);
  void OnMotor(const ShapeShifterEvent& event);
  void OnCalibration(const std_msgs::String::ConstPtr& message);
  void OnTimer(const ros::WallTimerEvent& event);
  /// Assembles and publishes every frame the encoder now covers.
  void Flush();
  void PublishLidarTf(const ros::Time& stamp);

  Rig rig_;
  AssembleNodeSettings settings_;
  LiveAssembler::Settings assembler_settings_;
  std::string lidar_topic_, motor_topic_;
  LidarDecoder lidar_decoder_;
  MotorDecoder motor_decoder_;
  LiveAssembler assembler_;
  bool motor_type_logged_ = false;
  double last_tf_s_ = -1e300;
  std::size_t calibrations_ = 0;
  LatencyLog processing_, total_;
  std::size_t input_points_ = 0;
  // ROS
  ros::Subscriber lidar_sub_, motor_sub_, calibration_sub_;
  ros::Publisher cloud_pub_;
  ros::WallTimer timer_;
  tf2_ros::TransformBroadcaster tf_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
};

LiveAssembler::Settings AssemblerSettings(const ros::NodeHandle& pnh) {
  LiveAssembler::Settings s;
  s.cloud.topic = pnh.param<std::string>("topic", s.cloud.topic);
  s.cloud.frame_id = pnh.param<std::string>("base_frame", s.cloud.frame_id);
  s.cloud.max_encoder_gap_s = pnh.param<double>("max_encoder_gap_s", s.cloud.max_encoder_gap_s);
  s.cloud.min_range_m = pnh.param<double>("min_range_m", s.cloud.min_range_m);
  s.cloud.max_range_m = pnh.param<double>("max_range_m", s.cloud.max_range_m);
  s.max_wait_s = pnh.param<double>("max_wait_s", s.max_wait_s);
  s.motor_history_s = pnh.param<double>("motor_history_s", s.motor_history_s);
  return s;
}

AssembleNode::AssembleNode(ros::NodeHandle& nh, ros::NodeHandle& pnh)
    : rig_(ReadRig(RequiredParam(pnh, "rig"))),
      assembler_settings_(AssemblerSettings(pnh)),
      lidar_decoder_(rig_.lidar),
      motor_decoder_(rig_.motor_stream),
      assembler_(assembler_settings_, rig_, StampSource::kReceive) {
  settings_.motor_frame = pnh.param<std::string>("motor_frame", settings_.motor_frame);
  settings_.lidar_frame = pnh.param<std::string>("lidar_frame", settings_.lidar_frame);
  settings_.tf_rate_hz = pnh.param<double>("tf_rate_hz", settings_.tf_rate_hz);
  settings_.publish_lidar_tf = pnh.param<bool>("publish_lidar_tf", settings_.publish_lidar_tf);
  settings_.follow_calibration =
      pnh.param<bool>("follow_calibration", settings_.follow_calibration);
  settings_.stats_period_s = pnh.param<double>("stats_period_s", settings_.stats_period_s);
  lidar_topic_ = TopicParam(pnh, "lidar_topic", rig_.lidar.topic, kDefaultLidarTopic);
  motor_topic_ = TopicParam(pnh, "motor_topic", rig_.motor_stream.topic, kDefaultMotorTopic);
  // Any message type, decoded at run time; no Nagle delay (latency, and receive-time stamps).
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  lidar_sub_ = nh.subscribe(lidar_topic_, 50, &AssembleNode::OnLidar, this, hints);
  motor_sub_ = nh.subscribe(motor_topic_, 5000, &AssembleNode::OnMotor, this, hints);
  if (settings_.follow_calibration)
    calibration_sub_ = nh.subscribe(kResultTopic, 1, &AssembleNode::OnCalibration, this);
  cloud_pub_ = nh.advertise<sensor_msgs::PointCloud2>(assembler_settings_.cloud.topic, 20);
  if (settings_.stats_period_s > 0.0) {
    timer_ = nh.createWallTimer(
        ros::WallDuration(settings_.stats_period_s), &AssembleNode::OnTimer, this);
  }
  if (settings_.publish_lidar_tf) PublishLidarTf(ros::Time::now());
  ROS_INFO("limo_assemble_node: LiDAR %s + motor %s -> %s (frame %s)%s",
           lidar_topic_.c_str(),
           motor_topic_.c_str(),
           cloud_pub_.getTopic().c_str(),
           assembler_settings_.cloud.frame_id.c_str(),
           settings_.follow_calibration ? ", following limo/calibration" : "");
}

void AssembleNode::OnLidar(const ShapeShifterEvent& event) {
  const double received = WallNow();
  LidarFrame frame;
  std::string error;
  if (!lidar_decoder_.Decode(
          *event.getConstMessage(), event.getReceiptTime().toSec(), &frame, &error)) {
    ROS_ERROR_THROTTLE(5.0, "limo: %s: %s", lidar_topic_.c_str(), error.c_str());
    return;
  }
  input_points_ += frame.scan.size();
  assembler_.AddLidar(std::move(frame), received, WallNow() - received);
  Flush();
}

void AssembleNode::OnMotor(const ShapeShifterEvent& event) {
  MotorMessage message;
  std::string error;
  if (!motor_decoder_.Decode(
          *event.getConstMessage(), event.getReceiptTime().toSec(), &message, &error)) {
    ROS_ERROR_THROTTLE(5.0, "limo: %s: %s", motor_topic_.c_str(), error.c_str());
    return;
  }
  const StampSource stamp = *motor_decoder_.stamp();
  if (!motor_type_logged_) {
    motor_type_logged_ = true;
    ROS_INFO("limo: motor %s is %s, %s stamps",
             motor_topic_.c_str(),
             ToString(*motor_decoder_.type()),
             ToString(stamp));
  }
  assembler_.SetMotorStamp(stamp);
  assembler_.AddMotor(message);
  // base -> motor: Rz(theta) at LiDAR time (stamp - time offset: points look theta up at
  // t + time_offset_s).
  const MotorModel& m = assembler_.rig().motor;
  const double t =
      (stamp == StampSource::kHeader ? message.header_s : message.receive_s) - m.time_offset_s;
  const double period = settings_.tf_rate_hz > 0.0 ? 1.0 / settings_.tf_rate_hz : 0.0;
  if (t - last_tf_s_ >= period && t > 0.0) {
    last_tf_s_ = t;
    const double theta = m.sign * m.ToRadians(message.raw) + m.offset_rad;
    tf_.sendTransform(Transform(assembler_settings_.cloud.frame_id,
                                settings_.motor_frame,
                                ros::Time(t),
                                RotZ(theta),
                                Eigen::Vector3d::Zero()));
  }
  Flush();
}

void AssembleNode::Flush() {
  assembler_.Flush(
      WallNow(),
      [&](LiveAssembler::Output& out) {
        const double before_publish = WallNow();
        sensor_msgs::PointCloud2 message;
        ToRosMessage(std::move(out.cloud), &message);
        cloud_pub_.publish(message);
        const double done = WallNow();
        // processing: decode + assemble + encode + publish; total: from the callback's start
        processing_.Add(1e3 * (out.decode_s + out.assemble_s + done - before_publish));
        total_.Add(1e3 * (done - out.received_s));
      },
      [&](const std::string& warning) { ROS_WARN_THROTTLE(5.0, "limo: %s", warning.c_str()); });
}

void AssembleNode::OnCalibration(const std_msgs::String::ConstPtr& message) {
  try {
    const Rig rig = ParseRig(message->data, kResultTopic);
    assembler_.SetRig(rig);
    ++calibrations_;
    ROS_INFO("limo: using the calibration from %s: %s",
             calibration_sub_.getTopic().c_str(),
             RigSummaryLine(rig).c_str());
    if (settings_.publish_lidar_tf) PublishLidarTf(ros::Time::now());
  } catch (const std::exception& e) {
    ROS_ERROR("limo: ignored an unreadable calibration on %s: %s",
              calibration_sub_.getTopic().c_str(),
              e.what());
  }
}

void AssembleNode::PublishLidarTf(const ros::Time& stamp) {
  const Extrinsic& e = assembler_.rig().extrinsic;
  static_tf_.sendTransform(
      Transform(settings_.motor_frame, settings_.lidar_frame, stamp, e.Rotation(), e.translation));
}

void AssembleNode::OnTimer(const ros::WallTimerEvent& /*event*/) {
  const std::string line = Stats();
  if (!line.empty()) ROS_INFO("limo: %s", line.c_str());
}

std::string AssembleNode::Stats() const {
  const LiveAssembler::Stats& s = assembler_.stats();
  if (s.frames == 0 && assembler_.queued() == 0) return "";
  return Format(
      "assembled %zu frames, %zu points (%.0f per frame); per frame: processing (decode, "
      "assemble, publish) %s; receipt to publish %s; dropped frames: %zu waiting for the "
      "encoder, %zu too old, %zu empty; points without a motor angle %zu; %zu calibration "
      "update(s)",
      s.frames,
      s.points,
      s.frames ? static_cast<double>(input_points_) / static_cast<double>(s.frames) : 0.0,
      processing_.Line().c_str(),
      total_.Line().c_str(),
      s.dropped_waiting,
      s.dropped_old,
      s.dropped_empty,
      s.points_dropped.dropped_no_motor,
      calibrations_);
}

}  // namespace
}  // namespace limo::ros_nodes

int main(int argc, char** argv) {
  // Line-buffered stdout: roslaunch's output="screen" (a pipe) shows each log line at once.
  std::setvbuf(stdout, nullptr, _IOLBF, BUFSIZ);
  ros::init(argc, argv, "limo_assemble_node");
  ros::NodeHandle nh, pnh("~");
  try {
    limo::ros_nodes::AssembleNode node(nh, pnh);
    ros::spin();
    // The summary at shutdown: rosconsole is shut down with roscpp, so straight to stdout.
    const std::string line = node.Stats();
    if (!line.empty()) std::printf("limo_assemble_node: final: %s\n", line.c_str());
  } catch (const std::exception& e) {
    ROS_FATAL("limo_assemble_node: %s", e.what());
    return 1;
  }
  return 0;
}
