// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "ros_streams.hpp"

#include <ros/serialization.h>

#include <utility>

#include "limo/bag/bag.hpp"
#include "limo/bag/messages.hpp"
#include "limo/core/error.hpp"

namespace limo::ros_nodes {
namespace {

/// The serialised bytes of a message of any type.
void BytesOf(const topic_tools::ShapeShifter& message, std::vector<std::uint8_t>* buffer) {
  buffer->resize(message.size());
  ros::serialization::OStream stream(buffer->data(), static_cast<std::uint32_t>(buffer->size()));
  message.write(stream);
}

}  // namespace

std::string TopicParam(const ros::NodeHandle& pnh,
                       const char* param,
                       const std::string& rig_topic,
                       const char* fallback) {
  std::string topic;
  if (pnh.getParam(param, topic) && !topic.empty()) return topic;
  return rig_topic.empty() ? std::string(fallback) : rig_topic;
}

std::string RequiredParam(const ros::NodeHandle& pnh, const char* name) {
  std::string value;
  if (!pnh.getParam(name, value) || value.empty())
    throw Error(ErrorCode::kInvalidConfig, std::string("the parameter ~") + name + " is required");
  return value;
}

void ToRosMessage(bag::PointCloud2&& c, sensor_msgs::PointCloud2* m) {
  m->header.seq = c.seq;
  m->header.stamp = ros::Time(c.sec, c.nsec);
  m->header.frame_id = std::move(c.frame_id);
  m->height = c.height;
  m->width = c.width;
  m->fields.resize(c.fields.size());
  for (std::size_t i = 0; i < c.fields.size(); ++i) {
    m->fields[i].name = std::move(c.fields[i].name);
    m->fields[i].offset = c.fields[i].offset;
    m->fields[i].datatype = c.fields[i].datatype;
    m->fields[i].count = c.fields[i].count;
  }
  m->is_bigendian = c.is_bigendian;
  m->point_step = c.point_step;
  m->row_step = c.row_step;
  m->data = std::move(c.data);
  m->is_dense = c.is_dense;
}

bool LidarDecoder::Decode(const topic_tools::ShapeShifter& message,
                          double receive_s,
                          LidarFrame* frame,
                          std::string* error) {
  const std::optional<LidarMessageType> type = bag::LidarTypeOf(message.getMD5Sum());
  if (!type) {
    *error = "type " + message.getDataType() +
             " is not a LiDAR type limo reads (livox CustomMsg v1/v2, sensor_msgs/PointCloud2)";
    return false;
  }
  BytesOf(message, &buffer_);
  try {
    if (*type == LidarMessageType::kLivoxCustom) {
      bag::DecodeLivoxCustom(buffer_.data(), buffer_.size(), settings_, &state_, frame);
    } else {
      bag::DecodePointCloud2(buffer_.data(), buffer_.size(), settings_, &state_, frame);
    }
  } catch (const Error& e) {
    *error = e.what();
    return false;
  }
  frame->receive_s = receive_s;
  return true;
}

bool MotorDecoder::Decode(const topic_tools::ShapeShifter& message,
                          double receive_s,
                          MotorMessage* out,
                          std::string* error) {
  if (!type_) {
    // The first message fixes the type and the stamp source (as BagReader::Resolve does).
    type_ = bag::MotorTypeOf(message.getMD5Sum(), message.getMessageDefinition());
    if (!type_) {
      *error = "type " + message.getDataType() +
               " is not a motor type limo reads (std_msgs/String, sensor_msgs/JointState, "
               "std_msgs/Float64, std_msgs/Float32, a Header + integer message)";
      return false;
    }
    layout_ = bag::ParseStampedIntDefinition(message.getMessageDefinition());
    const bool has_header =
        *type_ == MotorMessageType::kJointState || *type_ == MotorMessageType::kStampedInt;
    if (settings_.stamp == StampSource::kHeader && !has_header) {
      *error = "motor.stamp is header, but " + message.getDataType() +
               " has no header: use stamp receive (or auto)";
      type_.reset();
      return false;
    }
    stamp_ = settings_.stamp == StampSource::kAuto
                 ? (has_header ? StampSource::kHeader : StampSource::kReceive)
                 : settings_.stamp;
  }
  BytesOf(message, &buffer_);
  try {
    bag::DecodeMotor(*type_, layout_, buffer_.data(), buffer_.size(), settings_.joint, out);
  } catch (const Error& e) {
    *error = e.what();
    return false;
  }
  out->receive_s = receive_s;
  return true;
}

}  // namespace limo::ros_nodes
