// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// limo_ros2_peer: the independent test peer of the ROS 2 node limo_ros2 (issue 14), on the other
// DDS implementation: Fast DDS (ROS 2's default RMW) with the message types fastddsgen generates
// from ros2/idl, where the node runs on Cyclone DDS. It knows ROS 2's conventions by itself (the
// ROS 2 design article "Topic and Service name mapping to DDS": topic /x is the DDS topic rt/x,
// type pkg/msg/T is pkg::msg::dds_::T_; rmw's QoS profiles) and shares no DDS code with the
// node.
//
//   play   plays a ROS 2 bag (limo simulate --bag x.mcap) to the node as a ROS 2 driver would
//          (its LiDAR and motor topics, typed, ROS 2 names and QoS), paced at the bag's log
//          times, and records what the node publishes on /limo/points, /tf, /tf_static,
//          /limo/calibration and /limo/status into an MCAP bag; optionally triggers a second
//          calibration (/limo/trigger) and writes what Fast DDS discovery reports of the other
//          participants (names, writers, readers: DDS topic and type names, reliability,
//          durability).
//   check  compares such a recording with the CLI's outputs on the same bag (limo calibrate
//          --bag, limo assemble --out-bag with each rig the node used) and the discovery file
//          with ROS 2's conventions, as ros/test/check_ros_run.py does for ROS 1: one ok/FAIL
//          line per check, exit 0 only when all hold.
//
// Usage: limo_ros2_peer play --bag IN.mcap --domain N --record OUT.mcap [--rate 1]
//          [--linger S] [--results R] [--trigger-after K] [--subscribers N] [--timeout S]
//          [--discovery OUT.yaml] [--lidar-depth 10] [--motor-depth 100]
//        limo_ros2_peer check --dir DIR --runs R [--roles all|split] [--dump-results]

#include <yaml-cpp/yaml.h>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <Eigen/Geometry>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fstream>
#include <functional>
#include <iostream>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "fastdds/diagnostic_msgsPubSubTypes.h"
#include "fastdds/limo_msgsPubSubTypes.h"
#include "fastdds/livox_ros_driver2PubSubTypes.h"
#include "fastdds/sensor_msgsPubSubTypes.h"
#include "fastdds/std_msgsPubSubTypes.h"
#include "fastdds/tf2_msgsPubSubTypes.h"
#include "limo/bag/messages.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/bag/storage.hpp"
#include "limo/core/error.hpp"

namespace {

namespace fdds = eprosima::fastdds::dds;
namespace rtps = eprosima::fastrtps::rtps;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------------------------
// ROS 2's conventions, written here from the design article (not taken from the node's code).

// ROS 2 topic "/x/y" -> DDS topic "rt/x/y".
std::string DdsTopic(const std::string& ros_topic) {
  return "rt" + (ros_topic.empty() || ros_topic[0] != '/' ? "/" + ros_topic : ros_topic);
}

// ROS 2 type "pkg/msg/T" -> DDS type "pkg::msg::dds_::T_".
std::string DdsType(const std::string& ros_type) {
  const std::size_t a = ros_type.find('/');
  const std::size_t b = ros_type.rfind('/');
  if (a == std::string::npos || a == b) return "";
  return ros_type.substr(0, a) + "::" + ros_type.substr(a + 1, b - a - 1) +
         "::dds_::" + ros_type.substr(b + 1) + "_";
}

// The fastddsgen type of a ROS 2 message type (nullptr: not one the peer knows).
fdds::TopicDataType* MakeType(const std::string& ros_type) {
  if (ros_type == "livox_ros_driver2/msg/CustomMsg")
    return new livox_ros_driver2::msg::dds_::CustomMsg_PubSubType();
  if (ros_type == "sensor_msgs/msg/PointCloud2")
    return new sensor_msgs::msg::dds_::PointCloud2_PubSubType();
  if (ros_type == "sensor_msgs/msg/JointState")
    return new sensor_msgs::msg::dds_::JointState_PubSubType();
  if (ros_type == "std_msgs/msg/String") return new std_msgs::msg::dds_::String_PubSubType();
  if (ros_type == "std_msgs/msg/Float64") return new std_msgs::msg::dds_::Float64_PubSubType();
  if (ros_type == "std_msgs/msg/Float32") return new std_msgs::msg::dds_::Float32_PubSubType();
  if (ros_type == "std_msgs/msg/Empty") return new std_msgs::msg::dds_::Empty_PubSubType();
  if (ros_type == "limo_msgs/msg/StampedInt32")
    return new limo_msgs::msg::dds_::StampedInt32_PubSubType();
  if (ros_type == "tf2_msgs/msg/TFMessage") return new tf2_msgs::msg::dds_::TFMessage_PubSubType();
  if (ros_type == "diagnostic_msgs/msg/DiagnosticArray")
    return new diagnostic_msgs::msg::dds_::DiagnosticArray_PubSubType();
  return nullptr;
}

// The QoS of one endpoint.
struct Qos {
  bool reliable = true;
  bool transient_local = false;
  int depth = 10;  // 0: keep all
};

// Deserializes CDR bytes (with their encapsulation header) into a fastddsgen sample.
bool FromCdr(fdds::TopicDataType* type, const std::uint8_t* data, std::size_t size, void* sample) {
  rtps::SerializedPayload_t payload(static_cast<std::uint32_t>(size));
  std::memcpy(payload.data, data, size);
  payload.length = static_cast<std::uint32_t>(size);
  return type->deserialize(&payload, sample);
}

// Serializes a fastddsgen sample to CDR bytes (with the encapsulation header).
std::vector<std::uint8_t> ToCdr(fdds::TopicDataType* type, void* sample) {
  const std::uint32_t size = type->getSerializedSizeProvider(sample)();
  rtps::SerializedPayload_t payload(size);
  if (!type->serialize(sample, &payload)) return {};
  return std::vector<std::uint8_t>(payload.data, payload.data + payload.length);
}

// A typed message from recorded bytes; false when they do not decode.
template <class Msg, class PubSub>
bool Decode(const std::uint8_t* data, std::size_t size, Msg* out) {
  PubSub type;
  return FromCdr(&type, data, size, out);
}

std::int64_t NowNs() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(
             std::chrono::system_clock::now().time_since_epoch())
      .count();
}

const char* ReliabilityName(bool reliable) { return reliable ? "reliable" : "best_effort"; }
const char* DurabilityName(fdds::DurabilityQosPolicyKind k) {
  switch (k) {
    case fdds::VOLATILE_DURABILITY_QOS:
      return "volatile";
    case fdds::TRANSIENT_LOCAL_DURABILITY_QOS:
      return "transient_local";
    case fdds::TRANSIENT_DURABILITY_QOS:
      return "transient";
    default:
      return "persistent";
  }
}

std::string Quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

// ---------------------------------------------------------------------------------------------
// What Fast DDS discovery reports of the other participants.

class Discovery : public fdds::DomainParticipantListener {
 public:
  struct Endpoint {
    std::string topic, type, reliability, durability;
  };
  struct Participant {
    std::string name, vendor;
    std::vector<std::string> locators;  // unicast and multicast, metatraffic and user data
    std::vector<Endpoint> writers, readers;
  };

  // DATA_ON_READERS goes to the participant's listener before DATA_AVAILABLE to the readers'
  // (DDS 1.4 2.2.4.4.1): hand it on to them.
  void on_data_on_readers(fdds::Subscriber* subscriber) override {
    subscriber->notify_datareaders();
  }
  void on_participant_discovery(fdds::DomainParticipant*,
                                rtps::ParticipantDiscoveryInfo&& info) override {
    if (info.status != rtps::ParticipantDiscoveryInfo::DISCOVERED_PARTICIPANT) return;
    std::lock_guard<std::mutex> lock(mutex_);
    Participant& p = participants_[Key(info.info.m_guid.guidPrefix)];
    p.name = info.info.m_participantName.to_string();
    char vendor[16];
    std::snprintf(vendor,
                  sizeof vendor,
                  "0x%02x%02x",
                  static_cast<unsigned>(info.info.m_VendorId[0]),
                  static_cast<unsigned>(info.info.m_VendorId[1]));
    p.vendor = vendor;
    p.locators.clear();
    for (const rtps::RemoteLocatorList* list :
         {&info.info.metatraffic_locators, &info.info.default_locators}) {
      for (const rtps::Locator_t& l : list->unicast)
        p.locators.push_back(rtps::IPLocator::ip_to_string(l) + ":" + std::to_string(l.port));
      for (const rtps::Locator_t& l : list->multicast)
        p.locators.push_back(rtps::IPLocator::ip_to_string(l) + ":" + std::to_string(l.port));
    }
  }
  void on_publisher_discovery(fdds::DomainParticipant*, rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard<std::mutex> lock(mutex_);
    participants_[Key(info.info.guid().guidPrefix)].writers.push_back(
        {info.info.topicName().to_string(),
         info.info.typeName().to_string(),
         ReliabilityName(info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS),
         DurabilityName(info.info.m_qos.m_durability.kind)});
  }
  void on_subscriber_discovery(fdds::DomainParticipant*,
                               rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    std::lock_guard<std::mutex> lock(mutex_);
    participants_[Key(info.info.guid().guidPrefix)].readers.push_back(
        {info.info.topicName().to_string(),
         info.info.typeName().to_string(),
         ReliabilityName(info.info.m_qos.m_reliability.kind == fdds::RELIABLE_RELIABILITY_QOS),
         DurabilityName(info.info.m_qos.m_durability.kind)});
  }

  // As YAML, leaving out the participant with the guid prefix `self`.
  std::string Yaml(const std::string& self) {
    std::lock_guard<std::mutex> lock(mutex_);
    std::ostringstream out;
    out << "# What Fast DDS discovery (SPDP / SEDP) reported of the other participants\n"
           "participants:\n";
    for (const auto& [key, p] : participants_) {
      if (key == self) continue;
      out << "  - name: " << Quoted(p.name) << "\n    guid_prefix: " << key
          << "\n    vendor_id: " << Quoted(p.vendor) << "\n    locators: [";
      for (std::size_t i = 0; i < p.locators.size(); ++i)
        out << (i ? ", " : "") << Quoted(p.locators[i]);
      out << "]\n";
      for (const auto& [what, list] :
           {std::make_pair("writers", &p.writers), std::make_pair("readers", &p.readers)}) {
        out << "    " << what << ":" << (list->empty() ? " []" : "") << "\n";
        for (const Endpoint& e : *list) {
          out << "      - {topic: " << Quoted(e.topic) << ", type: " << Quoted(e.type)
              << ", reliability: " << e.reliability << ", durability: " << e.durability << "}\n";
        }
      }
    }
    return out.str();
  }

  static std::string Key(const rtps::GuidPrefix_t& prefix) {
    std::string s;
    char b[4];
    for (unsigned char c : prefix.value) {
      std::snprintf(b, sizeof b, "%02x", static_cast<unsigned>(c));
      s += b;
    }
    return s;
  }

 private:
  std::mutex mutex_;
  std::map<std::string, Participant> participants_;
};

// ---------------------------------------------------------------------------------------------
// The peer's participant: UDPv4 on loopback only, with unicast discovery to 127.0.0.1 (the
// loopback interface has no multicast).

class Peer {
 public:
  Peer(int domain, Discovery* discovery) {
    fdds::DomainParticipantQos pqos = fdds::PARTICIPANT_QOS_DEFAULT;
    pqos.name("limo_ros2_peer");
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    udp->interfaceWhiteList.push_back("127.0.0.1");
    udp->sendBufferSize = 4u << 20;
    udp->receiveBufferSize = 4u << 20;
    udp->maxInitialPeersRange = 20;
    pqos.transport().user_transports.push_back(udp);
    pqos.transport().use_builtin_transports = false;
    rtps::Locator_t peer;
    rtps::IPLocator::setIPv4(peer, 127, 0, 0, 1);
    pqos.wire_protocol().builtin.initialPeersList.push_back(peer);
    participant_ = fdds::DomainParticipantFactory::get_instance()->create_participant(
        static_cast<fdds::DomainId_t>(domain), pqos, discovery);
    if (participant_ == nullptr) throw std::runtime_error("cannot create the Fast DDS participant");
    publisher_ = participant_->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    subscriber_ = participant_->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  ~Peer() { Close(); }
  void Close() {
    if (participant_ == nullptr) return;
    participant_->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant_);
    participant_ = nullptr;
  }
  std::string GuidPrefix() const { return Discovery::Key(participant_->guid().guidPrefix); }

  // The registered type of `ros_type` (owned by the participant's TypeSupport).
  fdds::TopicDataType* Type(const std::string& ros_type) {
    auto it = types_.find(ros_type);
    if (it == types_.end()) {
      fdds::TopicDataType* t = MakeType(ros_type);
      if (t == nullptr) throw std::runtime_error("no Fast DDS type for " + ros_type);
      fdds::TypeSupport support(t);
      if (support.get_type_name() != DdsType(ros_type))
        throw std::runtime_error("fastddsgen named " + ros_type + " " + support.get_type_name());
      support.register_type(participant_);
      it = types_.emplace(ros_type, support).first;
    }
    return it->second.get();
  }
  fdds::Topic* Topic(const std::string& ros_topic, const std::string& ros_type) {
    const std::string name = DdsTopic(ros_topic);
    auto it = topics_.find(name);
    if (it != topics_.end()) return it->second;
    Type(ros_type);
    fdds::Topic* t = participant_->create_topic(name, DdsType(ros_type), fdds::TOPIC_QOS_DEFAULT);
    if (t == nullptr) throw std::runtime_error("cannot create the topic " + name);
    topics_[name] = t;
    return t;
  }
  fdds::DataWriter* Writer(const std::string& ros_topic, const std::string& ros_type, Qos q) {
    fdds::DataWriterQos wq = fdds::DATAWRITER_QOS_DEFAULT;
    Apply(q, &wq.reliability(), &wq.durability(), &wq.history());
    fdds::DataWriter* w = publisher_->create_datawriter(Topic(ros_topic, ros_type), wq);
    if (w == nullptr) throw std::runtime_error("cannot create a writer on " + ros_topic);
    return w;
  }
  fdds::DataReader* Reader(const std::string& ros_topic,
                           const std::string& ros_type,
                           Qos q,
                           fdds::DataReaderListener* listener) {
    fdds::DataReaderQos rq = fdds::DATAREADER_QOS_DEFAULT;
    Apply(q, &rq.reliability(), &rq.durability(), &rq.history());
    fdds::DataReader* r = subscriber_->create_datareader(Topic(ros_topic, ros_type), rq, listener);
    if (r == nullptr) throw std::runtime_error("cannot create a reader on " + ros_topic);
    return r;
  }

 private:
  static void Apply(const Qos& q,
                    fdds::ReliabilityQosPolicy* r,
                    fdds::DurabilityQosPolicy* d,
                    fdds::HistoryQosPolicy* h) {
    r->kind = q.reliable ? fdds::RELIABLE_RELIABILITY_QOS : fdds::BEST_EFFORT_RELIABILITY_QOS;
    d->kind =
        q.transient_local ? fdds::TRANSIENT_LOCAL_DURABILITY_QOS : fdds::VOLATILE_DURABILITY_QOS;
    if (q.depth > 0) {
      h->kind = fdds::KEEP_LAST_HISTORY_QOS;
      h->depth = q.depth;
    } else {
      h->kind = fdds::KEEP_ALL_HISTORY_QOS;
    }
  }
  fdds::DomainParticipant* participant_ = nullptr;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, fdds::TypeSupport> types_;
  std::map<std::string, fdds::Topic*> topics_;
};

// Records every sample of the readers into one bag, with the receive time as log time.
class Recorder {
 public:
  explicit Recorder(const std::string& path)
      : sink_(limo::bag::OpenMessageSink(path, limo::bag::StorageFormat::kMcap, [] {
          limo::bag::SinkOptions o;
          o.rosbag2_directory = false;
          return o;
        }())) {}

  class Topic : public fdds::DataReaderListener {
   public:
    Topic(Recorder* recorder, std::size_t id, fdds::TopicDataType* type, std::string name)
        : recorder_(recorder), id_(id), type_(type), name_(std::move(name)) {}
    void on_data_available(fdds::DataReader* r) override {
      void* sample = type_->createData();
      fdds::SampleInfo info;
      while (r->take_next_sample(sample, &info) == ReturnCode_t::RETCODE_OK) {
        if (!info.valid_data) continue;
        const std::vector<std::uint8_t> bytes = ToCdr(type_, sample);
        recorder_->Write(id_, bytes);
        ++received;
      }
      type_->deleteData(sample);
    }
    void set_type(fdds::TopicDataType* type) { type_ = type; }
    const std::string& name() const { return name_; }
    std::atomic<int> received{0};
    fdds::DataReader* reader = nullptr;

   private:
    Recorder* recorder_;
    std::size_t id_;
    fdds::TopicDataType* type_;
    std::string name_;
  };

  Topic* Add(const std::string& name, const std::string& ros_type, const char* definition) {
    limo::bag::StoredTopic t;
    t.name = name;
    t.type = ros_type;
    t.encoding = limo::bag::MessageEncoding::kCdr;
    if (definition != nullptr) t.definition = definition;
    std::lock_guard<std::mutex> lock(mutex_);
    const std::size_t id = sink_->AddTopic(t);
    topics_.push_back(std::make_unique<Topic>(this, id, nullptr, name));
    return topics_.back().get();
  }
  void Write(std::size_t id, const std::vector<std::uint8_t>& bytes) {
    const std::int64_t now = NowNs();
    {
      std::lock_guard<std::mutex> lock(mutex_);
      if (!finished_) sink_->Write(id, now, now, bytes.data(), bytes.size());
    }
    changed_.notify_all();
  }
  void Finish() {
    std::lock_guard<std::mutex> lock(mutex_);
    finished_ = true;
    sink_->Finish();
  }
  // Waits until `done()` holds or `deadline` passes (checked at each sample and every 50 ms).
  bool WaitUntil(const std::function<bool()>& done, Clock::time_point deadline) {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!done()) {
      if (Clock::now() >= deadline) return false;
      changed_.wait_for(lock, std::chrono::milliseconds(50));
    }
    return true;
  }

 private:
  std::mutex mutex_;
  std::condition_variable changed_;
  std::unique_ptr<limo::bag::MessageSink> sink_;
  std::vector<std::unique_ptr<Topic>> topics_;
  bool finished_ = false;
};

// How many readers a writer has matched (polled: a listener set after creation misses the
// matches made before it).
int Matched(fdds::DataWriter* w) {
  fdds::PublicationMatchedStatus status;
  if (w == nullptr || w->get_publication_matched_status(status) != ReturnCode_t::RETCODE_OK)
    return 0;
  return status.current_count;
}
// How many writers a reader has matched.
int Matched(fdds::DataReader* r) {
  fdds::SubscriptionMatchedStatus status;
  if (r == nullptr || r->get_subscription_matched_status(status) != ReturnCode_t::RETCODE_OK)
    return 0;
  return status.current_count;
}

// ---------------------------------------------------------------------------------------------
// Arguments: --name value pairs after the subcommand.

class Args {
 public:
  Args(int argc, char** argv, const std::set<std::string>& flags) {
    for (int i = 2; i < argc; ++i) {
      const std::string a = argv[i];
      if (a.rfind("--", 0) != 0) throw std::runtime_error("unexpected argument " + a);
      if (flags.count(a) != 0) {
        values_[a] = "1";
      } else if (i + 1 < argc) {
        values_[a] = argv[++i];
      } else {
        throw std::runtime_error(a + " needs a value");
      }
    }
  }
  std::string Get(const std::string& name, const std::string& fallback = "") const {
    auto it = values_.find(name);
    return it == values_.end() ? fallback : it->second;
  }
  std::string Required(const std::string& name) const {
    auto it = values_.find(name);
    if (it == values_.end()) throw std::runtime_error(name + " is required");
    return it->second;
  }
  double Number(const std::string& name, double fallback) const {
    auto it = values_.find(name);
    return it == values_.end() ? fallback : std::stod(it->second);
  }
  bool Has(const std::string& name) const { return values_.count(name) != 0; }

 private:
  std::map<std::string, std::string> values_;
};

// The LiDAR and motor topics of a ROS 2 bag (indices into source.topics(); -1: none).
void FindInputs(const limo::bag::MessageSource& source, int* lidar, int* motor) {
  *lidar = *motor = -1;
  const auto& topics = source.topics();
  for (std::size_t i = 0; i < topics.size(); ++i) {
    if (*lidar < 0 && limo::bag::LidarTypeOfRos2(topics[i].type, topics[i].definition))
      *lidar = static_cast<int>(i);
    else if (*motor < 0 && limo::bag::MotorTypeOfRos2(topics[i].type, topics[i].definition))
      *motor = static_cast<int>(i);
  }
}

// The topics the node publishes, with the QoS the peer reads them with.
struct Output {
  const char* topic;
  const char* type;
  Qos qos;
  const char* definition;
};
std::vector<Output> NodeOutputs() {
  return {
      {"/limo/points",
       "sensor_msgs/msg/PointCloud2",
       {true, false, 0},
       limo::bag::kPointCloud2Type.ros2_definition},
      {"/tf", "tf2_msgs/msg/TFMessage", {true, false, 0}, nullptr},
      {"/tf_static", "tf2_msgs/msg/TFMessage", {true, true, 1}, nullptr},
      {"/limo/calibration",
       "std_msgs/msg/String",
       {true, true, 1},
       limo::bag::kStringType.ros2_definition},
      {"/limo/status", "diagnostic_msgs/msg/DiagnosticArray", {true, false, 0}, nullptr},
  };
}

int Play(const Args& args) {
  const std::string bag_path = args.Required("--bag");
  const int domain = static_cast<int>(args.Number("--domain", 0));
  const double rate = args.Number("--rate", 1.0);
  const double linger = args.Number("--linger", 3.0);
  const int want_results = static_cast<int>(args.Number("--results", 0));
  const int trigger_after = static_cast<int>(args.Number("--trigger-after", 0));
  const int subscribers = static_cast<int>(args.Number("--subscribers", 1));
  const double timeout = args.Number("--timeout", 120.0);
  const Clock::time_point deadline =
      Clock::now() + std::chrono::milliseconds(static_cast<std::int64_t>(timeout * 1e3));
  if (!(rate > 0.0)) throw std::runtime_error("--rate must be > 0");

  const std::unique_ptr<limo::bag::MessageSource> source = limo::bag::OpenMessageSource(bag_path);
  int lidar = -1, motor = -1;
  FindInputs(*source, &lidar, &motor);
  if (lidar < 0 || motor < 0) throw std::runtime_error(bag_path + ": no LiDAR or motor topic");
  const limo::bag::StoredTopic& lt = source->topics()[static_cast<std::size_t>(lidar)];
  const limo::bag::StoredTopic& mt = source->topics()[static_cast<std::size_t>(motor)];

  // The messages, in log-time order, as the bag stores them.
  struct Stored {
    bool is_lidar;
    std::int64_t log_ns;
    std::vector<std::uint8_t> cdr;
  };
  std::vector<Stored> messages;
  source->Read({static_cast<std::size_t>(lidar), static_cast<std::size_t>(motor)},
               std::numeric_limits<std::int64_t>::min(),
               std::numeric_limits<std::int64_t>::max(),
               [&](const limo::bag::StoredMessage& m) {
                 messages.push_back({m.topic == static_cast<std::size_t>(lidar),
                                     m.log_ns,
                                     std::vector<std::uint8_t>(m.data, m.data + m.size)});
                 return true;
               });
  if (messages.empty()) throw std::runtime_error(bag_path + ": no messages");

  Discovery discovery;
  Recorder recorder(args.Required("--record"));
  Peer peer(domain, &discovery);
  std::cout << "limo_ros2_peer: participant limo_ros2_peer on domain " << domain << ": " << lt.name
            << " (" << lt.type << "), " << mt.name << " (" << mt.type << "), " << messages.size()
            << " messages" << std::endl;

  // The node's outputs, recorded.
  std::vector<Recorder::Topic*> inputs;
  Recorder::Topic* calibration = nullptr;
  for (const Output& o : NodeOutputs()) {
    Recorder::Topic* t = recorder.Add(o.topic, o.type, o.definition);
    t->set_type(peer.Type(o.type));
    t->reader = peer.Reader(o.topic, o.type, o.qos, t);
    inputs.push_back(t);
    if (std::string(o.topic) == "/limo/calibration") calibration = t;
  }
  // The driver's side: the Livox ROS 2 driver publishes with the default profile (reliable,
  // keep last 10); the motor reliable, keep last 100.
  const int lidar_depth = static_cast<int>(args.Number("--lidar-depth", 10));
  const int motor_depth = static_cast<int>(args.Number("--motor-depth", 100));
  fdds::DataWriter* lidar_writer = peer.Writer(lt.name, lt.type, {true, false, lidar_depth});
  fdds::DataWriter* motor_writer = peer.Writer(mt.name, mt.type, {true, false, motor_depth});
  fdds::DataWriter* trigger_writer =
      trigger_after > 0 ? peer.Writer("/limo/trigger", "std_msgs/msg/Empty", {true, false, 10})
                        : nullptr;

  // Everyone matched: the node's readers of both inputs (and of the trigger), its writers of
  // all five outputs.
  auto matched = [&] {
    bool ok = Matched(lidar_writer) >= subscribers && Matched(motor_writer) >= subscribers &&
              (trigger_writer == nullptr || Matched(trigger_writer) >= 1);
    for (Recorder::Topic* t : inputs) ok = ok && Matched(t->reader) >= 1;
    return ok;
  };
  if (!recorder.WaitUntil(matched, deadline)) {
    std::cerr << "limo_ros2_peer: timed out waiting for the node: LiDAR readers "
              << Matched(lidar_writer) << ", motor readers " << Matched(motor_writer);
    if (trigger_writer != nullptr) std::cerr << ", trigger readers " << Matched(trigger_writer);
    for (Recorder::Topic* t : inputs)
      std::cerr << ", " << t->name() << " writers " << Matched(t->reader);
    std::cerr << std::endl;
    if (args.Has("--discovery"))
      std::ofstream(args.Get("--discovery")) << discovery.Yaml(peer.GuidPrefix());
    return 1;
  }
  std::cout << "limo_ros2_peer: the node matched every topic; playing at " << rate << "x"
            << std::endl;
  // The reader side of each match may complete a little after the writer side.
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));

  fdds::TopicDataType* lidar_type = peer.Type(lt.type);
  fdds::TopicDataType* motor_type = peer.Type(mt.type);
  void* lidar_sample = lidar_type->createData();
  void* motor_sample = motor_type->createData();
  const Clock::time_point start = Clock::now();
  const std::int64_t first_ns = messages.front().log_ns;
  std::size_t written = 0, failed = 0, lidar_written = 0;
  bool triggered = false;
  int results_seen = 0;
  // Logs each result's arrival (seconds since the play started).
  const auto note_results = [&] {
    for (; results_seen < calibration->received; ++results_seen) {
      std::cout << "limo_ros2_peer: result " << results_seen + 1 << " received at " << std::fixed
                << std::chrono::duration<double>(Clock::now() - start).count() << " s"
                << std::defaultfloat << std::endl;
    }
  };
  for (std::size_t i = 0; i < messages.size(); ++i) {
    const Stored& m = messages[i];
    std::this_thread::sleep_until(start + std::chrono::nanoseconds(static_cast<std::int64_t>(
                                              static_cast<double>(m.log_ns - first_ns) / rate)));
    fdds::TopicDataType* type = m.is_lidar ? lidar_type : motor_type;
    void* sample = m.is_lidar ? lidar_sample : motor_sample;
    if (!FromCdr(type, m.cdr.data(), m.cdr.size(), sample)) {
      throw std::runtime_error("message " + std::to_string(i) + " does not deserialize");
    }
    const bool ok = (m.is_lidar ? lidar_writer : motor_writer)->write(sample);
    ok ? ++written : ++failed;
    if (ok && m.is_lidar) ++lidar_written;
    note_results();
    if (trigger_writer != nullptr && !triggered && calibration->received >= trigger_after &&
        i + 1 < messages.size()) {
      std_msgs::msg::dds_::Empty_ empty;
      trigger_writer->write(&empty);
      triggered = true;
      std::cout << "limo_ros2_peer: " << calibration->received
                << " result(s): /limo/trigger published at " << std::fixed
                << std::chrono::duration<double>(Clock::now() - start).count() << " s"
                << std::defaultfloat << std::endl;
    }
  }
  lidar_type->deleteData(lidar_sample);
  motor_type->deleteData(motor_sample);
  const double played = std::chrono::duration<double>(Clock::now() - start).count();
  std::cout << "limo_ros2_peer: played " << lidar_written << " LiDAR and "
            << written - lidar_written << " motor messages in " << played << " s (" << failed
            << " writes failed)" << std::endl;

  // Linger, and wait for the results.
  const Clock::time_point linger_end = std::min(
      deadline, Clock::now() + std::chrono::milliseconds(static_cast<std::int64_t>(linger * 1e3)));
  recorder.WaitUntil([&] { return false; }, linger_end);
  const bool all_results =
      recorder.WaitUntil([&] { return calibration->received >= want_results; }, deadline);
  note_results();
  if (args.Has("--discovery")) {
    std::ofstream out(args.Get("--discovery"));
    out << discovery.Yaml(peer.GuidPrefix());
    if (!out) throw std::runtime_error("cannot write " + args.Get("--discovery"));
  }
  peer.Close();
  recorder.Finish();
  std::cout << "limo_ros2_peer: recorded";
  for (Recorder::Topic* t : inputs) std::cout << " " << t->name() << " " << t->received;
  std::cout << std::endl;
  if (trigger_writer != nullptr && !triggered) {
    std::cerr << "limo_ros2_peer: no trigger sent (" << trigger_after
              << " result(s) did not arrive while the bag played)" << std::endl;
    return 1;
  }
  if (!all_results) {
    std::cerr << "limo_ros2_peer: timed out: " << calibration->received << " of " << want_results
              << " results" << std::endl;
    return 1;
  }
  return failed == 0 ? 0 : 1;
}

// ---------------------------------------------------------------------------------------------
// check

std::vector<std::string> g_failures;

void Check(bool ok, const std::string& what) {
  std::cout << (ok ? "  ok    " : "  FAIL  ") << what << std::endl;
  if (!ok) g_failures.push_back(what);
}

// The messages of `topic` in a bag: (log time, bytes), in order.
std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> Messages(
    const limo::bag::MessageSource& bag, const std::string& topic) {
  std::vector<std::pair<std::int64_t, std::vector<std::uint8_t>>> out;
  const auto& topics = bag.topics();
  for (std::size_t i = 0; i < topics.size(); ++i) {
    if (topics[i].name != topic) continue;
    bag.Read({i},
             std::numeric_limits<std::int64_t>::min(),
             std::numeric_limits<std::int64_t>::max(),
             [&](const limo::bag::StoredMessage& m) {
               out.emplace_back(m.log_ns, std::vector<std::uint8_t>(m.data, m.data + m.size));
               return true;
             });
  }
  return out;
}

struct Cloud {
  std::int64_t recorded_ns = 0;
  limo::bag::PointCloud2 msg;
};

// Header stamp [ns] -> cloud, of every PointCloud2 in `bag` (on `topic`, or any PointCloud2).
std::map<std::int64_t, Cloud> Clouds(const std::string& path, const std::string& topic) {
  const auto bag = limo::bag::OpenMessageSource(path);
  std::string name = topic;
  if (name.empty()) {
    for (const auto& t : bag->topics())
      if (t.type == "sensor_msgs/msg/PointCloud2") name = t.name;
  }
  std::map<std::int64_t, Cloud> out;
  for (auto& [t, bytes] : Messages(*bag, name)) {
    Cloud c;
    c.recorded_ns = t;
    c.msg = limo::bag::DecodePointCloud2Message(
        bytes.data(), bytes.size(), limo::bag::MessageEncoding::kCdr);
    out[static_cast<std::int64_t>(c.msg.sec) * 1000000000 + c.msg.nsec] = std::move(c);
  }
  return out;
}

// The extrinsic of a result / rig YAML text: roll_deg pitch_deg yaw_deg x_m y_m z_m.
std::map<std::string, double> Extrinsic(const std::string& yaml_text) {
  const YAML::Node doc = YAML::Load(yaml_text);
  std::map<std::string, double> e;
  for (const char* k : {"roll_deg", "pitch_deg", "yaw_deg", "x_m", "y_m", "z_m"})
    e[k] = doc["extrinsic"][k].as<double>();
  return e;
}

std::string ReadText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// R = Rz(yaw) Ry(pitch) Rx(roll).
Eigen::Quaterniond QuaternionOf(const std::map<std::string, double>& e) {
  const double d = M_PI / 180.0;
  return Eigen::Quaterniond(Eigen::AngleAxisd(e.at("yaw_deg") * d, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(e.at("pitch_deg") * d, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(e.at("roll_deg") * d, Eigen::Vector3d::UnitX()));
}

// Point by point: empty when the clouds match (x y z within float rounding of metres, the other
// fields' bytes exactly), else the first difference.
std::string Compare(const limo::bag::PointCloud2& node, const limo::bag::PointCloud2& ref) {
  if (node.width != ref.width || node.height != ref.height)
    return std::to_string(node.width) + " points, expected " + std::to_string(ref.width);
  if (node.fields.size() != ref.fields.size() || node.point_step != ref.point_step)
    return "fields differ";
  for (std::size_t f = 0; f < ref.fields.size(); ++f) {
    const auto &a = node.fields[f], &b = ref.fields[f];
    if (a.name != b.name || a.offset != b.offset || a.datatype != b.datatype || a.count != b.count)
      return "field " + b.name + " differs";
  }
  if (node.data.size() != ref.data.size()) return "data sizes differ";
  const std::size_t n = static_cast<std::size_t>(ref.width) * ref.height;
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* p = node.data.data() + i * node.point_step;
    const std::uint8_t* q = ref.data.data() + i * ref.point_step;
    for (const auto& f : ref.fields) {
      const bool xyz = f.name == "x" || f.name == "y" || f.name == "z";
      if (xyz && f.datatype == limo::bag::PointField::kFloat32) {
        float a, b;
        std::memcpy(&a, p + f.offset, 4);
        std::memcpy(&b, q + f.offset, 4);
        if (!(std::fabs(a - b) <= 1e-5 + 1e-6 * std::fabs(b))) {
          std::ostringstream s;
          s.precision(9);
          s << "point " << i << ": " << f.name << " " << a << ", expected " << b;
          return s.str();
        }
      } else {
        const std::size_t bytes = f.datatype == limo::bag::PointField::kFloat64 ? 8
                                  : (f.datatype == limo::bag::PointField::kUint16 ||
                                     f.datatype == limo::bag::PointField::kInt16)
                                      ? 2
                                  : (f.datatype <= limo::bag::PointField::kUint8) ? 1
                                                                                  : 4;
        if (std::memcmp(p + f.offset, q + f.offset, bytes * f.count) != 0)
          return "point " + std::to_string(i) + ": " + f.name + " differs";
      }
    }
  }
  return "";
}

// The discovery file's participants.
struct Announced {
  std::string name, vendor;
  std::vector<std::string> locators;
  std::vector<std::map<std::string, std::string>> writers, readers;
};
std::vector<Announced> ReadDiscovery(const std::string& path) {
  std::vector<Announced> out;
  const YAML::Node doc = YAML::LoadFile(path);
  for (const YAML::Node& p : doc["participants"]) {
    Announced a;
    a.name = p["name"].as<std::string>();
    a.vendor = p["vendor_id"].as<std::string>();
    for (const YAML::Node& l : p["locators"]) a.locators.push_back(l.as<std::string>());
    for (const char* what : {"writers", "readers"}) {
      for (const YAML::Node& e : p[what]) {
        std::map<std::string, std::string> m;
        for (const char* k : {"topic", "type", "reliability", "durability"})
          m[k] = e[k].as<std::string>();
        (std::string(what) == "writers" ? a.writers : a.readers).push_back(m);
      }
    }
    out.push_back(a);
  }
  return out;
}

// The endpoint on `topic` a participant announces (nullptr: none).
const std::map<std::string, std::string>* Find(
    const std::vector<std::map<std::string, std::string>>& list, const std::string& topic) {
  for (const auto& e : list)
    if (e.at("topic") == topic) return &e;
  return nullptr;
}

// What the node announces must be what a ROS 2 node announces, so that `ros2 topic list -t`
// and `ros2 topic info -v` on a robot show it as one:
// - topic names: the ROS 2 design article "Topic and Service name mapping to DDS"
//   (design.ros2.org/articles/topic_and_service_names.html): a ROS topic /x/y is the DDS topic
//   "rt/x/y" (the "rt" prefix for topics; "rq"/"rr" for services);
// - type names: the DDS type of pkg/msg/T is "pkg::msg::dds_::T_" (the IDL rosidl generates for
//   a .msg file lives in the module pkg::msg::dds_ and the struct is named with a trailing "_",
//   as rmw_cyclonedds and rmw_fastrtps register it);
// - QoS: rmw's qos_profiles.h (rmw_qos_profile_default: reliable, volatile, keep last 10) for
//   /limo/points, /tf and /limo/status; tf2_ros's StaticTransformBroadcaster (reliable,
//   transient local, keep last 1) for /tf_static, and the same for the latched result. The
//   history depth is not part of DDS discovery data, so reliability and durability are checked.
// The vendor id says which implementation announced it (RTPS 2.3 8.3.3.1.3: 0x0110 Eclipse
// Cyclone DDS, 0x010f eProsima Fast DDS).
void CheckDiscovery(const std::string& path,
                    const std::string& roles,
                    const limo::bag::StoredTopic& lidar,
                    const limo::bag::StoredTopic& motor) {
  const std::vector<Announced> all = ReadDiscovery(path);
  struct Role {
    std::string participant;
    std::vector<std::vector<std::string>> writers, readers;  // topic type reliability durability
  };
  const std::vector<std::vector<std::string>> inputs = {
      {DdsTopic(lidar.name), DdsType(lidar.type), "reliable", ""},
      {DdsTopic(motor.name), DdsType(motor.type), "reliable", ""}};
  Role calibrate{
      "limo_calibrate",
      {{"rt/limo/calibration", "std_msgs::msg::dds_::String_", "reliable", "transient_local"},
       {"rt/tf_static", "tf2_msgs::msg::dds_::TFMessage_", "reliable", "transient_local"},
       {"rt/limo/status", "diagnostic_msgs::msg::dds_::DiagnosticArray_", "reliable", "volatile"}},
      inputs};
  calibrate.readers.push_back({"rt/limo/trigger", "std_msgs::msg::dds_::Empty_", "reliable", ""});
  Role assemble{
      "limo_assemble",
      {{"rt/limo/points", "sensor_msgs::msg::dds_::PointCloud2_", "reliable", "volatile"},
       {"rt/tf", "tf2_msgs::msg::dds_::TFMessage_", "reliable", "volatile"},
       {"rt/tf_static", "tf2_msgs::msg::dds_::TFMessage_", "reliable", "transient_local"}},
      inputs};
  assemble.readers.push_back(
      {"rt/limo/calibration", "std_msgs::msg::dds_::String_", "reliable", ""});
  std::vector<Role> expected;
  if (roles == "split") {
    expected = {calibrate, assemble};
  } else {
    Role both{"limo", calibrate.writers, calibrate.readers};
    // One participant: the assembler may take the results from within (no reader needed).
    for (const auto& w : assemble.writers)
      if (w[0] != "rt/tf_static") both.writers.push_back(w);
    expected = {both};
  }
  std::string names;
  for (const Announced& a : all) names += (names.empty() ? "" : ", ") + a.name;
  for (const Role& role : expected) {
    const Announced* p = nullptr;
    for (const Announced& a : all)
      if (a.name == role.participant) p = &a;
    Check(p != nullptr,
          "discovery: a participant named " + role.participant + " (seen: " + names + ")");
    if (p == nullptr) continue;
    // The RTPS vendor id (assigned by the OMG): the node is on the other implementation.
    Check(p->vendor == "0x0110",
          "discovery: " + role.participant + " runs on Eclipse Cyclone DDS (vendor id " +
              p->vendor + "; the peer is eProsima Fast DDS, 0x010f)");
    // Where it can be reached: loopback only (the test's DDS configuration).
    std::string where;
    bool loopback = !p->locators.empty();
    for (const std::string& l : p->locators) {
      where += (where.empty() ? "" : " ") + l;
      loopback = loopback && l.rfind("127.", 0) == 0;
    }
    Check(loopback,
          "discovery: " + role.participant + " announces loopback locators only (" + where + ")");
    for (const auto& [what, want, got] : {std::make_tuple("writer", &role.writers, &p->writers),
                                          std::make_tuple("reader", &role.readers, &p->readers)}) {
      for (const auto& w : *want) {
        const auto* e = Find(*got, w[0]);
        std::string seen =
            e == nullptr ? "none"
                         : e->at("type") + ", " + e->at("reliability") + ", " + e->at("durability");
        Check(e != nullptr && e->at("type") == w[1] && e->at("reliability") == w[2] &&
                  (w[3].empty() || e->at("durability") == w[3]),
              "discovery: " + role.participant + " " + what + " " + w[0] + " " + w[1] + " " + w[2] +
                  (w[3].empty() ? "" : " " + w[3]) + " (announced: " + seen + ")");
      }
    }
    // Every ROS 2 topic it announces follows the type convention.
    bool conventional = true;
    std::string odd;
    for (const auto* list : {&p->writers, &p->readers}) {
      for (const auto& e : *list) {
        if (e.at("topic").rfind("rt/", 0) != 0) continue;
        const std::string& t = e.at("type");
        const std::size_t d = t.find("::msg::dds_::");
        if (d == std::string::npos || d == 0 || t.back() != '_') {
          conventional = false;
          odd += " " + e.at("topic") + ":" + t;
        }
      }
    }
    Check(conventional,
          "discovery: every rt/ topic of " + role.participant + " has a pkg::msg::dds_::T_ type" +
              odd);
  }
}

int CheckRun(const Args& args) {
  const std::string d = args.Required("--dir");
  const int runs = static_cast<int>(args.Number("--runs", 1));
  const std::string roles = args.Get("--roles", "all");
  const auto recorded = limo::bag::OpenMessageSource(d + "/nodes.mcap");
  std::vector<std::pair<std::int64_t, std::string>> results;
  for (auto& [t, bytes] : Messages(*recorded, "/limo/calibration")) {
    std_msgs::msg::dds_::String_ s;
    if (!Decode<std_msgs::msg::dds_::String_, std_msgs::msg::dds_::String_PubSubType>(
            bytes.data(), bytes.size(), &s))
      throw std::runtime_error("a /limo/calibration message does not decode");
    results.emplace_back(t, s.data());
  }
  if (args.Has("--dump-results")) {
    for (std::size_t k = 0; k < results.size(); ++k) {
      std::ofstream out(d + "/result_" + std::to_string(k + 1) + ".yaml", std::ios::binary);
      out << results[k].second;
    }
    std::cout << results.size() << std::endl;
    return 0;
  }

  // ---- calibrate role against `limo calibrate --bag`
  Check(static_cast<int>(results.size()) == runs,
        std::to_string(results.size()) + " result(s) on /limo/calibration (transient local), " +
            "expected " + std::to_string(runs));
  if (results.empty()) return 1;
  const auto cli = Extrinsic(ReadText(d + "/cli_result.yaml"));
  const auto first = Extrinsic(results.front().second);
  std::ostringstream diffs;
  diffs << "  calibration: node - cli:";
  bool close = true;
  for (const char* k : {"roll_deg", "pitch_deg", "x_m", "y_m"}) {
    const double v = first.at(k) - cli.at(k);
    char b[64];
    std::snprintf(b, sizeof b, " %s %+.2e", k, v);
    diffs << b;
    close = close && std::fabs(v) <= (k[0] == 'x' || k[0] == 'y' ? 1e-8 : 1e-6);
  }
  std::cout << diffs.str() << std::endl;
  Check(close, "first calibration within 1e-6 deg / 1e-8 m of limo calibrate --bag");
  const auto last = Extrinsic(results.back().second);
  if (runs > 1) {
    std::ostringstream moved;
    moved << "  recalibration on fresh data - first:";
    bool changed = false, near = true;
    for (const char* k : {"roll_deg", "pitch_deg", "x_m", "y_m"}) {
      const double v = last.at(k) - first.at(k);
      char b[64];
      std::snprintf(b, sizeof b, " %s %+.2e", k, v);
      moved << b;
      changed = changed || v != 0.0;
      near = near && std::fabs(v) <= (k[0] == 'x' || k[0] == 'y' ? 0.001 : 0.02);
    }
    std::cout << moved.str() << std::endl;
    Check(changed && near,
          "/limo/trigger re-ran on fresh data: a new result within 0.02 deg / 1 mm");
  }
  Check(ReadText(d + "/node_result.yaml") == results.back().second,
        "the result file is the last published result");

  std::vector<geometry_msgs::msg::dds_::TransformStamped_> statics, dynamics;
  for (const char* topic : {"/tf_static", "/tf"}) {
    for (auto& [t, bytes] : Messages(*recorded, topic)) {
      tf2_msgs::msg::dds_::TFMessage_ m;
      if (!Decode<tf2_msgs::msg::dds_::TFMessage_, tf2_msgs::msg::dds_::TFMessage_PubSubType>(
              bytes.data(), bytes.size(), &m))
        throw std::runtime_error(std::string("a ") + topic + " message does not decode");
      auto& into = std::string(topic) == "/tf" ? dynamics : statics;
      into.insert(into.end(), m.transforms().begin(), m.transforms().end());
    }
  }
  const geometry_msgs::msg::dds_::TransformStamped_* lidar_tf = nullptr;
  for (const auto& tf : statics)
    if (tf.header().frame_id() == "motor" && tf.child_frame_id() == "lidar") lidar_tf = &tf;
  bool tf_ok = false;
  if (lidar_tf != nullptr) {
    const auto& q = lidar_tf->transform().rotation();
    const auto& t = lidar_tf->transform().translation();
    const Eigen::Quaterniond e = QuaternionOf(last);
    const double same = q.x() * e.x() + q.y() * e.y() + q.z() * e.z() + q.w() * e.w();
    tf_ok = std::fabs(std::fabs(same) - 1.0) < 1e-9 && std::fabs(t.x() - last.at("x_m")) < 1e-9 &&
            std::fabs(t.y() - last.at("y_m")) < 1e-9 && std::fabs(t.z() - last.at("z_m")) < 1e-9;
  }
  Check(tf_ok, "/tf_static motor -> lidar is the last result");
  std::size_t base_motor = 0;
  bool about_z = true;
  for (const auto& tf : dynamics) {
    if (tf.header().frame_id() != "base" || tf.child_frame_id() != "motor") continue;
    ++base_motor;
    const auto& r = tf.transform().rotation();
    about_z = about_z && std::fabs(r.x()) < 1e-12 && std::fabs(r.y()) < 1e-12 &&
              tf.transform().translation().x() == 0.0;
  }
  Check(base_motor > 100 && about_z,
        "/tf base -> motor: " + std::to_string(base_motor) + " transforms, rotations about z");
  std::map<std::string, std::string> status;
  std::string status_name;
  int status_level = -1;
  const auto statuses = Messages(*recorded, "/limo/status");
  if (!statuses.empty()) {
    diagnostic_msgs::msg::dds_::DiagnosticArray_ a;
    const auto& bytes = statuses.back().second;
    if (Decode<diagnostic_msgs::msg::dds_::DiagnosticArray_,
               diagnostic_msgs::msg::dds_::DiagnosticArray_PubSubType>(
            bytes.data(), bytes.size(), &a) &&
        !a.status().empty()) {
      status_name = a.status()[0].name();
      status_level = a.status()[0].level();
      for (const auto& kv : a.status()[0].values()) status[kv.key()] = kv.value();
    }
  }
  // The last status: the last result (printed with 6 decimals), a 1-sigma and verdict for each
  // estimated parameter, the run count and the overall verdict.
  // The verdict: the one of the last published result (its `verdict:` line).
  const std::string& text = results.back().second;
  const std::size_t at = text.find("\n  verdict: ");
  const std::string published =
      at == std::string::npos
          ? ""
          : text.substr(at + 12, text.find_first_of(" \n", at + 12) - (at + 12));
  bool status_ok = status_name == "limo_ros2 calibrate: calibration" &&
                   status_level == (published == "ok" ? 0 : 1) && !published.empty() &&
                   status["verdict"] == published && status["runs"] == std::to_string(runs) &&
                   status.count("state") != 0 && status.count("points") != 0;
  for (const char* k : {"roll_deg", "pitch_deg", "yaw_deg", "x_m", "y_m", "z_m"}) {
    const auto it = status.find(k);
    status_ok = status_ok && it != status.end() &&
                std::fabs(std::strtod(it->second.c_str(), nullptr) - last.at(k)) < 1e-5;
  }
  for (const char* k : {"roll_deg", "pitch_deg", "x_m", "y_m"}) {
    const std::string v = status[std::string("verdict_") + k];
    status_ok = status_ok && status.count(std::string("sigma_") + k) != 0 &&
                (v == "ok" || v == "weak" || v == "unconstrained");
  }
  Check(status_ok,
        std::to_string(statuses.size()) + " on /limo/status; the last, \"" + status_name +
            "\", reports result " + status["runs"] + ", its 1-sigma and verdicts (" +
            status["verdict"] + ")");

  // ---- assemble role against `limo assemble --out-bag` with each rig in turn
  const std::map<std::int64_t, Cloud> live = Clouds(d + "/nodes.mcap", "/limo/points");
  std::vector<std::map<std::int64_t, Cloud>> refs;
  for (std::size_t k = 0; k <= results.size(); ++k)
    refs.push_back(Clouds(d + "/cli_assembled_" + std::to_string(k) + ".mcap", "/limo/points"));
  // Every frame but possibly the bag's last (its points end after the encoder's last sample).
  std::vector<std::int64_t> missing;
  bool subset = true;
  for (const auto& [stamp, c] : refs[0])
    if (live.count(stamp) == 0) missing.push_back(stamp);
  for (const auto& [stamp, c] : live) subset = subset && refs[0].count(stamp) != 0;
  Check(!refs[0].empty() && subset &&
            (missing.empty() || (missing.size() == 1 && missing[0] == refs[0].rbegin()->first)),
        std::to_string(live.size()) + " of " + std::to_string(refs[0].size()) +
            " frames published (no frame dropped at the bag's 10 Hz)");
  std::vector<int> used(refs.size(), 0);
  std::size_t current = 0;
  bool in_order = true, up_to_date = true, all_match = true, in_base = true;
  for (const auto& [stamp, c] : live) {
    if (c.msg.frame_id != "base") in_base = false;
    int matched = -1;
    std::vector<std::size_t> order = {current};
    for (std::size_t k = 0; k < refs.size(); ++k)
      if (k != current) order.push_back(k);
    for (std::size_t k : order) {
      auto it = refs[k].find(stamp);
      if (it != refs[k].end() && Compare(c.msg, it->second.msg).empty()) {
        matched = static_cast<int>(k);
        break;
      }
    }
    if (matched < 0) {
      auto it = refs[current].find(stamp);
      Check(false,
            "frame at " + std::to_string(stamp * 1e-9) + " s matches no rig (" +
                (it == refs[current].end() ? "no such frame" : Compare(c.msg, it->second.msg)) +
                ")");
      all_match = false;
      break;
    }
    in_order = in_order && static_cast<std::size_t>(matched) >= current;
    current = static_cast<std::size_t>(matched);
    ++used[current];
    // Well after a result was published, a frame must use it (or a later one).
    std::size_t newest = 0;
    for (std::size_t k = 0; k < results.size(); ++k)
      if (c.recorded_ns > results[k].first + 1000000000) newest = k + 1;
    up_to_date = up_to_date && current >= newest;
  }
  Check(in_base, "every cloud on /limo/points is in frame base");
  std::string uses;
  for (std::size_t k = 0; k < used.size(); ++k) {
    uses += (k ? ", then " : "") + std::to_string(used[k]) + " with " +
            (k == 0 ? std::string("the initial rig") : "result " + std::to_string(k));
  }
  Check(all_match && !live.empty(), "every frame matches limo assemble point by point: " + uses);
  Check(in_order && up_to_date, "the assembler took up each result as it was published");

  // ---- what the node announces, read from Fast DDS discovery
  const auto scan = limo::bag::OpenMessageSource(d + "/scan.mcap");
  int lidar = -1, motor = -1;
  FindInputs(*scan, &lidar, &motor);
  CheckDiscovery(d + "/discovery.yaml",
                 roles,
                 scan->topics()[static_cast<std::size_t>(lidar)],
                 scan->topics()[static_cast<std::size_t>(motor)]);
  return g_failures.empty() ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string usage =
      "usage: limo_ros2_peer play --bag IN.mcap --domain N --record OUT.mcap [--rate 1]\n"
      "         [--linger S] [--results R] [--trigger-after K] [--subscribers N] [--timeout S]\n"
      "         [--discovery OUT.yaml] [--lidar-depth 10] [--motor-depth 100]\n"
      "       limo_ros2_peer check --dir DIR [--runs R] [--roles all|split] [--dump-results]\n";
  if (argc < 2) {
    std::cerr << usage;
    return 2;
  }
  const std::string command = argv[1];
  try {
    if (command == "play") return Play(Args(argc, argv, {}));
    if (command == "check") return CheckRun(Args(argc, argv, {"--dump-results"}));
    std::cerr << usage;
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "limo_ros2_peer " << command << ": " << e.what() << std::endl;
    return 1;
  }
}
