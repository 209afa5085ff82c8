// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Private to the ROS 2 layer: what the node's two roles share (the participant's writers and
// readers, the decoded input streams) and the roles themselves (calibrate_role.cpp,
// assemble_role.cpp), driven by the node's loop (node.cpp): decoded motor samples and LiDAR
// frames in, Tick() for what is due, writes on DDS out.

#include <dds/dds.h>

#include <atomic>
#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "limo/bag/bag.hpp"
#include "limo/bag/live.hpp"
#include "limo/bag/messages.hpp"
#include "limo/core/config.hpp"
#include "limo/core/result.hpp"
#include "limo/core/types.hpp"
#include "limo/ros2/dds.hpp"
#include "limo/ros2/node.hpp"

namespace limo::ros2::detail {

/// Seconds on the system clock (what ROS 2 stamps with): receive stamps, TF stamps.
double SystemNow();
/// Seconds on a steady clock: waits, periods, latencies.
double SteadyNow();

/// What the roles need from the node: its participant, names and log.
struct NodeContext {
  dds_entity_t participant = 0;
  NodeSettings settings;
  std::string name;  ///< participant name (log prefix: "limo_ros2 <role>")
  NodeLog log;
  /// The DDS topic of a ROS 2 topic name in the node's namespace.
  std::string Topic(const std::string& ros_topic) const;
  /// A topic + writer of `type` with `qos` (owned by the participant). Throws kIo.
  dds_entity_t Writer(const dds_topic_descriptor_t* type,
                      const std::string& ros_topic,
                      const QosProfile& qos) const;
  /// A topic + reader. Throws kIo.
  dds_entity_t Reader(const dds_topic_descriptor_t* type,
                      const std::string& ros_topic,
                      const QosProfile& qos) const;
  void Log(NodeLogLevel level, const std::string& role, const std::string& line) const;
};

/// The transform of motor -> lidar (the extrinsic) and base -> motor (Rz(theta)).
StampedTransform LidarTransform(const NodeSettings& s, const Rig& rig, double stamp_s);

/// The calibrate role (the ROS 1 limo_calibrate_node over DDS).
class CalibrateRole {
 public:
  CalibrateRole(NodeContext& context,
                const CalibrateRoleSettings& settings,
                const Rig& rig,
                const CalibrationConfig& calibration,
                const std::string& lidar_topic,
                const std::string& motor_topic);
  ~CalibrateRole();
  CalibrateRole(const CalibrateRole&) = delete;
  CalibrateRole& operator=(const CalibrateRole&) = delete;

  /// The trigger reader (attached to the node's waitset).
  dds_entity_t trigger_reader() const { return trigger_reader_; }
  void OnLidar(const LidarFrame& frame);
  void OnMotor(const MotorMessage& message, StampSource stamp);
  /// Takes the triggers waiting; each starts a fresh gathering (unless one is running).
  void OnTrigger();
  /// The encoder wait, the status period.
  void Tick(double now_s);
  /// Calibrations finished (successfully or not).
  int finished() const { return finished_.load(); }
  std::string Summary() const;
  void SetInputsSeen(std::size_t lidar, std::size_t motor);

 private:
  enum class State { kIdle, kGathering, kWaitingEncoder, kCalibrating };
  void Start(const std::string& why);
  void MaybeCalibrate();
  void Run(Scan scan, EncoderSamples encoder, int run);
  void PublishResult(const CalibrationResult& result, const std::string& yaml);
  void PublishStatus();
  std::string ProgressLine() const;                  // under mutex_
  std::string Name(const std::string& topic) const;  ///< fully qualified
  void Log(NodeLogLevel level, const std::string& line) const;

  NodeContext& context_;
  CalibrateRoleSettings settings_;
  Rig rig_;
  CalibrationConfig calibration_;
  std::string lidar_topic_, motor_topic_;
  bag::CalibrationWindow window_;
  double lidar_done_s_ = 0.0;
  double next_status_s_ = 0.0;
  // Shared with the worker
  mutable std::mutex mutex_;
  State state_ = State::kIdle;
  bag::CalibrationWindow::Progress progress_;
  std::size_t lidar_seen_ = 0, motor_seen_ = 0;
  int runs_ = 0;
  std::atomic<int> finished_{0};
  std::string last_error_;
  std::unique_ptr<CalibrationResult> last_result_;
  std::thread worker_;
  // DDS
  dds_entity_t result_writer_ = 0, static_tf_writer_ = 0, status_writer_ = 0;
  dds_entity_t trigger_reader_ = 0;
};

/// The assemble role (the ROS 1 limo_assemble_node over DDS).
class AssembleRole {
 public:
  AssembleRole(NodeContext& context,
               const AssembleRoleSettings& settings,
               const Rig& rig,
               const std::string& result_topic,
               const std::string& lidar_topic,
               const std::string& motor_topic);

  /// The calibration reader (0 when not following; attached to the node's waitset).
  dds_entity_t calibration_reader() const { return calibration_reader_; }
  void OnLidar(LidarFrame&& frame, double received_s, double decode_s);
  void OnMotor(const MotorMessage& message, StampSource stamp);
  /// Takes the results waiting on limo/calibration and uses the latest.
  void OnCalibration();
  /// Assembles and publishes what the encoder covers; drops what waited too long; stats.
  void Tick(double now_s);
  std::string Summary() const;

 private:
  void PublishLidarTf();
  void Log(NodeLogLevel level, const std::string& line) const;

  NodeContext& context_;
  AssembleRoleSettings settings_;
  bag::LiveAssembler assembler_;
  std::string result_topic_;
  double last_tf_s_ = -1e300;
  double next_stats_s_ = 0.0;
  std::size_t calibrations_ = 0, input_points_ = 0;
  std::vector<double> processing_ms_, total_ms_;  ///< per frame (the last 2000)
  double max_processing_ms_ = 0.0, max_total_ms_ = 0.0;
  dds_entity_t cloud_writer_ = 0, tf_writer_ = 0, static_tf_writer_ = 0;
  dds_entity_t calibration_reader_ = 0;
};

}  // namespace limo::ros2::detail
