// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// ROS 2's names on DDS (topic and type mapping, the name rules), its QoS profiles and domain.

#include "limo/ros2/conventions.hpp"

#include <cctype>
#include <cerrno>
#include <cstdlib>
#include <string>

#include "limo/core/error.hpp"

namespace limo::ros2 {
namespace {

[[noreturn]] void Bad(const std::string& name, const std::string& why) {
  throw Error(ErrorCode::kInvalidConfig, "ROS 2 topic name '" + name + "': " + why);
}

// The rules of the ROS 2 name design article for a topic name (after ~ and substitutions,
// which limo does not use).
void CheckName(const std::string& name) {
  if (name.empty()) Bad(name, "empty");
  if (name[0] == '~') Bad(name, "private names (~) need a node name; give the full name");
  for (const char c : name) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/'))
      Bad(name, std::string("the character '") + c + "' is not allowed (only A-Z a-z 0-9 _ /)");
  }
  if (name.find("//") != std::string::npos) Bad(name, "'//' is not allowed");
  if (name.size() > 1 && name.back() == '/') Bad(name, "a trailing '/' is not allowed");
  for (std::size_t i = 0; i < name.size(); ++i) {
    const bool token_start = i == 0 || name[i - 1] == '/';
    if (token_start && std::isdigit(static_cast<unsigned char>(name[i])))
      Bad(name, "a name token must not start with a digit");
  }
}

}  // namespace

std::string FullyQualifiedName(const std::string& ros_topic, const std::string& node_namespace) {
  CheckName(ros_topic);
  if (ros_topic[0] == '/') return ros_topic;
  CheckName(node_namespace);
  if (node_namespace[0] != '/') Bad(node_namespace, "a namespace must be absolute (start with /)");
  return (node_namespace == "/" ? "" : node_namespace) + "/" + ros_topic;
}

std::string DdsTopicName(const std::string& ros_topic, const std::string& node_namespace) {
  return "rt" + FullyQualifiedName(ros_topic, node_namespace);
}

std::string DdsTypeName(const std::string& ros_type) {
  const std::size_t a = ros_type.find('/');
  const std::size_t b = a == std::string::npos ? a : ros_type.find('/', a + 1);
  if (a == std::string::npos || b == std::string::npos || a == 0 ||
      ros_type.compare(a, b - a + 1, "/msg/") != 0 || b + 1 >= ros_type.size() ||
      ros_type.find('/', b + 1) != std::string::npos)
    throw Error(ErrorCode::kInvalidConfig,
                "ROS 2 message type '" + ros_type + "': expected <package>/msg/<Type>");
  return ros_type.substr(0, a) + "::msg::dds_::" + ros_type.substr(b + 1) + "_";
}

std::string RosTopicName(const std::string& dds_topic) {
  if (dds_topic.size() < 4 || dds_topic.compare(0, 3, "rt/") != 0) return "";
  return dds_topic.substr(2);
}

std::string RosTypeName(const std::string& dds_type) {
  const std::string middle = "::msg::dds_::";
  const std::size_t m = dds_type.find(middle);
  if (m == std::string::npos || m == 0 || dds_type.size() < m + middle.size() + 2 ||
      dds_type.back() != '_')
    return "";
  const std::string type = dds_type.substr(m + middle.size());
  return dds_type.substr(0, m) + "/msg/" + type.substr(0, type.size() - 1);
}

QosProfile DefaultQos() { return {}; }

QosProfile SensorDataQos() {
  QosProfile q;
  q.reliability = QosProfile::Reliability::kBestEffort;
  q.depth = 5;
  return q;
}

QosProfile LatchedQos() {
  QosProfile q;
  q.durability = QosProfile::Durability::kTransientLocal;
  q.depth = 1;
  return q;
}

int DomainIdFromEnvironment() {
  const char* env = std::getenv("ROS_DOMAIN_ID");
  if (!env || !*env) return 0;
  char* end = nullptr;
  errno = 0;
  const long v = std::strtol(env, &end, 10);
  if (errno != 0 || *end != '\0' || v < 0 || v > 232)
    throw Error(ErrorCode::kInvalidConfig,
                std::string("ROS_DOMAIN_ID='") + env + "': expected a domain id 0..232");
  return static_cast<int>(v);
}

}  // namespace limo::ros2
