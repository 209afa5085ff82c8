// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// limo_calibrate_node: calibrates T_motor_lidar on the robot. It gathers the LiDAR and motor
// streams until there are enough points and motor rotation (bag::CalibrationWindow), calibrates in
// a worker thread (limo::Calibrate, as `limo calibrate`), writes the result YAML, and publishes the
// static transform motor -> lidar on /tf_static, the result YAML (latched) and a status. The
// service limo/calibrate runs it again on fresh data. A thin layer: decoding, calibration and
// the result file are the library's.
#include <diagnostic_msgs/DiagnosticArray.h>
#include <geometry_msgs/TransformStamped.h>
#include <ros/ros.h>
#include <std_msgs/String.h>
#include <std_srvs/Trigger.h>
#include <tf2_ros/static_transform_broadcaster.h>
#include <topic_tools/shape_shifter.h>

#include <Eigen/Geometry>
#include <chrono>
#include <filesystem>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "limo/bag/live.hpp"
#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/files.hpp"
#include "limo/io/result_summary.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "ros_streams.hpp"

namespace limo::ros_nodes {
namespace {

using bag::CalibrationWindow;

using ShapeShifterEvent = ros::MessageEvent<topic_tools::ShapeShifter const>;

/// The node's own settings (parameter = field; the calibration's are CalibrationConfig's).
struct CalibrateNodeSettings {
  std::string output = "limo_result.yaml";  ///< result YAML (relative: to the working directory)
  bool auto_start = true;          ///< calibrate once at start-up (else only on the service)
  double encoder_timeout_s = 2.0;  ///< [s] wall time to wait for the encoder after the points
  std::string motor_frame = kDefaultMotorFrame;
  std::string lidar_frame = kDefaultLidarFrame;
};

double WallNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string Fixed(double v, int decimals) { return Format("%.*f", decimals, v); }

diagnostic_msgs::KeyValue Kv(const std::string& key, const std::string& value) {
  diagnostic_msgs::KeyValue kv;
  kv.key = key;
  kv.value = value;
  return kv;
}

class CalibrateNode {
 public:
  CalibrateNode(ros::NodeHandle& nh, ros::NodeHandle& pnh);
  ~CalibrateNode();
  CalibrateNode(const CalibrateNode&) = delete;
  CalibrateNode& operator=(const CalibrateNode&) = delete;

 private:
  enum class State { kIdle, kGathering, kWaitingEncoder, kCalibrating };

  void OnLidar(const ShapeShifterEvent& event);
  void OnMotor(const ShapeShifterEvent& event);
  bool OnTrigger(std_srvs::Trigger::Request& request, std_srvs::Trigger::Response& response);
  void OnTimer(const ros::WallTimerEvent& event);
  /// Hands the gathered input to the worker once it is complete (or the encoder wait is over).
  void MaybeCalibrate();
  /// The worker: calibrates, then writes and publishes the result.
  void Run(Scan scan, EncoderSamples encoder, int run);
  void PublishResult(const CalibrationResult& result, const std::string& yaml);
  void PublishStatus();
  /// Copies what the status reports of the streams (the worker must not touch them).
  void UpdateSnapshot();

  /// What the status reports of the streams, copied under the mutex.
  struct Snapshot {
    CalibrationWindow::Progress progress;
    std::size_t lidar_messages = 0, motor_messages = 0;
  };
  std::string ProgressLine(const Snapshot& s) const;

  // Parameters
  Rig rig_;
  CalibrationConfig config_;
  CalibrateNodeSettings settings_;
  std::string lidar_topic_, motor_topic_;
  double min_rotation_deg_ = 0.0;
  // Streams (callbacks only: the spinner thread)
  LidarDecoder lidar_decoder_;
  MotorDecoder motor_decoder_;
  CalibrationWindow window_;
  double lidar_done_wall_s_ = 0.0;
  std::size_t lidar_messages_ = 0, motor_messages_ = 0;
  bool motor_type_logged_ = false;
  // Shared with the worker
  mutable std::mutex mutex_;
  State state_ = State::kIdle;
  Snapshot snapshot_;
  int runs_ = 0;
  std::string last_error_;
  std::unique_ptr<CalibrationResult> last_result_;
  std::thread worker_;
  // ROS
  ros::Subscriber lidar_sub_, motor_sub_;
  ros::Publisher result_pub_, status_pub_;
  ros::ServiceServer service_;
  ros::WallTimer timer_;
  tf2_ros::StaticTransformBroadcaster static_tf_;
};

CalibrateNode::CalibrateNode(ros::NodeHandle& nh, ros::NodeHandle& pnh)
    : rig_(ReadRig(RequiredParam(pnh, "rig"))),
      lidar_decoder_(rig_.lidar),
      motor_decoder_(rig_.motor_stream),
      window_({}, rig_.motor, StampSource::kReceive) {
  // The calibration's parameters: the same structs and YAML as `limo calibrate --config`.
  const std::string method = pnh.param<std::string>("method", CalibrationConfig{}.method);
  if (method != "limo" && method != "vanilla")
    throw Error(ErrorCode::kInvalidConfig, "~method must be limo or vanilla, got " + method);
  config_ = method == "vanilla" ? MakeVanillaConfig() : CalibrationConfig{};
  const std::string config_path = pnh.param<std::string>("config", "");
  if (!config_path.empty()) config_ = LoadConfig(config_path, config_);
  const int max_points = pnh.param<int>("max_points", static_cast<int>(config_.input.max_points));
  if (max_points < 0)
    throw Error(ErrorCode::kInvalidConfig, "~max_points must be >= 0 (0: no point count)");
  config_.input.max_points = static_cast<std::size_t>(max_points);
  config_.solver.threads = pnh.param<int>("threads", config_.solver.threads);
  Validate(config_);
  // The node's own settings, defaults from their structs.
  CalibrationWindow::Settings window;
  window.max_points = config_.input.max_points;
  window.min_rotation_deg = pnh.param<double>("min_rotation_deg", window.min_rotation_deg);
  window.encoder_margin_s = pnh.param<double>("encoder_margin_s", window.encoder_margin_s);
  window_ = CalibrationWindow(window, rig_.motor, StampSource::kReceive);
  min_rotation_deg_ = window.min_rotation_deg;
  settings_.output = pnh.param<std::string>("output", settings_.output);
  settings_.auto_start = pnh.param<bool>("auto_start", settings_.auto_start);
  settings_.encoder_timeout_s = pnh.param<double>("encoder_timeout_s", settings_.encoder_timeout_s);
  settings_.motor_frame = pnh.param<std::string>("motor_frame", settings_.motor_frame);
  settings_.lidar_frame = pnh.param<std::string>("lidar_frame", settings_.lidar_frame);
  lidar_topic_ = TopicParam(pnh, "lidar_topic", rig_.lidar.topic, kDefaultLidarTopic);
  motor_topic_ = TopicParam(pnh, "motor_topic", rig_.motor_stream.topic, kDefaultMotorTopic);
  // Topics: any message type (decoded by type at run time), no Nagle delay on the small motor
  // messages (their receive time can be their stamp).
  const ros::TransportHints hints = ros::TransportHints().tcpNoDelay();
  lidar_sub_ = nh.subscribe(lidar_topic_, 200, &CalibrateNode::OnLidar, this, hints);
  motor_sub_ = nh.subscribe(motor_topic_, 5000, &CalibrateNode::OnMotor, this, hints);
  result_pub_ = nh.advertise<std_msgs::String>(kResultTopic, 1, /*latch=*/true);
  status_pub_ = nh.advertise<diagnostic_msgs::DiagnosticArray>(kStatusTopic, 10);
  service_ = nh.advertiseService(kCalibrateService, &CalibrateNode::OnTrigger, this);
  timer_ = nh.createWallTimer(ros::WallDuration(1.0), &CalibrateNode::OnTimer, this);
  if (settings_.auto_start) {
    window_.Start();
    state_ = State::kGathering;
  }
  ROS_INFO(
      "limo_calibrate_node: LiDAR %s, motor %s; calibrating from %zu points and %.0f deg of "
      "motor rotation%s; result to %s",
      lidar_topic_.c_str(),
      motor_topic_.c_str(),
      window.max_points,
      window.min_rotation_deg,
      settings_.auto_start ? "" : " when limo/calibrate is called",
      std::filesystem::absolute(settings_.output).c_str());
}

CalibrateNode::~CalibrateNode() {
  if (worker_.joinable()) worker_.join();
}

void CalibrateNode::OnLidar(const ShapeShifterEvent& event) {
  ++lidar_messages_;
  if (!window_.active() || window_.progress().lidar_done) return;
  LidarFrame frame;
  std::string error;
  if (!lidar_decoder_.Decode(
          *event.getConstMessage(), event.getReceiptTime().toSec(), &frame, &error)) {
    ROS_ERROR_THROTTLE(5.0, "limo: %s: %s", lidar_topic_.c_str(), error.c_str());
    return;
  }
  window_.AddLidar(frame);
  UpdateSnapshot();
  MaybeCalibrate();
}

void CalibrateNode::OnMotor(const ShapeShifterEvent& event) {
  ++motor_messages_;
  MotorMessage message;
  std::string error;
  if (!motor_decoder_.Decode(
          *event.getConstMessage(), event.getReceiptTime().toSec(), &message, &error)) {
    ROS_ERROR_THROTTLE(5.0, "limo: %s: %s", motor_topic_.c_str(), error.c_str());
    return;
  }
  if (!motor_type_logged_) {
    motor_type_logged_ = true;
    ROS_INFO("limo: motor %s is %s, %s stamps",
             motor_topic_.c_str(),
             ToString(*motor_decoder_.type()),
             ToString(*motor_decoder_.stamp()));
  }
  window_.SetMotorStamp(*motor_decoder_.stamp());
  window_.AddMotor(message);
  UpdateSnapshot();
  MaybeCalibrate();
}

void CalibrateNode::UpdateSnapshot() {
  std::lock_guard<std::mutex> lock(mutex_);
  snapshot_.progress = window_.progress();
  snapshot_.lidar_messages = lidar_messages_;
  snapshot_.motor_messages = motor_messages_;
}

void CalibrateNode::MaybeCalibrate() {
  const CalibrationWindow::Progress& p = window_.progress();
  if (!window_.active() || !p.lidar_done) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (state_ == State::kGathering) {
    state_ = State::kWaitingEncoder;
    lidar_done_wall_s_ = WallNow();
  }
  const bool timed_out = WallNow() - lidar_done_wall_s_ > settings_.encoder_timeout_s;
  if (!p.ready && !timed_out) return;
  if (!p.ready) {
    ROS_WARN(
        "limo: the encoder has not reached the last point (%.3f s; encoder at %.3f s) "
        "within %.1f s: calibrating with what there is",
        p.last_point_s,
        p.encoder_end_s,
        settings_.encoder_timeout_s);
  }
  Scan scan;
  EncoderSamples encoder;
  window_.Take(&scan, &encoder);
  state_ = State::kCalibrating;
  snapshot_.progress = window_.progress();
  const int run = ++runs_;
  ROS_INFO(
      "limo: calibration %d: %zu points over %.2f s, %.0f deg of motor rotation, %zu "
      "encoder samples",
      run,
      scan.size(),
      p.last_point_s - p.first_point_s,
      p.rotation_deg,
      encoder.size());
  if (worker_.joinable()) worker_.join();  // the previous run has finished (state was not busy)
  worker_ = std::thread([this, run, s = std::move(scan), e = std::move(encoder)]() mutable {
    Run(std::move(s), std::move(e), run);
  });
}

void CalibrateNode::Run(Scan scan, EncoderSamples encoder, int run) {
  std::unique_ptr<CalibrationResult> result;
  std::string error;
  try {
    const LogCallback log = [](const std::string& line) { ROS_DEBUG("limo: %s", line.c_str()); };
    result = std::make_unique<CalibrationResult>(Calibrate(scan, encoder, rig_, config_, log));
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (result) {
    for (const std::string& line : ResultSummaryLines(*result)) ROS_INFO("limo: %s", line.c_str());
    if (result->verdict == Verdict::kDegenerate) {
      error =
          "degenerate: the scene does not constrain every parameter (see the hints); the "
          "previous calibration stays published";
    } else {
      try {
        const std::string yaml = ResultText(*result, config_);
        WriteFileAtomic(settings_.output, yaml);
        PublishResult(*result, yaml);
        ROS_INFO("limo: calibration %d written to %s and published",
                 run,
                 std::filesystem::absolute(settings_.output).c_str());
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
  }
  if (!error.empty()) ROS_ERROR("limo: calibration %d failed: %s", run, error.c_str());
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = State::kIdle;
    last_error_ = error;
    if (result) last_result_ = std::move(result);
  }
  PublishStatus();
}

void CalibrateNode::PublishResult(const CalibrationResult& result, const std::string& yaml) {
  // motor -> lidar: p_motor = R_motor_lidar p_lidar + t_motor_lidar.
  const Eigen::Quaterniond q(result.rig.extrinsic.Rotation());
  const Eigen::Vector3d& t = result.rig.extrinsic.translation;
  geometry_msgs::TransformStamped tf;
  tf.header.stamp = ros::Time::now();
  tf.header.frame_id = settings_.motor_frame;
  tf.child_frame_id = settings_.lidar_frame;
  tf.transform.translation.x = t.x();
  tf.transform.translation.y = t.y();
  tf.transform.translation.z = t.z();
  tf.transform.rotation.x = q.x();
  tf.transform.rotation.y = q.y();
  tf.transform.rotation.z = q.z();
  tf.transform.rotation.w = q.w();
  static_tf_.sendTransform(tf);
  std_msgs::String message;
  message.data = yaml;
  result_pub_.publish(message);
}

bool CalibrateNode::OnTrigger(std_srvs::Trigger::Request& /*request*/,
                              std_srvs::Trigger::Response& response) {
  std::lock_guard<std::mutex> lock(mutex_);
  if (state_ == State::kCalibrating) {
    response.success = false;
    response.message = "a calibration is running; call again when it has finished";
    return true;
  }
  window_.Start();
  state_ = State::kGathering;
  snapshot_.progress = window_.progress();
  response.success = true;
  response.message = "gathering fresh data (" + std::to_string(config_.input.max_points) +
                     " points); the result is published on " + result_pub_.getTopic() + " and " +
                     status_pub_.getTopic();
  ROS_INFO("limo: %s", response.message.c_str());
  return true;
}

void CalibrateNode::OnTimer(const ros::WallTimerEvent& /*event*/) {
  MaybeCalibrate();  // the encoder wait may have timed out without a new message
  bool gathering = false;
  Snapshot snapshot;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    gathering = state_ == State::kGathering || state_ == State::kWaitingEncoder;
    snapshot = snapshot_;
  }
  if (gathering) ROS_INFO("limo: %s", ProgressLine(snapshot).c_str());
  PublishStatus();
}

std::string CalibrateNode::ProgressLine(const Snapshot& s) const {
  const CalibrationWindow::Progress& p = s.progress;
  std::string line = "gathering: " + std::to_string(p.points) + " / " +
                     std::to_string(config_.input.max_points) + " points, " +
                     Fixed(p.rotation_deg, 0) + " / " + Fixed(min_rotation_deg_, 0) +
                     " deg of motor rotation";
  if (p.lidar_done && !p.ready) line += ", waiting for the encoder to pass the last point";
  if (s.lidar_messages == 0) line += " (no message on " + lidar_topic_ + " yet)";
  if (s.motor_messages == 0) line += " (no message on " + motor_topic_ + " yet)";
  return line;
}

void CalibrateNode::PublishStatus() {
  diagnostic_msgs::DiagnosticStatus s;
  s.name = "limo_calibrate_node: calibration";
  s.hardware_id = settings_.motor_frame + " -> " + settings_.lidar_frame;
  std::lock_guard<std::mutex> lock(mutex_);
  const char* const kStates[] = {"idle", "gathering", "waiting for the encoder", "calibrating"};
  const char* state = kStates[static_cast<int>(state_)];
  s.values.push_back(Kv("state", state));
  s.values.push_back(Kv("runs", std::to_string(runs_)));
  const CalibrationWindow::Progress& p = snapshot_.progress;
  s.values.push_back(Kv("points", std::to_string(p.points)));
  s.values.push_back(Kv("points_needed", std::to_string(config_.input.max_points)));
  s.values.push_back(Kv("rotation_deg", Fixed(p.rotation_deg, 1)));
  s.level = diagnostic_msgs::DiagnosticStatus::OK;
  s.message = state_ == State::kIdle          ? "idle"
              : state_ == State::kCalibrating ? "calibrating"
                                              : ProgressLine(snapshot_);
  if (last_result_) {
    const CalibrationResult& r = *last_result_;
    for (const auto& [key, value] : ResultStatusValues(r)) s.values.push_back(Kv(key, value));
    s.values.push_back(Kv("output", std::filesystem::absolute(settings_.output).string()));
    if (state_ == State::kIdle)
      s.message = std::string("calibrated: verdict ") + ToString(r.verdict);
    if (r.verdict != Verdict::kOk) s.level = diagnostic_msgs::DiagnosticStatus::WARN;
  }
  if (!last_error_.empty()) {
    s.level = diagnostic_msgs::DiagnosticStatus::ERROR;
    s.values.push_back(Kv("error", last_error_));
    if (state_ == State::kIdle) s.message = "failed: " + last_error_;
  }
  diagnostic_msgs::DiagnosticArray array;
  array.header.stamp = ros::Time::now();
  array.status.push_back(s);
  status_pub_.publish(array);
}

}  // namespace
}  // namespace limo::ros_nodes

int main(int argc, char** argv) {
  // Line-buffered stdout: roslaunch's output="screen" (a pipe) shows each log line at once.
  std::setvbuf(stdout, nullptr, _IOLBF, BUFSIZ);
  ros::init(argc, argv, "limo_calibrate_node");
  ros::NodeHandle nh, pnh("~");
  try {
    limo::ros_nodes::CalibrateNode node(nh, pnh);
    ros::spin();
  } catch (const std::exception& e) {
    ROS_FATAL("limo_calibrate_node: %s", e.what());
    return 1;
  }
  return 0;
}
