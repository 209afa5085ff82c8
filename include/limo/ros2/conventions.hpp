// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief How a ROS 2 system names and configures what it sees on DDS, so that a plain DDS
/// participant (no rclcpp) is a ROS 2 node to `ros2 topic list`: topic `/x/y` is the DDS topic
/// `rt/x/y`, type `pkg/msg/T` is the DDS type `pkg::msg::dds_::T_`, the domain is ROS_DOMAIN_ID
/// (0 by default), and the QoS profiles are rmw's. Sources: the ROS 2 design article "Topic and
/// Service name mapping to DDS" (the `rt` prefix and the name rules) and rmw's qos_profiles.h
/// (default, sensor data); tf2_ros's static broadcaster for /tf_static.

#include <string>

namespace limo::ros2 {

/// @brief The DDS topic of a ROS 2 topic: "rt" + its fully qualified name. A relative name
/// ("livox/lidar") is resolved in `node_namespace` ("/" by default). Throws
/// limo::Error(kInvalidConfig) naming the rule a name breaks (empty, a character outside
/// [A-Za-z0-9_/], "//", a trailing "/", a token starting with a digit, "~" private names).
std::string DdsTopicName(const std::string& ros_topic, const std::string& node_namespace = "/");

/// @brief The fully qualified ROS 2 name of a topic (what `ros2 topic list` prints).
std::string FullyQualifiedName(const std::string& ros_topic,
                               const std::string& node_namespace = "/");

/// @brief The DDS type name of a ROS 2 message type: "pkg/msg/T" -> "pkg::msg::dds_::T_".
/// Throws limo::Error(kInvalidConfig) unless the type is "<package>/msg/<Type>".
std::string DdsTypeName(const std::string& ros_type);

/// @brief The ROS 2 topic of a DDS topic ("rt/x/y" -> "/x/y"); empty when the DDS topic is not
/// a ROS 2 topic (no "rt/" prefix: services "rq/", "rr/", DDS-only topics).
std::string RosTopicName(const std::string& dds_topic);

/// @brief The ROS 2 message type of a DDS type name ("pkg::msg::dds_::T_" -> "pkg/msg/T");
/// empty when it is not one.
std::string RosTypeName(const std::string& dds_type);

/// @brief The reliability, durability and history depth of a reader or writer.
struct QosProfile {
  enum class Reliability { kReliable, kBestEffort };
  enum class Durability { kVolatile, kTransientLocal };
  Reliability reliability = Reliability::kReliable;
  Durability durability = Durability::kVolatile;
  int depth = 10;  ///< keep-last history depth
};

/// @brief rmw_qos_profile_default: reliable, volatile, keep last 10.
QosProfile DefaultQos();
/// @brief rmw_qos_profile_sensor_data: best effort, volatile, keep last 5.
QosProfile SensorDataQos();
/// @brief What tf2_ros's StaticTransformBroadcaster uses for /tf_static and what a latched
/// result needs: reliable, transient local, keep last 1.
QosProfile LatchedQos();

/// @brief The DDS domain: ROS_DOMAIN_ID when set (0..232, the range ROS 2 maps to UDP ports),
/// else 0. Throws limo::Error(kInvalidConfig) for a value that is not such a number.
int DomainIdFromEnvironment();

}  // namespace limo::ros2
