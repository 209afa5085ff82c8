// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stored messages, whatever the bag format: a MessageSource streams the serialised
/// messages of a ROS 1 bag, a rosbag2 directory, an MCAP file or a sqlite3 file; a MessageSink
/// writes them. The decoders (messages.hpp) take the bytes; nothing here knows a message type.
///
/// Every function throws limo::Error: kIo (cannot open, read or write), kParse (not a bag of a
/// known format, truncated, corrupt, a CRC mismatch), kInvalidInput (bad arguments).
/// Times are int64 nanoseconds since the epoch (ROS 1 times are converted exactly).

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace limo::bag {

/// The storage a bag is in.
enum class StorageFormat {
  kRos1,     ///< ROS 1 bag v2.0 (`.bag`)
  kMcap,     ///< MCAP (rosbag2's default since Iron)
  kSqlite3,  ///< rosbag2 sqlite3 (`.db3`, Humble's default)
};
const char* ToString(StorageFormat v);
/// "ros1", "mcap" or "sqlite3". @return false for any other text.
bool StorageFormatFromString(const std::string& s, StorageFormat* v);

/// How a stored message is serialised.
enum class MessageEncoding {
  kRos1,  ///< ROS 1 serialisation (little-endian, packed)
  kCdr,   ///< OMG CDR (XCDR1) with its 4-byte encapsulation header, as ROS 2 writes it
};
const char* ToString(MessageEncoding v);

/// One topic of a bag (a ROS 1 connection, an MCAP channel, a rosbag2 topic).
struct StoredTopic {
  std::string name;  ///< e.g. "/livox/lidar"
  std::string type;  ///< as recorded: "sensor_msgs/PointCloud2" (ROS 1),
                     ///< "sensor_msgs/msg/PointCloud2" (ROS 2)
  MessageEncoding encoding = MessageEncoding::kRos1;
  std::string md5sum;      ///< ROS 1 only
  std::string definition;  ///< ROS 1 message_definition or ROS 2 `ros2msg` schema text;
                           ///< empty when the bag stores none (Humble's sqlite3)
  std::string qos;         ///< rosbag2 offered_qos_profiles as recorded (YAML text); may be empty
  bool latched = false;    ///< ROS 1 `latching=1` (ROS 2: durability transient_local in qos)
  std::string callerid;    ///< ROS 1 only: the recording node's name; may be empty
  std::size_t messages = 0;
  std::int64_t first_ns = 0;  ///< log (receive) time of the first message
  std::int64_t last_ns = 0;   ///< log (receive) time of the last message
};

/// One stored message; `data` is valid only during the callback that receives it.
struct StoredMessage {
  std::size_t topic = 0;        ///< index into MessageSource::topics()
  std::int64_t log_ns = 0;      ///< receive time
  std::int64_t publish_ns = 0;  ///< send time where the format stores it (MCAP), else log_ns
  const std::uint8_t* data = nullptr;
  std::size_t size = 0;
};

/// Receives each message; returns false to stop the read.
using MessageCallback = std::function<bool(const StoredMessage&)>;

/// Streams the messages of one bag. Opening reads the index or summary only; a read holds one
/// chunk (or one message) at a time.
class MessageSource {
 public:
  virtual ~MessageSource() = default;
  virtual StorageFormat format() const = 0;
  /// The path the source was opened with (a directory for rosbag2).
  virtual const std::string& path() const = 0;
  /// Bytes on disk (all files of a split bag).
  virtual std::uint64_t file_bytes() const = 0;
  /// Every topic, in the order the bag declares them.
  virtual const std::vector<StoredTopic>& topics() const = 0;
  /// Things a user should know about the file that did not stop the read (a missing summary,
  /// a truncated tail that was skipped, a missing metadata.yaml). Grows as reads find more.
  virtual std::vector<std::string> warnings() const = 0;
  /// Calls `f` for each message of `topics` (indices into topics(); empty: all) with a log time
  /// in [begin_ns, end_ns], in log-time order (ties in storage order), until `f` returns false.
  virtual void Read(const std::vector<std::size_t>& topics,
                    std::int64_t begin_ns,
                    std::int64_t end_ns,
                    const MessageCallback& f) const = 0;
  /// How many messages Read with these arguments would give (from the index where there is
  /// one; may be an upper bound for files without an index). For progress and reservations.
  virtual std::size_t Count(const std::vector<std::size_t>& topics,
                            std::int64_t begin_ns,
                            std::int64_t end_ns) const = 0;
};

/// Opens a bag of any supported format, detected from the content (not the name): a ROS 1
/// `.bag`, a rosbag2 directory (metadata.yaml versions 4-9, or none: the storage files found in
/// it), a single `.mcap` or `.db3` file.
std::unique_ptr<MessageSource> OpenMessageSource(const std::string& path);

/// The format of the bag at `path` from its content (a directory: rosbag2's storage).
/// Throws kIo when missing, kParse when no known format.
StorageFormat DetectStorageFormat(const std::string& path);

/// Writes messages. Nothing appears under the final path until Finish() returns: a sink
/// destroyed without Finish() (an exception, a crash) removes what it wrote.
class MessageSink {
 public:
  virtual ~MessageSink() = default;
  /// Declares a topic (its name, type, encoding, definition and qos are used; the counts and
  /// times are ignored) and returns its id for Write.
  virtual std::size_t AddTopic(const StoredTopic& topic) = 0;
  /// Appends one message; log times should not go backwards by much (readers sort per chunk).
  virtual void Write(std::size_t topic,
                     std::int64_t log_ns,
                     std::int64_t publish_ns,
                     const std::uint8_t* data,
                     std::size_t size) = 0;
  /// Completes the file(s) (summary, indexes, metadata.yaml) and moves them to the final path.
  virtual void Finish() = 0;
};

/// Options of the writers.
struct SinkOptions {
  /// ROS 1: none | lz4 | bz2. MCAP: zstd | lz4 | none. sqlite3: none.
  std::string compression;  ///< empty: the format's default (ROS 1 none, MCAP zstd)
  /// MCAP: uncompressed bytes per chunk (0: no chunks); 768 KiB as the MCAP library and rosbag2
  std::size_t chunk_bytes = 768u << 10;
  /// rosbag2 directory (a metadata.yaml beside the storage file) or a single storage file.
  bool rosbag2_directory = true;
};

/// A writer of `format` at `path` (a rosbag2 directory when options.rosbag2_directory and the
/// format is MCAP or sqlite3). Throws kIo when the path exists or cannot be written.
std::unique_ptr<MessageSink> OpenMessageSink(const std::string& path,
                                             StorageFormat format,
                                             const SinkOptions& options = {});

/// Where and how a bag is written.
struct BagOutput {
  StorageFormat format = StorageFormat::kMcap;
  bool rosbag2_directory = true;  ///< MCAP / sqlite3: a rosbag2 directory, else one file
};
/// The output for `path`: `requested` when given, else from the name (`.bag` ROS 1, `.mcap` one
/// MCAP file, `.db3` one sqlite3 file), else `fallback` (ROS 1: one file; MCAP / sqlite3: a
/// rosbag2 directory). MCAP and sqlite3 are written as one file when the name ends in `.mcap` /
/// `.db3`, as a rosbag2 directory otherwise.
BagOutput ChooseBagOutput(const std::string& path,
                          const std::optional<StorageFormat>& requested,
                          StorageFormat fallback);

/// Seconds on a ROS clock from nanoseconds, computed as ROS 1's Time::toSec does
/// (sec + 1e-9 * nsec), so both formats give the same doubles for the same stamps.
double NsToSeconds(std::int64_t ns);
/// Nanoseconds from seconds, rounded as ROS 1's Time(double) does; saturates at the int64 range.
std::int64_t SecondsToNs(double s);

}  // namespace limo::bag
