// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The node YAML of `limo_ros2` (sections node, calibrate, assemble; key = field of the structs
// in limo/ros2/node.hpp, defaults from their initialisers only): one table per struct, walked
// by the dump and the parse; unknown keys are errors that name the keys there are.

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <type_traits>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/ros2/node.hpp"

namespace limo::ros2 {
namespace {

template <class S, class T>
using IfIs = std::enable_if_t<std::is_same_v<std::remove_const_t<S>, T>>;

template <class V, class S>
IfIs<S, NodeSettings> Fields(V& v, S& s) {
  v("domain_id", s.domain_id, "DDS domain; -1: ROS_DOMAIN_ID, else 0");
  v("namespace", s.node_namespace, "relative topic names resolve here");
  v("name", s.name, "participant name; empty: limo_calibrate, limo_assemble or limo");
  v("lidar_topic", s.lidar_topic, "empty: the rig's lidar.topic, else /livox/lidar");
  v("motor_topic", s.motor_topic, "empty: the rig's motor.topic, else /rotorpos");
  v("lidar_reliability", s.lidar_reliability, "auto (as the publisher) | reliable | best_effort");
  v("lidar_depth", s.lidar_depth, "[frames] keep-last depth of the LiDAR reader");
  v("motor_reliability", s.motor_reliability, "auto | reliable | best_effort");
  v("motor_depth", s.motor_depth, "[samples] keep-last depth of the motor reader");
  v("motor_frame", s.motor_frame, "TF frame of the motor rotor");
  v("lidar_frame", s.lidar_frame, "TF frame of the LiDAR");
  v("discovery_period_s", s.discovery_period_s, "[s] discovery poll for unresolved inputs");
}

template <class V, class S>
IfIs<S, CalibrateRoleSettings> Fields(V& v, S& s) {
  v("output", s.output, "result YAML (relative: the working directory)");
  v("auto_start", s.auto_start, "calibrate once at start (else on the trigger only)");
  v("encoder_timeout_s", s.encoder_timeout_s, "[s] wait for the encoder after the points");
  v("min_rotation_deg", s.min_rotation_deg, "[deg] motor travel under the points, at least");
  v("encoder_margin_s", s.encoder_margin_s, "[s] encoder needed beyond the last point");
  v("result_topic", s.result_topic, "std_msgs/msg/String, latched: the result YAML");
  v("status_topic", s.status_topic, "diagnostic_msgs/msg/DiagnosticArray");
  v("trigger_topic", s.trigger_topic, "std_msgs/msg/Empty: calibrate again");
  v("status_period_s", s.status_period_s, "[s]");
}

template <class V, class S>
IfIs<S, AssembleRoleSettings> Fields(V& v, S& s) {
  v("topic", s.assembler.cloud.topic, "sensor_msgs/msg/PointCloud2 in the base frame");
  v("base_frame", s.assembler.cloud.frame_id, "frame of the clouds and of base -> motor");
  v("max_encoder_gap_s", s.assembler.cloud.max_encoder_gap_s, "[s] drop points in longer gaps");
  v("min_range_m", s.assembler.cloud.min_range_m, "[m] drop closer points (0: keep all)");
  v("max_range_m", s.assembler.cloud.max_range_m, "[m] drop farther points (0: keep all)");
  v("max_wait_s", s.assembler.max_wait_s, "[s] a frame waits at most this long for the encoder");
  v("motor_history_s", s.assembler.motor_history_s, "[s] encoder samples kept");
  v("output_reliability", s.output_qos.reliability, "reliable | best_effort");
  v("output_depth", s.output_qos.depth, "[frames] keep-last depth of the cloud writer");
  v("tf_rate_hz", s.tf_rate_hz, "[Hz] base -> motor at most this often (0: every sample)");
  v("publish_lidar_tf", s.publish_lidar_tf, "motor -> lidar of the calibration in use");
  v("follow_calibration", s.follow_calibration, "take up the results on result_topic");
  v("stats_period_s", s.stats_period_s, "[s] latency in the log (0: never)");
}

// Enum names.
bool FromString(const std::string& t, InputReliability* v) {
  for (InputReliability r :
       {InputReliability::kAuto, InputReliability::kReliable, InputReliability::kBestEffort}) {
    if (t == ToString(r)) {
      *v = r;
      return true;
    }
  }
  return false;
}
const char* ToString(QosProfile::Reliability r) {
  return r == QosProfile::Reliability::kReliable ? "reliable" : "best_effort";
}
bool FromString(const std::string& t, QosProfile::Reliability* v) {
  if (t == "reliable" || t == "best_effort") {
    *v =
        t == "reliable" ? QosProfile::Reliability::kReliable : QosProfile::Reliability::kBestEffort;
    return true;
  }
  return false;
}
const char* Choices(const InputReliability*) { return "auto, reliable or best_effort"; }
const char* Choices(const QosProfile::Reliability*) { return "reliable or best_effort"; }

/// Writes `key: value  # comment` lines.
class Dumper {
 public:
  explicit Dumper(std::string* out) : out_(out) {}
  template <class T>
  void operator()(const std::string& key, const T& value, const char* comment) {
    std::string text;
    if constexpr (std::is_same_v<T, bool>) {
      text = value ? "true" : "false";
    } else if constexpr (std::is_enum_v<T>) {
      text = ToString(value);
    } else if constexpr (std::is_integral_v<T>) {
      text = std::to_string(value);
    } else if constexpr (std::is_floating_point_v<T>) {
      text = Format("%.17g", value);
      if (text.find_first_of(".e") == std::string::npos) text += ".0";
    } else {
      text = "\"" + value + "\"";
    }
    const std::string line = "  " + key + ": " + text;
    *out_ +=
        line + std::string(line.size() < 40 ? 40 - line.size() : 1, ' ') + "# " + comment + "\n";
  }

 private:
  std::string* out_;
};

/// Reads the keys of one section into a struct.
class Parser {
 public:
  Parser(const YAML::Node& section, std::string path, std::string source)
      : node_(section), path_(std::move(path)), source_(std::move(source)) {}
  template <class T>
  void operator()(const std::string& key, T& value, const char* /*comment*/) {
    keys_.insert(key);
    const YAML::Node n = node_[key];
    if (!n) return;
    const std::string where = source_ + ": " + path_ + "." + key + AtLine(n);
    if (!n.IsScalar()) throw Error(ErrorCode::kInvalidConfig, where + ": expected a value");
    const std::string text = n.Scalar();
    try {
      if constexpr (std::is_same_v<T, bool>) {
        value = n.as<bool>();
      } else if constexpr (std::is_enum_v<T>) {
        if (!FromString(text, &value))
          throw Error(ErrorCode::kInvalidConfig,
                      where + ": '" + text + "' is not " + Choices(&value));
      } else if constexpr (std::is_integral_v<T>) {
        value = n.as<T>();
      } else if constexpr (std::is_floating_point_v<T>) {
        value = n.as<T>();
      } else {
        value = text;
      }
    } catch (const YAML::Exception&) {
      throw Error(ErrorCode::kInvalidConfig, where + ": '" + text + "' is not a valid value");
    }
  }
  /// Throws for a key the struct does not have.
  void CheckKeys() const {
    for (const auto& kv : node_) {
      const std::string key = kv.first.Scalar();
      if (keys_.count(key)) continue;
      std::string known;
      for (const std::string& k : keys_) known += (known.empty() ? "" : ", ") + k;
      throw Error(ErrorCode::kInvalidConfig,
                  source_ + ": unknown key '" + path_ + "." + key + "'" + AtLine(kv.first) + " (" +
                      path_ + " has: " + known + ")");
    }
  }
  static std::string AtLine(const YAML::Node& n) {
    return n.Mark().line >= 0 ? " at line " + std::to_string(n.Mark().line + 1) : "";
  }

 private:
  YAML::Node node_;
  std::string path_, source_;
  std::set<std::string> keys_;
};

template <class S>
void ParseSection(const YAML::Node& root, const char* name, const std::string& source, S* s) {
  const YAML::Node n = root[name];
  if (!n || n.IsNull()) return;
  if (!n.IsMap())
    throw Error(ErrorCode::kInvalidConfig,
                source + ": '" + name + "'" + Parser::AtLine(n) + " must be a map");
  Parser p(n, name, source);
  Fields(p, *s);
  p.CheckKeys();
}

template <class S>
void DumpSection(const char* name, const S& s, std::string* out) {
  *out += std::string(name) + ":\n";
  Dumper d(out);
  Fields(d, s);
}

bool ValidName(const std::string& topic, const std::string& ns) {
  try {
    DdsTopicName(topic, ns);
    return true;
  } catch (const Error&) {
    return false;
  }
}

}  // namespace

NodeConfig ParseNodeConfig(const std::string& text,
                           const std::string& source,
                           const NodeConfig& base) {
  NodeConfig c = base;
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::kParse, source + ": not YAML: " + e.what());
  }
  if (root.IsNull()) return c;
  if (!root.IsMap()) throw Error(ErrorCode::kInvalidConfig, source + ": expected a map");
  for (const auto& kv : root) {
    const std::string key = kv.first.Scalar();
    if (key != "node" && key != "calibrate" && key != "assemble")
      throw Error(ErrorCode::kInvalidConfig,
                  source + ": unknown section '" + key + "'" + Parser::AtLine(kv.first) +
                      " (there are node, calibrate, assemble)");
  }
  ParseSection(root, "node", source, &c.node);
  ParseSection(root, "calibrate", source, &c.calibrate);
  ParseSection(root, "assemble", source, &c.assemble);
  Validate(c);
  return c;
}

NodeConfig ParseNodeConfig(const std::string& text, const std::string& source) {
  const NodeConfig defaults;
  return ParseNodeConfig(text, source, defaults);
}

NodeConfig LoadNodeConfig(const std::string& path) {
  const NodeConfig defaults;
  return LoadNodeConfig(path, defaults);
}

NodeConfig LoadNodeConfig(const std::string& path, const NodeConfig& base) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCode::kIo, "cannot read the node config " + path);
  std::stringstream ss;
  ss << in.rdbuf();
  return ParseNodeConfig(ss.str(), path, base);
}

std::string DumpNodeConfig(const NodeConfig& c) {
  std::string out = "# limo_ros2 node settings (limo_ros2 --node-config); every key optional\n";
  DumpSection("node", c.node, &out);
  DumpSection("calibrate", c.calibrate, &out);
  DumpSection("assemble", c.assemble, &out);
  return out;
}

void Validate(const NodeConfig& c) {
  const auto fail = [](const std::string& what) { throw Error(ErrorCode::kInvalidConfig, what); };
  const NodeSettings& n = c.node;
  if (n.domain_id < -1 || n.domain_id > 232)
    fail(Format("node.domain_id must be -1 (ROS_DOMAIN_ID) or 0..232, got %d", n.domain_id));
  if (n.node_namespace.empty() || n.node_namespace[0] != '/' || !ValidName("x", n.node_namespace))
    fail("node.namespace must be an absolute ROS 2 name such as / or /robot1, got '" +
         n.node_namespace + "'");
  for (const auto& [key, topic] :
       {std::pair<const char*, const std::string&>{"node.lidar_topic", n.lidar_topic},
        {"node.motor_topic", n.motor_topic},
        {"calibrate.result_topic", c.calibrate.result_topic},
        {"calibrate.status_topic", c.calibrate.status_topic},
        {"calibrate.trigger_topic", c.calibrate.trigger_topic},
        {"assemble.topic", c.assemble.assembler.cloud.topic}}) {
    if (topic.empty() &&
        (std::string(key) == "node.lidar_topic" || std::string(key) == "node.motor_topic"))
      continue;  // the rig's or the default
    try {
      DdsTopicName(topic, n.node_namespace);
    } catch (const Error& e) {
      fail(std::string(key) + ": " + e.what());
    }
  }
  if (n.lidar_depth < 1 || n.motor_depth < 1 || c.assemble.output_qos.depth < 1)
    fail("node.lidar_depth, node.motor_depth and assemble.output_depth must be >= 1");
  if (n.motor_frame.empty() || n.lidar_frame.empty() || c.assemble.assembler.cloud.frame_id.empty())
    fail("node.motor_frame, node.lidar_frame and assemble.base_frame must not be empty");
  const auto positive = [&](const char* key, double v) {
    if (!(v > 0.0) || !std::isfinite(v)) fail(Format("%s must be > 0, got %g", key, v));
  };
  const auto non_negative = [&](const char* key, double v) {
    if (!(v >= 0.0) || !std::isfinite(v)) fail(Format("%s must be >= 0, got %g", key, v));
  };
  positive("node.discovery_period_s", n.discovery_period_s);
  non_negative("calibrate.encoder_timeout_s", c.calibrate.encoder_timeout_s);
  non_negative("calibrate.min_rotation_deg", c.calibrate.min_rotation_deg);
  non_negative("calibrate.encoder_margin_s", c.calibrate.encoder_margin_s);
  positive("calibrate.status_period_s", c.calibrate.status_period_s);
  if (c.calibrate.output.empty()) fail("calibrate.output must not be empty");
  positive("assemble.max_encoder_gap_s", c.assemble.assembler.cloud.max_encoder_gap_s);
  non_negative("assemble.min_range_m", c.assemble.assembler.cloud.min_range_m);
  non_negative("assemble.max_range_m", c.assemble.assembler.cloud.max_range_m);
  positive("assemble.max_wait_s", c.assemble.assembler.max_wait_s);
  positive("assemble.motor_history_s", c.assemble.assembler.motor_history_s);
  non_negative("assemble.tf_rate_hz", c.assemble.tf_rate_hz);
  non_negative("assemble.stats_period_s", c.assemble.stats_period_s);
}

}  // namespace limo::ros2
