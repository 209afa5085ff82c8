// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Shared by the rosbag2 files (sqlite3_storage.cpp, rosbag2.cpp): the QoS text and the metadata
// text that both the sqlite3 file and the bag directory carry.

#include <string>

#include "limo/bag/rosbag2.hpp"

namespace limo::bag::detail {

/// rosbag2's offered_qos_profiles of a publisher it knows nothing about: keep-last 10, reliable,
/// volatile, no deadline / lifespan / lease (the integer form of metadata versions 4-8, which
/// every rosbag2 reader since Foxy parses; Jazzy's reader detects the form).
extern const char kRosbag2DefaultQos[];

/// The offered_qos_profiles text to write for `topic`: `qos` when it is a YAML list (of QoS
/// maps), kRosbag2DefaultQos when it is empty. Throws kInvalidInput when it is not YAML or not
/// a list, as rosbag2's readers would reject the bag.
std::string Rosbag2QosProfiles(const std::string& qos, const std::string& topic);

/// The map under `rosbag2_bagfile_information` (what rosbag2 stores in the sqlite3 `metadata`
/// table); WriteRosbag2Metadata wraps it.
std::string WriteRosbag2MetadataBody(const Rosbag2Metadata& m);

}  // namespace limo::bag::detail
