// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The ROS 2 node's participant and loop: the inputs' types from DDS discovery, their readers
// (QoS as the publisher's or as configured), every sample taken as its CDR and decoded by the
// bag layer's decoders (as from a ROS 2 bag), handed to the roles; a waitset wakes the loop on
// data, at the latest every 50 ms for what is due (encoder waits, status, statistics).

#include "limo/ros2/node.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "limo/bag/messages.hpp"
#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "node_roles.hpp"

namespace limo::ros2 {

const char* ToString(InputReliability v) {
  switch (v) {
    case InputReliability::kAuto:
      return "auto";
    case InputReliability::kReliable:
      return "reliable";
    case InputReliability::kBestEffort:
      return "best_effort";
  }
  return "?";
}

const char* ToString(NodeRoles v) {
  switch (v) {
    case NodeRoles::kCalibrate:
      return "calibrate";
    case NodeRoles::kAssemble:
      return "assemble";
    case NodeRoles::kAll:
      return "all";
  }
  return "?";
}

namespace detail {

double SystemNow() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

double SteadyNow() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string NodeContext::Topic(const std::string& ros_topic) const {
  return DdsTopicName(ros_topic, settings.node_namespace);
}

namespace {

dds_entity_t CheckEntity(dds_entity_t e, const std::string& what) {
  if (e < 0) throw Error(ErrorCode::kIo, "DDS: cannot create " + what + ": " + dds_strretcode(-e));
  return e;
}

}  // namespace

dds_entity_t NodeContext::Writer(const dds_topic_descriptor_t* type,
                                 const std::string& ros_topic,
                                 const QosProfile& qos) const {
  const std::string dds_name = Topic(ros_topic);
  const dds_entity_t topic =
      CheckEntity(dds_create_topic(participant, type, dds_name.c_str(), nullptr, nullptr),
                  "the topic " + dds_name);
  const CycloneQos q(qos);
  return CheckEntity(dds_create_writer(participant, topic, q.get(), nullptr),
                     "a writer on " + dds_name);
}

dds_entity_t NodeContext::Reader(const dds_topic_descriptor_t* type,
                                 const std::string& ros_topic,
                                 const QosProfile& qos) const {
  const std::string dds_name = Topic(ros_topic);
  const dds_entity_t topic =
      CheckEntity(dds_create_topic(participant, type, dds_name.c_str(), nullptr, nullptr),
                  "the topic " + dds_name);
  const CycloneQos q(qos);
  return CheckEntity(dds_create_reader(participant, topic, q.get(), nullptr),
                     "a reader on " + dds_name);
}

void NodeContext::Log(NodeLogLevel level, const std::string& role, const std::string& line) const {
  if (log) log(level, "limo_ros2 " + role + ": " + line);
}

StampedTransform LidarTransform(const NodeSettings& s, const Rig& rig, double stamp_s) {
  StampedTransform t;
  t.stamp_s = stamp_s;
  t.parent = s.motor_frame;
  t.child = s.lidar_frame;
  t.transform.linear() = rig.extrinsic.Rotation();
  t.transform.translation() = rig.extrinsic.translation;
  return t;
}

}  // namespace detail

using detail::SteadyNow;
using detail::SystemNow;

namespace {

/// One input topic: unresolved until discovery shows a writer of a type limo reads.
struct Input {
  const char* what = "";  ///< "LiDAR" or "motor"
  std::string topic;      ///< fully qualified ROS 2 name
  InputReliability reliability = InputReliability::kAuto;
  int depth = 10;
  std::string type;  ///< resolved ROS 2 type (empty: not yet)
  dds_entity_t reader = 0;
  std::size_t samples = 0, errors = 0;
  std::vector<std::string> rejected;  ///< types seen on the topic that limo cannot read
  double next_error_log_s = 0.0;
};

/// Whether limo reads `type` on this input (and has its DDS type).
bool Readable(const Input& in, const std::string& type) {
  if (!DescriptorOf(type)) return false;
  if (std::string(in.what) == "LiDAR") return bag::LidarTypeOfRos2(type).has_value();
  return bag::MotorTypeOfRos2(type, "").has_value();
}

}  // namespace

struct Node::Impl {
  NodeRoles roles;
  NodeConfig config;
  Rig rig;
  detail::NodeContext context;
  Input lidar, motor;
  // Decoding (the loop's thread only)
  bag::LidarDecodeState lidar_state;
  std::optional<MotorMessageType> motor_type;
  bag::StampedIntLayout motor_layout;
  StampSource motor_stamp = StampSource::kReceive;
  std::unique_ptr<detail::CalibrateRole> calibrate;
  std::unique_ptr<detail::AssembleRole> assemble;
  dds_entity_t waitset = 0;
  std::vector<dds_entity_t> conditions;

  std::string RoleName() const { return ToString(roles); }
  void Log(NodeLogLevel level, const std::string& line) const {
    context.Log(level, RoleName(), line);
  }
  /// Polls discovery; creates the reader of each input whose type is now known.
  void Resolve();
  void Attach(dds_entity_t reader);
  void TakeLidar();
  void TakeMotor();
  /// Logs a decoding error at most every 5 s per input.
  void DecodeError(Input* in, const std::string& error);
};

void Node::Impl::Attach(dds_entity_t reader) {
  const dds_entity_t c = dds_create_readcondition(reader, DDS_ANY_STATE);
  if (c < 0) throw Error(ErrorCode::kIo, std::string("DDS: ") + dds_strretcode(-c));
  const dds_return_t rc = dds_waitset_attach(waitset, c, reader);
  if (rc != DDS_RETCODE_OK) throw Error(ErrorCode::kIo, std::string("DDS: ") + dds_strretcode(-rc));
  conditions.push_back(c);
}

void Node::Impl::Resolve() {
  const std::vector<DiscoveredWriter> writers = DiscoveredWriters(context.participant);
  for (Input* in : {&lidar, &motor}) {
    if (in->reader) continue;
    for (const DiscoveredWriter& w : writers) {
      if (w.topic != in->topic) continue;
      if (!Readable(*in, w.type)) {
        if (std::find(in->rejected.begin(), in->rejected.end(), w.type) == in->rejected.end()) {
          in->rejected.push_back(w.type);
          Log(NodeLogLevel::kError,
              in->topic + " is " + w.type + ", not a " + in->what +
                  " type limo reads (LiDAR: livox_ros_driver2/msg/CustomMsg, "
                  "sensor_msgs/msg/PointCloud2; motor: sensor_msgs/msg/JointState, "
                  "std_msgs/msg/String, Float64, Float32, limo_msgs/msg/StampedInt32)");
        }
        continue;
      }
      QosProfile qos;
      qos.depth = in->depth;
      qos.reliability = in->reliability == InputReliability::kAuto ? w.qos.reliability
                        : in->reliability == InputReliability::kReliable
                            ? QosProfile::Reliability::kReliable
                            : QosProfile::Reliability::kBestEffort;
      if (in == &motor) {
        motor_type = bag::MotorTypeOfRos2(w.type, "");
        motor_layout = bag::StampedIntLayoutOfRos2(w.type, "");
        const bool has_header = *motor_type == MotorMessageType::kJointState ||
                                *motor_type == MotorMessageType::kStampedInt;
        if (rig.motor_stream.stamp == StampSource::kHeader && !has_header) {
          throw Error(ErrorCode::kInvalidConfig,
                      "motor.stamp is header, but " + in->topic + " is " + w.type +
                          ", which has no header: use stamp receive (or auto)");
        }
        motor_stamp = rig.motor_stream.stamp == StampSource::kAuto
                          ? (has_header ? StampSource::kHeader : StampSource::kReceive)
                          : rig.motor_stream.stamp;
      }
      in->type = w.type;
      // The reader's topic name as given (relative names already resolved).
      in->reader = context.Reader(DescriptorOf(w.type), in->topic, qos);
      Attach(in->reader);
      std::string line =
          in->topic + " is " + w.type + " (" +
          (qos.reliability == QosProfile::Reliability::kReliable ? "reliable" : "best effort") +
          ", depth " + std::to_string(qos.depth);
      if (in == &motor) line += std::string(", ") + ToString(motor_stamp) + " stamps";
      Log(NodeLogLevel::kInfo, line + ")");
      break;
    }
  }
}

void Node::Impl::DecodeError(Input* in, const std::string& error) {
  ++in->errors;
  const double now = SteadyNow();
  if (now < in->next_error_log_s) return;
  in->next_error_log_s = now + 5.0;
  Log(NodeLogLevel::kError, in->topic + ": " + error);
}

void Node::Impl::TakeMotor() {
  if (!motor.reader) return;
  for (;;) {
    std::vector<SerializedSample> samples = TakeSerialized(motor.reader, 256);
    if (samples.empty()) break;
    const double received = SystemNow();
    for (const SerializedSample& s : samples) {
      ++motor.samples;
      MotorMessage m;
      try {
        bag::DecodeMotor(*motor_type,
                         motor_layout,
                         s.cdr.data(),
                         s.cdr.size(),
                         bag::MessageEncoding::kCdr,
                         rig.motor_stream.joint,
                         &m);
      } catch (const Error& e) {
        DecodeError(&motor, e.what());
        continue;
      }
      m.receive_s = received;
      if (calibrate) calibrate->OnMotor(m, motor_stamp);
      if (assemble) assemble->OnMotor(m, motor_stamp);
    }
  }
}

void Node::Impl::TakeLidar() {
  if (!lidar.reader) return;
  const LidarMessageType type = *bag::LidarTypeOfRos2(lidar.type);
  for (;;) {
    std::vector<SerializedSample> samples = TakeSerialized(lidar.reader, 8);
    if (samples.empty()) break;
    for (const SerializedSample& s : samples) {
      ++lidar.samples;
      const double received_steady = SteadyNow();
      LidarFrame frame;
      try {
        if (type == LidarMessageType::kLivoxCustom) {
          bag::DecodeLivoxCustom(s.cdr.data(),
                                 s.cdr.size(),
                                 bag::MessageEncoding::kCdr,
                                 rig.lidar,
                                 &lidar_state,
                                 &frame);
        } else {
          bag::DecodePointCloud2(s.cdr.data(),
                                 s.cdr.size(),
                                 bag::MessageEncoding::kCdr,
                                 rig.lidar,
                                 &lidar_state,
                                 &frame);
        }
      } catch (const Error& e) {
        DecodeError(&lidar, e.what());
        continue;
      }
      frame.receive_s = SystemNow();
      if (calibrate) calibrate->OnLidar(frame);
      if (assemble)
        assemble->OnLidar(std::move(frame), received_steady, SteadyNow() - received_steady);
    }
  }
}

Node::Node(NodeRoles roles,
           const NodeConfig& config,
           const Rig& rig,
           const CalibrationConfig& calibration,
           NodeLog log)
    : impl_(std::make_unique<Impl>()) {
  Validate(config);
  Validate(calibration);
  Impl& m = *impl_;
  m.roles = roles;
  m.config = config;
  m.rig = rig;
  const NodeSettings& s = config.node;
  m.context.settings = s;
  m.context.log = std::move(log);
  m.context.name = !s.name.empty()                  ? s.name
                   : roles == NodeRoles::kCalibrate ? "limo_calibrate"
                   : roles == NodeRoles::kAssemble  ? "limo_assemble"
                                                    : "limo";
  const int domain = s.domain_id >= 0 ? s.domain_id : DomainIdFromEnvironment();
  // Topics: the settings', else the rig's, else the drivers' defaults; resolved and checked now.
  const auto topic = [&](const std::string& set, const std::string& rig_topic, const char* def) {
    return FullyQualifiedName(!set.empty()         ? set
                              : !rig_topic.empty() ? rig_topic
                                                   : def,
                              s.node_namespace);
  };
  m.lidar.what = "LiDAR";
  m.lidar.topic = topic(s.lidar_topic, rig.lidar.topic, "/livox/lidar");
  m.lidar.reliability = s.lidar_reliability;
  m.lidar.depth = s.lidar_depth;
  m.motor.what = "motor";
  m.motor.topic = topic(s.motor_topic, rig.motor_stream.topic, "/rotorpos");
  m.motor.reliability = s.motor_reliability;
  m.motor.depth = s.motor_depth;
  // The participant: its name (DDS entity name, what discovery shows) and ROS 2's user data.
  dds_qos_t* qos = dds_create_qos();
  dds_qset_entity_name(qos, m.context.name.c_str());
  const std::string enclave = "enclave=/;";
  dds_qset_userdata(qos, enclave.data(), enclave.size());
  m.context.participant = dds_create_participant(static_cast<dds_domainid_t>(domain), qos, nullptr);
  dds_delete_qos(qos);
  if (m.context.participant < 0) {
    throw Error(ErrorCode::kIo,
                Format("DDS: cannot create a participant on domain %d: %s",
                       domain,
                       dds_strretcode(-m.context.participant)));
  }
  try {
    m.waitset = dds_create_waitset(m.context.participant);
    if (m.waitset < 0)
      throw Error(ErrorCode::kIo, std::string("DDS: ") + dds_strretcode(-m.waitset));
    if (roles != NodeRoles::kAssemble) {
      m.calibrate = std::make_unique<detail::CalibrateRole>(
          m.context, config.calibrate, rig, calibration, m.lidar.topic, m.motor.topic);
      m.Attach(m.calibrate->trigger_reader());
    }
    if (roles != NodeRoles::kCalibrate) {
      m.assemble = std::make_unique<detail::AssembleRole>(m.context,
                                                          config.assemble,
                                                          rig,
                                                          config.calibrate.result_topic,
                                                          m.lidar.topic,
                                                          m.motor.topic);
      if (m.assemble->calibration_reader()) m.Attach(m.assemble->calibration_reader());
    }
  } catch (...) {
    m.calibrate.reset();
    m.assemble.reset();
    dds_delete(m.context.participant);
    throw;
  }
  m.Log(NodeLogLevel::kInfo,
        Format("participant %s on DDS domain %d, namespace %s",
               m.context.name.c_str(),
               domain,
               s.node_namespace.c_str()));
}

Node::~Node() {
  // The worker (if calibrating) finishes first: it writes on the participant's writers.
  impl_->calibrate.reset();
  impl_->assemble.reset();
  dds_delete(impl_->context.participant);
}

int Node::domain_id() const {
  dds_domainid_t d = 0;
  dds_get_domainid(impl_->context.participant, &d);
  return static_cast<int>(d);
}

void Node::Run(const std::atomic<bool>& stop, double duration_s, int runs) {
  Impl& m = *impl_;
  const double start = SteadyNow();
  double next_discovery = start;
  double next_waiting_log = start + 5.0;
  while (!stop.load()) {
    double now = SteadyNow();
    if (duration_s > 0.0 && now - start >= duration_s) break;
    if (runs > 0 && m.calibrate && m.calibrate->finished() >= runs) break;
    if ((!m.lidar.reader || !m.motor.reader) && now >= next_discovery) {
      m.Resolve();
      next_discovery = now + m.config.node.discovery_period_s;
      if (now >= next_waiting_log) {
        next_waiting_log = now + 10.0;
        for (const Input* in : {&m.lidar, &m.motor}) {
          if (!in->reader)
            m.Log(NodeLogLevel::kWarn,
                  std::string("waiting for a publisher on ") + in->topic + " (" + in->what + ")");
        }
      }
    }
    const dds_return_t rc = dds_waitset_wait(m.waitset, nullptr, 0, DDS_MSECS(50));
    if (rc < 0) throw Error(ErrorCode::kIo, std::string("DDS: wait: ") + dds_strretcode(-rc));
    m.TakeMotor();
    m.TakeLidar();
    if (m.calibrate) m.calibrate->OnTrigger();
    if (m.assemble) m.assemble->OnCalibration();
    now = SteadyNow();
    if (m.calibrate) {
      m.calibrate->SetInputsSeen(m.lidar.samples, m.motor.samples);
      m.calibrate->Tick(now);
    }
    if (m.assemble) m.assemble->Tick(now);
  }
}

std::vector<std::string> Node::Summary() const {
  const Impl& m = *impl_;
  std::vector<std::string> lines;
  const std::string inputs =
      Format("received %zu LiDAR and %zu motor samples (%zu and %zu undecodable)",
             m.lidar.samples,
             m.motor.samples,
             m.lidar.errors,
             m.motor.errors);
  if (m.calibrate) lines.push_back("limo_ros2 calibrate: final: " + m.calibrate->Summary());
  if (m.assemble) lines.push_back("limo_ros2 assemble: final: " + m.assemble->Summary());
  lines.push_back("limo_ros2 " + m.RoleName() + ": final: " + inputs);
  return lines;
}

}  // namespace limo::ros2
