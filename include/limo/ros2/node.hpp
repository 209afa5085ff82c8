// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The ROS 2 node over DDS, with no ROS 2 installed (`limo_ros2`): one DDS participant
/// that follows ROS 2's conventions (limo/ros2/conventions.hpp) and plays one or both of the
/// ROS 1 nodes' roles.
///
/// - calibrate: gathers one calibration's input from the LiDAR and motor topics
///   (bag::CalibrationWindow), calibrates in a worker thread (limo::Calibrate, as `limo
///   calibrate`), writes the result YAML and publishes it latched on `limo/calibration`
///   (std_msgs/msg/String), motor -> lidar on `/tf_static` (tf2_msgs/msg/TFMessage) and a status
///   on `limo/status` (diagnostic_msgs/msg/DiagnosticArray, every second); a message on
///   `limo/trigger` (std_msgs/msg/Empty) gathers fresh data and calibrates again.
/// - assemble: each LiDAR frame, once the encoder covers it, in the base frame as the
///   sensor_msgs/msg/PointCloud2 `limo assemble --out-bag` writes (bag::LiveAssembler) on
///   `limo/points`, following the latest result on `limo/calibration`; base -> motor on `/tf`,
///   motor -> lidar of the calibration in use on `/tf_static`.
///
/// The input topics' types are taken from DDS discovery (the publishers' announced types): LiDAR
/// livox_ros_driver2/msg/CustomMsg or sensor_msgs/msg/PointCloud2; motor sensor_msgs/msg/
/// JointState, std_msgs/msg/String, Float64, Float32 or limo_msgs/msg/StampedInt32. Samples are
/// taken as their CDR and decoded by the bag layer's decoders, exactly as from a ROS 2 bag.
/// Relative topic names resolve in the node's namespace.

#include <atomic>
#include <functional>
#include <memory>
#include <string>

#include "limo/bag/live.hpp"
#include "limo/core/config.hpp"
#include "limo/core/types.hpp"
#include "limo/ros2/conventions.hpp"

namespace limo::ros2 {

/// The reliability of an input reader: as the discovered writer announces it, or fixed.
enum class InputReliability { kAuto, kReliable, kBestEffort };
const char* ToString(InputReliability v);

/// What every role shares: the DDS participant, the inputs and the TF frames.
struct NodeSettings {
  int domain_id = -1;                ///< DDS domain; -1: ROS_DOMAIN_ID, else 0
  std::string node_namespace = "/";  ///< relative topic names resolve here
  std::string name;         ///< participant name; empty: limo_calibrate, limo_assemble, limo
  std::string lidar_topic;  ///< empty: the rig's lidar.topic, else /livox/lidar
  std::string motor_topic;  ///< empty: the rig's motor.topic, else /rotorpos
  InputReliability lidar_reliability = InputReliability::kAuto;
  int lidar_depth = 50;  ///< keep-last depth of the LiDAR reader [frames]
  InputReliability motor_reliability = InputReliability::kAuto;
  int motor_depth = 2000;             ///< keep-last depth of the motor reader [samples]
  std::string motor_frame = "motor";  ///< TF: base -> motor (encoder) -> lidar (calibration)
  std::string lidar_frame = "lidar";
  double discovery_period_s = 0.5;  ///< [s] how often discovery is polled for unresolved inputs
};

/// The calibrate role's own settings (the calibration's are CalibrationConfig's).
struct CalibrateRoleSettings {
  std::string output = "limo_result.yaml";  ///< result YAML (relative: the working directory)
  bool auto_start = true;                   ///< calibrate once at start (else on limo/trigger only)
  double encoder_timeout_s = 2.0;   ///< [s] wall time to wait for the encoder after the points
  double min_rotation_deg = 360.0;  ///< [deg] motor travel under the points, at least
  double encoder_margin_s = 0.25;   ///< [s] encoder needed beyond the last point
  std::string result_topic = "limo/calibration";  ///< std_msgs/msg/String, latched
  std::string status_topic = "limo/status";       ///< diagnostic_msgs/msg/DiagnosticArray
  std::string trigger_topic = "limo/trigger";     ///< std_msgs/msg/Empty
  double status_period_s = 1.0;                   ///< [s]
};

/// The assemble role's own settings.
struct AssembleRoleSettings {
  bag::LiveAssembler::Settings assembler;  ///< topic, base frame, encoder gap, ranges, waits
  QosProfile output_qos = DefaultQos();    ///< of limo/points (durability: volatile)
  double tf_rate_hz = 100.0;               ///< [Hz] base -> motor at most this often (0: all)
  bool publish_lidar_tf = true;            ///< motor -> lidar of the calibration in use
  bool follow_calibration = true;          ///< take up the results on limo/calibration
  double stats_period_s = 10.0;            ///< [s] how often the latency is logged (0: never)
};

/// Everything `limo_ros2` is configured with beyond the rig and the calibration config; the
/// node YAML mirrors it (sections node, calibrate, assemble; key = field).
struct NodeConfig {
  NodeSettings node;
  CalibrateRoleSettings calibrate;
  AssembleRoleSettings assemble;
};

/// Reads a node YAML over `base`. Throws limo::Error: kIo (cannot read), kParse (not YAML),
/// kInvalidConfig (unknown key, wrong type, value out of range), the file named.
NodeConfig LoadNodeConfig(const std::string& path, const NodeConfig& base);
/// The same over the defaults.
NodeConfig LoadNodeConfig(const std::string& path);
/// The same from text.
NodeConfig ParseNodeConfig(const std::string& yaml_text,
                           const std::string& source_name,
                           const NodeConfig& base);
NodeConfig ParseNodeConfig(const std::string& yaml_text,
                           const std::string& source_name = "<string>");
/// The YAML of `config` (every key, with its default), readable by ParseNodeConfig.
std::string DumpNodeConfig(const NodeConfig& config);
/// Throws limo::Error(kInvalidConfig) for a value out of range (names, depths, periods).
void Validate(const NodeConfig& config);

/// Which roles a node plays.
enum class NodeRoles { kCalibrate, kAssemble, kAll };
const char* ToString(NodeRoles v);

/// How a node's messages reach the user (the library never prints).
enum class NodeLogLevel { kDebug, kInfo, kWarn, kError };
using NodeLog = std::function<void(NodeLogLevel, const std::string&)>;

/// A running node: its participant, readers and writers. Construct, then Run() until stopped.
class Node {
 public:
  /// Creates the participant (on node.domain_id), the writers and the trigger / calibration
  /// readers; the input readers follow once discovery gives the inputs' types. Throws
  /// limo::Error: kInvalidConfig (bad names, settings), kIo (DDS cannot be set up).
  Node(NodeRoles roles,
       const NodeConfig& config,
       const Rig& rig,
       const CalibrationConfig& calibration,
       NodeLog log);
  ~Node();
  Node(const Node&) = delete;
  Node& operator=(const Node&) = delete;

  /// Serves until `stop` is set (polled every 50 ms), `duration_s` has passed (0: no limit) or
  /// the calibrate role has finished `runs` calibrations (0: no limit). Throws limo::Error(kIo)
  /// when DDS fails.
  void Run(const std::atomic<bool>& stop, double duration_s = 0.0, int runs = 0);

  /// What was done, in a line per role (for the log at exit).
  std::vector<std::string> Summary() const;
  /// The DDS domain the participant is on.
  int domain_id() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace limo::ros2
