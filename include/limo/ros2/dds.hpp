// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Cyclone DDS for the ROS 2 layer: QoS profiles as Cyclone QoS, and received samples
/// as their serialized CDR, the bytes a ROS 2 bag stores, so that live messages go through the
/// bag layer's decoders (limo/bag/messages.hpp, MessageEncoding::kCdr) exactly as recorded ones.

#include <dds/dds.h>

#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "limo/bag/point_cloud2.hpp"
#include "limo/ros2/conventions.hpp"

namespace limo::ros2 {

/// @brief A QosProfile as a Cyclone DDS QoS object (owned; deleted with this).
class CycloneQos {
 public:
  explicit CycloneQos(const QosProfile& profile);
  ~CycloneQos();
  CycloneQos(const CycloneQos&) = delete;
  CycloneQos& operator=(const CycloneQos&) = delete;
  const dds_qos_t* get() const { return qos_; }

 private:
  dds_qos_t* qos_;
};

/// @brief One received sample: its serialized CDR (XCDR1 with the 4-byte encapsulation header,
/// as ROS 2 bags store messages) and its source time stamp [s].
struct SerializedSample {
  std::vector<std::uint8_t> cdr;
  double source_time_s = 0.0;
};

/// @brief Takes up to `max` samples waiting on a Cyclone DDS reader, serialized (dds_takecdr).
/// Throws limo::Error(kIo) when the reader cannot be read.
std::vector<SerializedSample> TakeSerialized(dds_entity_t reader, std::size_t max = 64);

/// @brief A writer another participant announced (DDS discovery), in ROS 2's names.
struct DiscoveredWriter {
  std::string topic;  ///< ROS 2 topic, e.g. /livox/lidar
  std::string type;   ///< ROS 2 type, e.g. livox_ros_driver2/msg/CustomMsg
  QosProfile qos;     ///< its reliability and durability (depth as announced: not on the wire)
};

/// @brief The ROS 2 writers other participants of `participant`'s domain have announced so far
/// (its DCPSPublication built-in topic): what `ros2 topic list -t` shows of them. DDS topics
/// that are not ROS 2 topics are left out. Throws limo::Error(kIo) when discovery cannot be read.
std::vector<DiscoveredWriter> DiscoveredWriters(dds_entity_t participant);

/// @brief Writes `cloud` on a writer of sensor_msgs/msg/PointCloud2: the sample points into the
/// cloud's fields and data, which DDS serializes once. Throws limo::Error(kIo) on a failed write.
void WritePointCloud2(dds_entity_t writer, const bag::PointCloud2& cloud);

/// @brief One transform of a tf2_msgs/msg/TFMessage: `child` in `parent`, at `stamp_s`.
struct StampedTransform {
  double stamp_s = 0.0;                                         ///< [s] header.stamp
  std::string parent;                                           ///< header.frame_id
  std::string child;                                            ///< child_frame_id
  Eigen::Isometry3d transform = Eigen::Isometry3d::Identity();  ///< T_parent_child
};

/// @brief Writes `transforms` as one tf2_msgs/msg/TFMessage (/tf, /tf_static). Throws kIo.
void WriteTransforms(dds_entity_t writer, const std::vector<StampedTransform>& transforms);

/// @brief Writes a std_msgs/msg/String. Throws kIo.
void WriteString(dds_entity_t writer, const std::string& text);

/// @brief One diagnostic_msgs/msg/DiagnosticStatus.
struct DiagnosticStatus {
  enum Level : std::uint8_t { kOk = 0, kWarn = 1, kError = 2, kStale = 3 };
  Level level = kOk;
  std::string name, message, hardware_id;
  std::vector<std::pair<std::string, std::string>> values;  ///< key, value
};

/// @brief Writes a diagnostic_msgs/msg/DiagnosticArray of `status` stamped `stamp_s`. Throws kIo.
void WriteDiagnostics(dds_entity_t writer,
                      double stamp_s,
                      const std::vector<DiagnosticStatus>& status);

/// @brief The Cyclone DDS type of a ROS 2 message type limo has IDL for (ros2/idl/:
/// livox_ros_driver2/msg/CustomMsg, sensor_msgs/msg/{PointCloud2, JointState},
/// std_msgs/msg/{String, Float64, Float32, Empty}, tf2_msgs/msg/TFMessage,
/// diagnostic_msgs/msg/DiagnosticArray, limo_msgs/msg/StampedInt32); nullptr for another.
const dds_topic_descriptor_t* DescriptorOf(const std::string& ros_type);

}  // namespace limo::ros2
