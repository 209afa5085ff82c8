// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The calibrate role of the ROS 2 node: gathers the live streams until there are enough points
// and motor rotation (bag::CalibrationWindow), calibrates in a worker thread (limo::Calibrate, as
// `limo calibrate`), writes the result YAML, and publishes it latched on limo/calibration,
// motor -> lidar on /tf_static and a status on limo/status; limo/trigger runs it again on fresh
// data. The same steps as the ROS 1 limo_calibrate_node.

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/io/files.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "node_roles.hpp"
#include "std_msgs.h"

namespace limo::ros2::detail {
namespace {

std::string Fixed(double v, int decimals) { return Format("%.*f", decimals, v); }

/// The result in lines a person reads in the log (as `limo calibrate` prints it).
std::vector<std::string> Describe(const CalibrationResult& r) {
  const Extrinsic& e = r.rig.extrinsic;
  const Uncertainty& u = r.uncertainty;
  const double values[] = {
      e.roll_rad * kRadToDeg, e.pitch_rad * kRadToDeg, e.translation.x(), e.translation.y()};
  std::vector<std::string> lines;
  std::string line = "calibrated:";
  for (std::size_t k = 0; k < 4 && k < u.parameters.size(); ++k) {
    line += " " + std::string(ToString(u.parameters[k])) + " " + Fixed(values[k], k < 2 ? 4 : 5) +
            " +- " + Fixed(u.stddev[k], k < 2 ? 4 : 5) + " (" + ToString(u.verdict[k]) + ")";
  }
  lines.push_back(line);
  lines.push_back("  yaw " + Fixed(e.yaw_rad * kRadToDeg, 4) + " deg and z " +
                  Fixed(e.translation.z(), 4) + " m held (gauge); time offset " +
                  Fixed(r.rig.motor.time_offset_s, 5) + " s (" + r.time_offset_note + ")");
  lines.push_back("  verdict " + std::string(ToString(r.verdict)) + ", " +
                  std::to_string(r.used_points) + " of " + std::to_string(r.input_points) +
                  " points, " + std::to_string(r.residuals) + " residuals, starts agreed " +
                  std::to_string(r.starts.agreed) + "/" + std::to_string(r.starts.total) + ", " +
                  Fixed(r.runtime_s, 3) + " s");
  for (const std::string& h : r.hints) lines.push_back("  hint: " + h);
  for (const std::string& w : r.warnings) lines.push_back("  warning: " + w);
  return lines;
}

bag::CalibrationWindow::Settings WindowSettings(const CalibrateRoleSettings& s,
                                                const CalibrationConfig& c) {
  bag::CalibrationWindow::Settings w;
  w.max_points = c.input.max_points;
  w.min_rotation_deg = s.min_rotation_deg;
  w.encoder_margin_s = s.encoder_margin_s;
  return w;
}

}  // namespace

CalibrateRole::CalibrateRole(NodeContext& context,
                             const CalibrateRoleSettings& settings,
                             const Rig& rig,
                             const CalibrationConfig& calibration,
                             const std::string& lidar_topic,
                             const std::string& motor_topic)
    : context_(context),
      settings_(settings),
      rig_(rig),
      calibration_(calibration),
      lidar_topic_(lidar_topic),
      motor_topic_(motor_topic),
      window_(WindowSettings(settings, calibration), rig.motor, StampSource::kReceive) {
  result_writer_ =
      context_.Writer(DescriptorOf("std_msgs/msg/String"), settings_.result_topic, LatchedQos());
  static_tf_writer_ =
      context_.Writer(DescriptorOf("tf2_msgs/msg/TFMessage"), "/tf_static", LatchedQos());
  status_writer_ = context_.Writer(
      DescriptorOf("diagnostic_msgs/msg/DiagnosticArray"), settings_.status_topic, DefaultQos());
  trigger_reader_ =
      context_.Reader(DescriptorOf("std_msgs/msg/Empty"), settings_.trigger_topic, DefaultQos());
  Log(NodeLogLevel::kInfo,
      Format("listening on LiDAR %s and motor %s; calibrating from %zu points and %.0f deg of "
             "motor rotation%s; result to %s, %s, /tf_static and %s; %s calibrates again",
             lidar_topic_.c_str(),
             motor_topic_.c_str(),
             calibration_.input.max_points,
             settings_.min_rotation_deg,
             settings_.auto_start ? "" : " once triggered",
             std::filesystem::absolute(settings_.output).c_str(),
             Name(settings_.result_topic).c_str(),
             Name(settings_.status_topic).c_str(),
             Name(settings_.trigger_topic).c_str()));
  if (settings_.auto_start) Start("");
  PublishStatus();
}

CalibrateRole::~CalibrateRole() {
  if (worker_.joinable()) worker_.join();
}

std::string CalibrateRole::Name(const std::string& topic) const {
  return FullyQualifiedName(topic, context_.settings.node_namespace);
}

void CalibrateRole::Log(NodeLogLevel level, const std::string& line) const {
  context_.Log(level, "calibrate", line);
}

void CalibrateRole::Start(const std::string& why) {
  std::lock_guard<std::mutex> lock(mutex_);
  window_.Start();
  state_ = State::kGathering;
  progress_ = window_.progress();
  if (!why.empty()) Log(NodeLogLevel::kInfo, why);
}

void CalibrateRole::SetInputsSeen(std::size_t lidar, std::size_t motor) {
  std::lock_guard<std::mutex> lock(mutex_);
  lidar_seen_ = lidar;
  motor_seen_ = motor;
}

void CalibrateRole::OnLidar(const LidarFrame& frame) {
  if (!window_.active() || window_.progress().lidar_done) return;
  window_.AddLidar(frame);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    progress_ = window_.progress();
  }
  MaybeCalibrate();
}

void CalibrateRole::OnMotor(const MotorMessage& message, StampSource stamp) {
  window_.SetMotorStamp(stamp);
  window_.AddMotor(message);
  if (window_.active()) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      progress_ = window_.progress();
    }
    MaybeCalibrate();
  }
}

void CalibrateRole::OnTrigger() {
  bool triggered = false;
  for (;;) {
    void* samples[8] = {};
    dds_sample_info_t info[8];
    const dds_return_t n = dds_take(trigger_reader_, samples, info, 8, 8);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) triggered = triggered || info[i].valid_data;
    dds_return_loan(trigger_reader_, samples, n);
  }
  if (!triggered) return;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (state_ == State::kCalibrating) {
      Log(NodeLogLevel::kWarn,
          "ignored a trigger: a calibration is running; trigger again when it has finished");
      return;
    }
  }
  Start(Format("triggered: gathering fresh data (%zu points)", calibration_.input.max_points));
  PublishStatus();
}

void CalibrateRole::Tick(double now_s) {
  MaybeCalibrate();  // the encoder wait may have timed out without a new message
  if (now_s < next_status_s_) return;
  next_status_s_ = now_s + settings_.status_period_s;
  bool gathering = false;
  std::string line;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    gathering = state_ == State::kGathering || state_ == State::kWaitingEncoder;
    if (gathering) line = ProgressLine();
  }
  if (gathering) Log(NodeLogLevel::kDebug, line);
  PublishStatus();
}

void CalibrateRole::MaybeCalibrate() {
  const bag::CalibrationWindow::Progress& p = window_.progress();
  if (!window_.active() || !p.lidar_done) return;
  std::lock_guard<std::mutex> lock(mutex_);
  if (state_ == State::kGathering) {
    state_ = State::kWaitingEncoder;
    lidar_done_s_ = SteadyNow();
  }
  const bool timed_out = SteadyNow() - lidar_done_s_ > settings_.encoder_timeout_s;
  if (!p.ready && !timed_out) return;
  if (!p.ready) {
    Log(NodeLogLevel::kWarn,
        Format("the encoder has not reached the last point (%.3f s; encoder at %.3f s) within "
               "%.1f s: calibrating with what there is",
               p.last_point_s,
               p.encoder_end_s,
               settings_.encoder_timeout_s));
  }
  const double span = p.last_point_s - p.first_point_s;
  const double rotation = p.rotation_deg;
  Scan scan;
  EncoderSamples encoder;
  window_.Take(&scan, &encoder);
  state_ = State::kCalibrating;
  progress_ = window_.progress();
  const int run = ++runs_;
  Log(NodeLogLevel::kInfo,
      Format("calibration %d: %zu points over %.2f s, %.0f deg of motor rotation, %zu encoder "
             "samples",
             run,
             scan.size(),
             span,
             rotation,
             encoder.size()));
  if (worker_.joinable()) worker_.join();  // the previous run has finished (state was not busy)
  worker_ = std::thread([this, run, s = std::move(scan), e = std::move(encoder)]() mutable {
    Run(std::move(s), std::move(e), run);
  });
}

void CalibrateRole::Run(Scan scan, EncoderSamples encoder, int run) {
  std::unique_ptr<CalibrationResult> result;
  std::string error;
  try {
    const LogCallback log = [this](const std::string& line) { Log(NodeLogLevel::kDebug, line); };
    result = std::make_unique<CalibrationResult>(Calibrate(scan, encoder, rig_, calibration_, log));
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (result) {
    for (const std::string& line : Describe(*result)) Log(NodeLogLevel::kInfo, line);
    if (result->verdict == Verdict::kDegenerate) {
      error =
          "degenerate: the scene does not constrain every parameter (see the hints); the "
          "previous calibration stays published";
    } else {
      try {
        const std::string yaml = ResultText(*result, calibration_);
        WriteFileAtomic(settings_.output, yaml);
        PublishResult(*result, yaml);
        Log(NodeLogLevel::kInfo,
            Format("calibration %d written to %s and published",
                   run,
                   std::filesystem::absolute(settings_.output).c_str()));
      } catch (const std::exception& e) {
        error = e.what();
      }
    }
  }
  if (!error.empty())
    Log(NodeLogLevel::kError, Format("calibration %d failed: %s", run, error.c_str()));
  {
    std::lock_guard<std::mutex> lock(mutex_);
    state_ = State::kIdle;
    last_error_ = error;
    if (result) last_result_ = std::move(result);
  }
  PublishStatus();
  finished_.fetch_add(1);
}

void CalibrateRole::PublishResult(const CalibrationResult& result, const std::string& yaml) {
  WriteTransforms(static_tf_writer_, {LidarTransform(context_.settings, result.rig, SystemNow())});
  WriteString(result_writer_, yaml);
}

std::string CalibrateRole::ProgressLine() const {
  std::string line = "gathering: " + std::to_string(progress_.points) + " / " +
                     std::to_string(calibration_.input.max_points) + " points, " +
                     Fixed(progress_.rotation_deg, 0) + " / " +
                     Fixed(settings_.min_rotation_deg, 0) + " deg of motor rotation";
  if (progress_.lidar_done && !progress_.ready)
    line += ", waiting for the encoder to pass the last point";
  if (lidar_seen_ == 0) line += " (no message on " + lidar_topic_ + " yet)";
  if (motor_seen_ == 0) line += " (no message on " + motor_topic_ + " yet)";
  return line;
}

void CalibrateRole::PublishStatus() {
  DiagnosticStatus s;
  s.name = "limo_ros2 calibrate: calibration";
  s.hardware_id = context_.settings.motor_frame + " -> " + context_.settings.lidar_frame;
  std::lock_guard<std::mutex> lock(mutex_);
  const char* const kStates[] = {"idle", "gathering", "waiting for the encoder", "calibrating"};
  const auto kv = [&](const std::string& k, const std::string& v) { s.values.emplace_back(k, v); };
  kv("state", kStates[static_cast<int>(state_)]);
  kv("runs", std::to_string(runs_));
  kv("points", std::to_string(progress_.points));
  kv("points_needed", std::to_string(calibration_.input.max_points));
  kv("rotation_deg", Fixed(progress_.rotation_deg, 1));
  s.level = DiagnosticStatus::kOk;
  s.message = state_ == State::kIdle          ? "idle"
              : state_ == State::kCalibrating ? "calibrating"
                                              : ProgressLine();
  if (last_result_) {
    const CalibrationResult& r = *last_result_;
    const Extrinsic& e = r.rig.extrinsic;
    kv("roll_deg", Fixed(e.roll_rad * kRadToDeg, 6));
    kv("pitch_deg", Fixed(e.pitch_rad * kRadToDeg, 6));
    kv("yaw_deg", Fixed(e.yaw_rad * kRadToDeg, 6));
    kv("x_m", Fixed(e.translation.x(), 6));
    kv("y_m", Fixed(e.translation.y(), 6));
    kv("z_m", Fixed(e.translation.z(), 6));
    kv("time_offset_s", Fixed(r.rig.motor.time_offset_s, 6));
    for (std::size_t k = 0; k < r.uncertainty.parameters.size(); ++k) {
      const std::string name = ToString(r.uncertainty.parameters[k]);
      kv("sigma_" + name, Fixed(r.uncertainty.stddev[k], 6));
      kv("verdict_" + name, ToString(r.uncertainty.verdict[k]));
    }
    kv("verdict", ToString(r.verdict));
    kv("runtime_s", Fixed(r.runtime_s, 3));
    kv("output", std::filesystem::absolute(settings_.output).string());
    for (const std::string& h : r.hints) kv("hint", h);
    if (state_ == State::kIdle)
      s.message = std::string("calibrated: verdict ") + ToString(r.verdict);
    if (r.verdict != Verdict::kOk) s.level = DiagnosticStatus::kWarn;
  }
  if (!last_error_.empty()) {
    s.level = DiagnosticStatus::kError;
    kv("error", last_error_);
    if (state_ == State::kIdle) s.message = "failed: " + last_error_;
  }
  try {
    WriteDiagnostics(status_writer_, SystemNow(), {s});
  } catch (const Error& e) {
    Log(NodeLogLevel::kError, e.what());
  }
}

std::string CalibrateRole::Summary() const {
  std::lock_guard<std::mutex> lock(mutex_);
  std::string line = Format("%d calibration(s)", runs_);
  if (last_result_) line += std::string(", last verdict ") + ToString(last_result_->verdict);
  if (!last_error_.empty()) line += ", last error: " + last_error_;
  return line;
}

}  // namespace limo::ros2::detail
