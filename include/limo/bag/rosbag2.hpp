// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief rosbag2 without ROS 2: the sqlite3 storage (`.db3`, through libsqlite3), the bag
/// directory (metadata.yaml versions 4-9 and its storage files, split bags read in order) and
/// writing both.

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "limo/bag/storage.hpp"

namespace limo::bag {

/// A rosbag2 sqlite3 file: Humble's schema (topics, messages) and newer ones (schema,
/// metadata, message_definitions, type_description_hash). Opened read-only; throws kIo, kParse.
std::unique_ptr<MessageSource> OpenSqlite3(const std::string& path);
/// Writes a rosbag2 sqlite3 file (schema of ROS 2 Jazzy: with message_definitions filled from
/// each topic's definition). Written under a temporary name and renamed by Finish().
std::unique_ptr<MessageSink> CreateSqlite3(const std::string& path,
                                           const SinkOptions& options = {});
/// True when `bytes` starts with the sqlite3 magic ("SQLite format 3\0").
bool HasSqlite3Magic(const std::uint8_t* bytes, std::size_t size);

/// One file of a rosbag2 bag, as metadata.yaml lists it.
struct Rosbag2File {
  std::string path;  ///< relative to the bag directory
  std::int64_t starting_time_ns = 0;
  std::int64_t duration_ns = 0;
  std::size_t message_count = 0;
};

/// One topic of metadata.yaml.
struct Rosbag2Topic {
  std::string name;
  std::string type;
  std::string serialization_format = "cdr";
  std::string offered_qos_profiles;   ///< as text (a YAML string before version 9, a list from 9)
  std::string type_description_hash;  ///< version 7 and later; may be empty
  std::size_t message_count = 0;
};

/// metadata.yaml (`rosbag2_bagfile_information`).
struct Rosbag2Metadata {
  int version = 9;
  std::string storage_identifier;  ///< "mcap" or "sqlite3"
  std::vector<std::string> relative_file_paths;
  std::vector<Rosbag2File> files;  ///< version 5 and later; may be empty
  std::int64_t starting_time_ns = 0;
  std::int64_t duration_ns = 0;
  std::size_t message_count = 0;
  std::vector<Rosbag2Topic> topics;
  std::string compression_format;  ///< "" or "zstd" (whole-file or per-message compression)
  std::string compression_mode;    ///< "" / "FILE" / "MESSAGE"
  std::string ros_distro;          ///< version 8 and later; may be empty
};

/// Parses metadata.yaml text (throws kParse naming the key and line).
Rosbag2Metadata ParseRosbag2Metadata(const std::string& text, const std::string& name);
/// Writes metadata.yaml text (version m.version, as rosbag2 of that version writes it).
std::string WriteRosbag2Metadata(const Rosbag2Metadata& m);

/// A rosbag2 directory: metadata.yaml when there is one, else (as `ros2 bag reindex` would
/// rebuild it) the .mcap / .db3 files in it in name order, with a warning.
std::unique_ptr<MessageSource> OpenRosbag2Directory(const std::string& path);
/// Writes a rosbag2 directory at `path` (must not exist): `<name>_0.mcap` or `<name>_0.db3` and
/// metadata.yaml. Built in a temporary directory beside `path` and renamed by Finish().
std::unique_ptr<MessageSink> CreateRosbag2Directory(const std::string& path,
                                                    StorageFormat format,
                                                    const SinkOptions& options = {});

}  // namespace limo::bag
