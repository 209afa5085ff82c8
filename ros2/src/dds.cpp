// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Cyclone DDS helpers of the ROS 2 layer: QoS profiles, serialized samples.

#include "limo/ros2/dds.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <cmath>
#include <cstring>
#include <string>

#include "diagnostic_msgs.h"
#include "limo/core/error.hpp"
#include "limo_msgs.h"
#include "livox_ros_driver2.h"
#include "sensor_msgs.h"
#include "std_msgs.h"
#include "tf2_msgs.h"

namespace limo::ros2 {
namespace {

// The generated C types hold `char*`; a write only reads them.
char* Chars(const std::string& s) { return const_cast<char*>(s.c_str()); }

void CheckWrite(dds_return_t rc, const char* what) {
  if (rc != DDS_RETCODE_OK)
    throw Error(ErrorCode::kIo,
                std::string("DDS: cannot write ") + what + ": " + dds_strretcode(-rc));
}

builtin_interfaces_msg_dds__Time_ TimeOf(double stamp_s) {
  builtin_interfaces_msg_dds__Time_ t{};
  const double sec = std::floor(stamp_s);
  t.sec = static_cast<std::int32_t>(sec);
  t.nanosec = static_cast<std::uint32_t>(std::llround((stamp_s - sec) * 1e9));
  if (t.nanosec >= 1000000000u) {
    t.sec += 1;
    t.nanosec -= 1000000000u;
  }
  return t;
}

}  // namespace

CycloneQos::CycloneQos(const QosProfile& p) : qos_(dds_create_qos()) {
  dds_qset_reliability(qos_,
                       p.reliability == QosProfile::Reliability::kReliable
                           ? DDS_RELIABILITY_RELIABLE
                           : DDS_RELIABILITY_BEST_EFFORT,
                       DDS_SECS(1));
  dds_qset_durability(qos_,
                      p.durability == QosProfile::Durability::kTransientLocal
                          ? DDS_DURABILITY_TRANSIENT_LOCAL
                          : DDS_DURABILITY_VOLATILE);
  dds_qset_history(qos_, DDS_HISTORY_KEEP_LAST, p.depth);
}

CycloneQos::~CycloneQos() { dds_delete_qos(qos_); }

std::vector<SerializedSample> TakeSerialized(dds_entity_t reader, std::size_t max) {
  std::vector<SerializedSample> out;
  std::vector<ddsi_serdata*> data(max, nullptr);
  std::vector<dds_sample_info_t> info(max);
  const dds_return_t n =
      dds_takecdr(reader, data.data(), static_cast<std::uint32_t>(max), info.data(), 0);
  if (n < 0)
    throw Error(ErrorCode::kIo, std::string("DDS: cannot take samples: ") + dds_strretcode(-n));
  for (dds_return_t i = 0; i < n; ++i) {
    if (info[i].valid_data) {
      SerializedSample s;
      s.cdr.resize(ddsi_serdata_size(data[i]));
      ddsi_serdata_to_ser(data[i], 0, s.cdr.size(), s.cdr.data());
      s.source_time_s = static_cast<double>(info[i].source_timestamp) * 1e-9;
      out.push_back(std::move(s));
    }
    ddsi_serdata_unref(data[i]);
  }
  return out;
}

std::vector<DiscoveredWriter> DiscoveredWriters(dds_entity_t participant) {
  const dds_entity_t reader =
      dds_create_reader(participant, DDS_BUILTIN_TOPIC_DCPSPUBLICATION, nullptr, nullptr);
  if (reader < 0)
    throw Error(ErrorCode::kIo,
                std::string("DDS: cannot read discovery: ") + dds_strretcode(-reader));
  std::vector<DiscoveredWriter> out;
  constexpr std::size_t kBatch = 64;
  void* samples[kBatch] = {};
  dds_sample_info_t info[kBatch];
  dds_guid_t own;
  dds_get_guid(participant, &own);
  for (;;) {
    const dds_return_t n = dds_take(reader, samples, info, kBatch, kBatch);
    if (n <= 0) break;
    for (dds_return_t i = 0; i < n; ++i) {
      const auto* e = static_cast<const dds_builtintopic_endpoint_t*>(samples[i]);
      if (!info[i].valid_data || !e->topic_name || !e->type_name) continue;
      if (std::memcmp(e->participant_key.v, own.v, sizeof own.v) == 0) continue;  // ours
      DiscoveredWriter w;
      w.topic = RosTopicName(e->topic_name);
      w.type = RosTypeName(e->type_name);
      if (w.topic.empty() || w.type.empty()) continue;
      dds_reliability_kind_t reliability = DDS_RELIABILITY_RELIABLE;
      dds_duration_t blocking = 0;
      if (e->qos && dds_qget_reliability(e->qos, &reliability, &blocking))
        w.qos.reliability = reliability == DDS_RELIABILITY_RELIABLE
                                ? QosProfile::Reliability::kReliable
                                : QosProfile::Reliability::kBestEffort;
      dds_durability_kind_t durability = DDS_DURABILITY_VOLATILE;
      if (e->qos && dds_qget_durability(e->qos, &durability))
        w.qos.durability = durability == DDS_DURABILITY_VOLATILE
                               ? QosProfile::Durability::kVolatile
                               : QosProfile::Durability::kTransientLocal;
      out.push_back(std::move(w));
    }
    dds_return_loan(reader, samples, n);
  }
  dds_delete(reader);
  return out;
}

void WritePointCloud2(dds_entity_t writer, const bag::PointCloud2& c) {
  std::vector<sensor_msgs_msg_dds__PointField_> fields;
  fields.reserve(c.fields.size());
  for (const bag::PointField& f : c.fields)
    fields.push_back({Chars(f.name), f.offset, f.datatype, f.count});
  sensor_msgs_msg_dds__PointCloud2_ m{};
  m.header.stamp.sec = static_cast<std::int32_t>(c.sec);
  m.header.stamp.nanosec = c.nsec;
  m.header.frame_id = Chars(c.frame_id);
  m.height = c.height;
  m.width = c.width;
  m.fields._length = m.fields._maximum = static_cast<std::uint32_t>(fields.size());
  m.fields._buffer = fields.data();
  m.is_bigendian = c.is_bigendian;
  m.point_step = c.point_step;
  m.row_step = c.row_step;
  m.data._length = m.data._maximum = static_cast<std::uint32_t>(c.data.size());
  m.data._buffer = const_cast<std::uint8_t*>(c.data.data());
  m.is_dense = c.is_dense;
  CheckWrite(dds_write(writer, &m), "a PointCloud2");
}

void WriteTransforms(dds_entity_t writer, const std::vector<StampedTransform>& transforms) {
  std::vector<geometry_msgs_msg_dds__TransformStamped_> ts;
  ts.reserve(transforms.size());
  for (const StampedTransform& t : transforms) {
    geometry_msgs_msg_dds__TransformStamped_ m{};
    m.header.stamp = TimeOf(t.stamp_s);
    m.header.frame_id = Chars(t.parent);
    m.child_frame_id = Chars(t.child);
    const Eigen::Vector3d p = t.transform.translation();
    const Eigen::Quaterniond q(t.transform.rotation());
    m.transform.translation = {p.x(), p.y(), p.z()};
    m.transform.rotation = {q.x(), q.y(), q.z(), q.w()};
    ts.push_back(m);
  }
  tf2_msgs_msg_dds__TFMessage_ msg{};
  msg.transforms._length = msg.transforms._maximum = static_cast<std::uint32_t>(ts.size());
  msg.transforms._buffer = ts.data();
  CheckWrite(dds_write(writer, &msg), "a TFMessage");
}

void WriteString(dds_entity_t writer, const std::string& text) {
  std_msgs_msg_dds__String_ m{Chars(text)};
  CheckWrite(dds_write(writer, &m), "a String");
}

void WriteDiagnostics(dds_entity_t writer,
                      double stamp_s,
                      const std::vector<DiagnosticStatus>& status) {
  std::vector<std::vector<diagnostic_msgs_msg_dds__KeyValue_>> values(status.size());
  std::vector<diagnostic_msgs_msg_dds__DiagnosticStatus_> ss(status.size());
  for (std::size_t i = 0; i < status.size(); ++i) {
    const DiagnosticStatus& d = status[i];
    for (const auto& kv : d.values) values[i].push_back({Chars(kv.first), Chars(kv.second)});
    diagnostic_msgs_msg_dds__DiagnosticStatus_& s = ss[i];
    s = {};
    s.level = d.level;
    s.name = Chars(d.name);
    s.message = Chars(d.message);
    s.hardware_id = Chars(d.hardware_id);
    s.values._length = s.values._maximum = static_cast<std::uint32_t>(values[i].size());
    s.values._buffer = values[i].data();
  }
  diagnostic_msgs_msg_dds__DiagnosticArray_ m{};
  m.header.stamp = TimeOf(stamp_s);
  static char empty[] = "";
  m.header.frame_id = empty;
  m.status._length = m.status._maximum = static_cast<std::uint32_t>(ss.size());
  m.status._buffer = ss.data();
  CheckWrite(dds_write(writer, &m), "a DiagnosticArray");
}

const dds_topic_descriptor_t* DescriptorOf(const std::string& t) {
  static const std::pair<const char*, const dds_topic_descriptor_t*> kTypes[] = {
      {"livox_ros_driver2/msg/CustomMsg", &livox_ros_driver2_msg_dds__CustomMsg__desc},
      {"sensor_msgs/msg/PointCloud2", &sensor_msgs_msg_dds__PointCloud2__desc},
      {"sensor_msgs/msg/JointState", &sensor_msgs_msg_dds__JointState__desc},
      {"std_msgs/msg/String", &std_msgs_msg_dds__String__desc},
      {"std_msgs/msg/Float64", &std_msgs_msg_dds__Float64__desc},
      {"std_msgs/msg/Float32", &std_msgs_msg_dds__Float32__desc},
      {"std_msgs/msg/Empty", &std_msgs_msg_dds__Empty__desc},
      {"tf2_msgs/msg/TFMessage", &tf2_msgs_msg_dds__TFMessage__desc},
      {"diagnostic_msgs/msg/DiagnosticArray", &diagnostic_msgs_msg_dds__DiagnosticArray__desc},
      {"limo_msgs/msg/StampedInt32", &limo_msgs_msg_dds__StampedInt32__desc},
  };
  for (const auto& [name, desc] : kTypes)
    if (t == name) return desc;
  return nullptr;
}

}  // namespace limo::ros2
