// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Cyclone DDS helpers of the ROS 2 layer: QoS profiles, serialized samples.

#include "limo/ros2/dds.hpp"

#include <dds/ddsi/ddsi_serdata.h>

#include <string>

#include "limo/core/error.hpp"

namespace limo::ros2 {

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

}  // namespace limo::ros2
