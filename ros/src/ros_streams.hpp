// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// What both nodes share: the topic and frame names they default to, the decoding of live
// messages of any type (topic_tools::ShapeShifter: the raw bytes, datatype, MD5 and definition)
// by the bag layer's byte decoders (src/bag/messages.hpp), exactly as from a bag, and the ROS
// message of an assembled cloud (bag::LiveAssembler's). The live logic itself is the bag layer's
// (limo/bag/live.hpp), shared with the ROS 2 nodes.

#include <ros/node_handle.h>
#include <sensor_msgs/PointCloud2.h>
#include <topic_tools/shape_shifter.h>

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "limo/bag/bag.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/core/types.hpp"

namespace limo::ros_nodes {

// Defaults of both nodes: the rig's topics when it names them, else these (README).
inline constexpr const char* kDefaultLidarTopic = "/livox/lidar";
inline constexpr const char* kDefaultMotorTopic = "/rotorpos";
// TF frames: base -> motor (dynamic, the encoder) -> lidar (static, the calibration).
inline constexpr const char* kDefaultMotorFrame = "motor";
inline constexpr const char* kDefaultLidarFrame = "lidar";
// Relative names: a launch file's namespace applies.
inline constexpr const char* kResultTopic = "limo/calibration";     ///< std_msgs/String, latched
inline constexpr const char* kStatusTopic = "limo/status";          ///< DiagnosticArray
inline constexpr const char* kCalibrateService = "limo/calibrate";  ///< std_srvs/Trigger

/// The topic a node subscribes to: the parameter `param`, else the rig's, else `fallback`.
std::string TopicParam(const ros::NodeHandle& pnh,
                       const char* param,
                       const std::string& rig_topic,
                       const char* fallback);

/// A string parameter that must be set (throws limo::Error(kInvalidConfig) otherwise).
std::string RequiredParam(const ros::NodeHandle& pnh, const char* name);

/// The ROS message of an assembled cloud (bag::LiveAssembler::Output::cloud): its point data and
/// strings moved, not copied.
void ToRosMessage(bag::PointCloud2&& cloud, sensor_msgs::PointCloud2* message);

/// Decodes the messages of one LiDAR topic (Livox CustomMsg v1/v2 or PointCloud2), keeping the
/// time interpretation of the first frame with points for every later frame (as from a bag).
class LidarDecoder {
 public:
  explicit LidarDecoder(const LidarStream& settings) : settings_(settings) {}
  /// @return false with *error set when the message's type is not a LiDAR type limo reads, or it
  /// does not decode (limo::Error's message).
  bool Decode(const topic_tools::ShapeShifter& message,
              double receive_s,
              LidarFrame* frame,
              std::string* error);
  const TimeInterpretation& time() const { return state_.time; }

 private:
  LidarStream settings_;
  bag::LidarDecodeState state_;
  std::vector<std::uint8_t> buffer_;
};

/// Decodes the messages of one motor topic (String, JointState, Float64/32, Header + integer).
class MotorDecoder {
 public:
  explicit MotorDecoder(const MotorStream& settings) : settings_(settings) {}
  /// @return false with *error set when the type is not a motor type limo reads, the rig asks for
  /// header stamps of a type without one, or the message does not decode.
  bool Decode(const topic_tools::ShapeShifter& message,
              double receive_s,
              MotorMessage* out,
              std::string* error);
  /// The stamp the samples get (kHeader or kReceive), known after the first message.
  std::optional<StampSource> stamp() const { return stamp_; }
  std::optional<MotorMessageType> type() const { return type_; }

 private:
  MotorStream settings_;
  std::optional<MotorMessageType> type_;
  std::optional<StampSource> stamp_;
  bag::StampedIntLayout layout_;
  std::vector<std::uint8_t> buffer_;
};

}  // namespace limo::ros_nodes
