// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Bags without ROS (ROS 1 `.bag`, rosbag2 MCAP or sqlite3): what a bag holds, its LiDAR and
/// motor streams, the calibration window, and the assembled (motor-compensated) cloud written back
/// as a bag.
///
/// Target limo::bag, always built (ROS 1 bags need Debian's librosbag-storage-dev; without it
/// they are a clear error). This header includes no ROS header. Every function throws limo::Error:
/// kIo (cannot open or write), kParse (truncated, unindexed or corrupt bag, undecodable message),
/// kInvalidInput (missing or ambiguous topic, wrong type, streams that do not overlap).
///
/// Times: bag (receive) times and header stamps are seconds on the recording's clocks; point
/// times are absolute seconds on the clock the LidarStream settings select.

#include <cstdint>
#include <functional>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "limo/bag/storage.hpp"
#include "limo/core/config.hpp"
#include "limo/core/types.hpp"

namespace limo {

/// @brief Receives the fraction [0, 1] of a long read that is done. Called from the calling
/// thread, at most a few hundred times per read.
using ProgressCallback = std::function<void(double fraction)>;

/// @brief LiDAR message types the readers decode.
enum class LidarMessageType {
  kLivoxCustom,  ///< livox_ros_driver/CustomMsg or livox_ros_driver2/CustomMsg (same MD5)
  kPointCloud2,  ///< sensor_msgs/PointCloud2 with a per-point time field
};

/// @brief Motor message types the readers decode.
enum class MotorMessageType {
  kString,      ///< std_msgs/String "Position:<deg>,..." (the published LiMo-Calib rig)
  kJointState,  ///< sensor_msgs/JointState, position of a named joint or the first
  kFloat64,     ///< std_msgs/Float64
  kFloat32,     ///< std_msgs/Float32
  kStampedInt,  ///< any message "Header header" + one integer field (e.g. StampedInt32 counts)
};

const char* ToString(LidarMessageType v);
const char* ToString(MotorMessageType v);

/// @brief One topic of a bag.
struct BagTopic {
  std::string name;
  std::string datatype;
  std::string md5sum;  ///< ROS 1 only
  bag::MessageEncoding encoding = bag::MessageEncoding::kRos1;
  std::size_t messages = 0;
  double first_s = 0.0;                   ///< [s] receive time of the first message
  double last_s = 0.0;                    ///< [s] receive time of the last message
  std::optional<LidarMessageType> lidar;  ///< set when the topic is a LiDAR stream we decode
  std::optional<MotorMessageType> motor;  ///< set when the topic is a motor stream we decode
};

/// @brief What a bag holds, from its index (no message is decoded).
struct BagSummary {
  std::string path;
  bag::StorageFormat format = bag::StorageFormat::kRos1;
  std::uint64_t file_bytes = 0;
  double start_s = 0.0;  ///< [s] receive time of the first message
  double end_s = 0.0;    ///< [s] receive time of the last message
  std::size_t messages = 0;
  std::vector<BagTopic> topics;       ///< sorted by name
  std::vector<std::string> warnings;  ///< from the storage (a missing summary or metadata.yaml)
  double duration_s() const { return end_s - start_s; }
};

/// @brief The two streams of a read, resolved from the rig's topic names or by type.
struct BagStreams {
  std::string lidar_topic;
  LidarMessageType lidar_type = LidarMessageType::kLivoxCustom;
  std::string lidar_datatype;
  std::string motor_topic;
  MotorMessageType motor_type = MotorMessageType::kString;
  std::string motor_datatype;
  StampSource motor_stamp = StampSource::kReceive;  ///< resolved: kHeader or kReceive
};

/// @brief How the per-point times of a LiDAR stream were interpreted.
struct TimeInterpretation {
  std::string field;      ///< "offset_time" (CustomMsg) or the PointCloud2 field used
  std::string datatype;   ///< of that field, e.g. "float64", "uint32"
  std::string unit;       ///< "s", "ms", "us" or "ns"
  std::string reference;  ///< "absolute", "relative to header.stamp", "relative to timebase"
};

/// @brief One LiDAR message, decoded: L-frame points with absolute times.
struct LidarFrame {
  double receive_s = 0.0;             ///< [s] bag time of the message
  double stamp_s = 0.0;               ///< [s] header.stamp
  Scan scan;                          ///< points [m] in L, times [s] absolute, intensity
  std::vector<std::uint16_t> ring;    ///< per point: Livox `line`, PointCloud2 `ring`/`line`, or 0
  std::size_t dropped_zero = 0;       ///< no-return (0, 0, 0) points dropped
  std::size_t dropped_nonfinite = 0;  ///< NaN / Inf coordinates or time dropped
};

/// @brief One motor message, decoded. `raw` is the number as recorded (degrees of a String,
/// position of a JointState, counts of a stamped int); the rig's MotorModel turns it into theta.
struct MotorMessage {
  double receive_s = 0.0;                                      ///< [s] bag time
  double header_s = std::numeric_limits<double>::quiet_NaN();  ///< [s] NaN: the type has none
  double raw = 0.0;
};

/// @brief Streams the topics of one bag. Opening reads the index only; nothing else is held in
/// memory beyond the frame being decoded.
class BagReader {
 public:
  /// @throws limo::Error kIo (missing, unreadable), kParse (not a bag, unindexed, truncated)
  explicit BagReader(const std::string& path);
  ~BagReader();
  BagReader(const BagReader&) = delete;
  BagReader& operator=(const BagReader&) = delete;

  const BagSummary& summary() const;
  /// @brief The stored messages, for reading other topics as they are.
  const bag::MessageSource& source() const;

  /// @brief The bag times [begin, end] of the window that starts `start_s` after the bag's
  /// first message and lasts `duration_s` (0: to the end). A window at 0 starts before the first
  /// message (its time converted to seconds and back may round past it).
  std::pair<double, double> Window(double start_s, double duration_s) const;

  /// @brief The LiDAR and motor streams: the rig's topic names when set, otherwise the only
  /// topic of a decodable type. Throws kInvalidInput naming the candidates when there is none,
  /// more than one, a named topic is missing, or it has a type we cannot decode.
  BagStreams Resolve(const LidarStream& lidar, const MotorStream& motor) const;

  /// @brief Calls `frame` for each LiDAR message with a bag time in [begin_s, end_s], in bag
  /// order; `frame` returns false to stop. Throws kParse on a message that does not decode.
  /// @param time filled with how the point times were read (first frame with points decides)
  void ForEachLidarFrame(const BagStreams& streams,
                         const LidarStream& lidar,
                         double begin_s,
                         double end_s,
                         const std::function<bool(LidarFrame&)>& frame,
                         TimeInterpretation* time = nullptr,
                         const ProgressCallback& progress = {}) const;

  /// @brief Both streams in one pass over the bag (each chunk of a compressed bag decompressed
  /// once): `frame` for each LiDAR message with a bag time in [begin_s, end_s] as
  /// ForEachLidarFrame, and returned, the motor messages with a bag time from `motor_margin_s`
  /// before the first LiDAR message read to `motor_margin_s` after the last (none if no LiDAR
  /// message was read), as ReadMotor over that span gives them.
  std::vector<MotorMessage> ReadWindow(const BagStreams& streams,
                                       const LidarStream& lidar,
                                       const MotorStream& motor,
                                       double begin_s,
                                       double end_s,
                                       double motor_margin_s,
                                       const std::function<bool(LidarFrame&)>& frame,
                                       TimeInterpretation* time = nullptr,
                                       const ProgressCallback& progress = {}) const;

  /// @brief The motor messages with a bag time in [begin_s, end_s], in bag order.
  std::vector<MotorMessage> ReadMotor(const BagStreams& streams,
                                      const MotorStream& motor,
                                      double begin_s,
                                      double end_s) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

/// @brief Encoder samples from motor messages, stamped as `stamp` says (kHeader or kReceive).
/// Samples are sorted by stamp; samples with a stamp equal to the previous one are dropped.
/// @param dropped_duplicates,reordered optional counts of what was fixed
EncoderSamples ToEncoderSamples(const std::vector<MotorMessage>& messages,
                                StampSource stamp,
                                std::size_t* dropped_duplicates = nullptr,
                                std::size_t* reordered = nullptr);

/// @brief What ReadBag read.
struct BagReadInfo {
  BagStreams streams;
  TimeInterpretation time;
  std::size_t lidar_messages = 0;
  std::size_t motor_messages = 0;
  std::size_t points = 0;             ///< points kept (at most InputConfig::max_points)
  std::size_t dropped_zero = 0;       ///< no-return points dropped
  std::size_t dropped_nonfinite = 0;  ///< non-finite points dropped
  std::size_t motor_duplicates = 0;   ///< motor samples with a repeated stamp dropped
  std::size_t motor_reordered = 0;    ///< motor samples whose stamp went backwards (sorted)
  double window_begin_s = 0.0;        ///< [s] bag time of the first LiDAR message read
  double window_end_s = 0.0;          ///< [s] bag time of the last LiDAR message read
  bool stopped_at_max_points = false;
  std::vector<std::string> warnings;  ///< from the storage (a missing summary or metadata.yaml)
};

/// @brief A calibration's input read from a bag.
struct BagData {
  Scan scan;
  EncoderSamples encoder;
  BagReadInfo info;
};

/// @brief Reads the window InputConfig selects: LiDAR messages with a bag time from
/// start + input.start_s for input.duration_s (0: to the end), their first input.max_points
/// points (0: all), and the motor samples around them (2 s either side). Streams: memory
/// grows with the window, not with the bag. The result goes to Calibrate() as it is.
BagData ReadBag(const std::string& path,
                const Rig& rig,
                const InputConfig& input,
                const ProgressCallback& progress = {});

/// @brief What `limo inspect` reports.
struct BagInspection {
  BagSummary summary;
  std::optional<BagStreams> streams;  ///< empty when the topics cannot be resolved
  std::string streams_error;          ///< why, when empty
  // LiDAR stream
  double lidar_rate_hz = 0.0;
  double points_per_message = 0.0;
  std::size_t lidar_points = 0;
  std::size_t dropped_zero = 0;
  TimeInterpretation time;
  double lidar_point_span_s = 0.0;  ///< [s] first to last point time
  double lidar_latency_s = 0.0;     ///< [s] median of receive time - last point time
  // motor stream
  double motor_rate_hz = 0.0;
  double motor_max_gap_s = 0.0;     ///< [s] largest gap between consecutive motor stamps
  double motor_speed_mean = 0.0;    ///< [rad/s] signed, counter-clockwise positive (theta)
  double motor_speed_min = 0.0;     ///< [rad/s]
  double motor_speed_max = 0.0;     ///< [rad/s]
  double motor_rotation_rad = 0.0;  ///< [rad] |theta_end - theta_start| over the bag
  std::string motor_direction;      ///< "counter-clockwise", "clockwise", "both", "stopped"
  std::string motor_units_assumed;  ///< the units the speeds were computed with
  double motor_latency_s = 0.0;     ///< [s] median of receive time - motor stamp
  /// [s] median LiDAR (point time - receive time) minus median motor (stamp - receive time):
  /// how far the two stamp clocks disagree (0 when they are one clock with equal latency).
  double stamp_offset_s = 0.0;
  std::vector<std::string> warnings;  ///< things a user should act on
};

/// @brief Reads the whole bag once and summarises both streams. `rig` supplies topic names,
/// time settings and the motor model (its units; a rig with the default model is taken as
/// "as recorded": degrees for String, radians otherwise).
BagInspection InspectBag(const std::string& path,
                         const Rig& rig,
                         bool rig_given,
                         const ProgressCallback& progress = {});

/// @brief Options of WriteAssembledBag.
struct AssembleBagOptions {
  std::string topic = "/limo/points";  ///< topic of the assembled sensor_msgs/PointCloud2
  std::string frame_id = "base";       ///< frame of the assembled clouds
  bool copy_lidar = true;              ///< also copy the original LiDAR topic through
  /// The output's storage; empty: from the name (bag::ChooseBagOutput), else as the input (ROS 1
  /// for a ROS 1 bag, a rosbag2 MCAP directory for ROS 2).
  std::optional<bag::StorageFormat> format;
  /// ROS 1: none | lz4 | bz2; MCAP: zstd | lz4 | none; empty: the format's default (none, zstd)
  std::string compression;
  double max_encoder_gap_s = 0.1;  ///< [s] drop points in longer encoder gaps
  double min_range_m = 0.0;        ///< [m] drop closer points (0: keep all)
  double max_range_m = 0.0;        ///< [m] drop farther points (0: keep all)
};

/// @brief What WriteAssembledBag wrote.
struct AssembleBagReport {
  std::size_t frames = 0;            ///< assembled messages written
  std::size_t points = 0;            ///< points written
  std::size_t dropped_no_motor = 0;  ///< points without a motor angle (outside span or in a gap)
  std::size_t dropped_range = 0;
  std::size_t copied = 0;                                 ///< other messages copied through
  bag::StorageFormat format = bag::StorageFormat::kRos1;  ///< what was written
  /// Topics left out, each "name (type): why" (a type that cannot be converted between ROS 1
  /// and ROS 2 serialisation, e.g. for want of a message definition).
  std::vector<std::string> not_copied;
};

/// @brief Writes `output`: every message of `input` copied through, plus for each LiDAR frame a
/// sensor_msgs/PointCloud2 in the base frame (p_B = Rz(theta(t)) T_motor_lidar p_L, theta
/// interpolated per point) with fields x y z intensity (float32), time (float32, s relative to
/// the header stamp = the frame's first point time) and ring (uint16), as FAST-LIO's Velodyne
/// input reads them. The motor stream is read first (it must fit in memory: 16 bytes per
/// sample); the LiDAR stream is streamed. The file appears only when complete.
AssembleBagReport WriteAssembledBag(const std::string& input,
                                    const std::string& output,
                                    const Rig& rig,
                                    const AssembleBagOptions& options,
                                    const ProgressCallback& progress = {});

/// @brief Options of WriteSimulatedBag.
struct SimulatedBagOptions {
  LidarMessageType lidar = LidarMessageType::kLivoxCustom;
  std::string lidar_datatype = "livox_ros_driver2/CustomMsg";  ///< CustomMsg: v1 or v2 name
  std::string lidar_topic = "/livox/lidar";
  MotorMessageType motor = MotorMessageType::kString;
  std::string motor_topic = "/rotorpos";
  double frame_s = 0.1;  ///< [s] LiDAR message period
  /// The storage; empty: from the name (bag::ChooseBagOutput), else a rosbag2 MCAP directory.
  std::optional<bag::StorageFormat> format;
  std::string compression;  ///< as AssembleBagOptions::compression
};

/// @brief Writes a simulated scan and encoder stream as a bag (messages stamped at their last
/// point / sample time) and returns the motor model and streams a rig needs to read it back:
/// String records degrees, JointState / Float64 / Float32 radians, stamped int counts.
Rig WriteSimulatedBag(const std::string& path,
                      const Scan& scan,
                      const EncoderSamples& encoder,
                      const Rig& rig,
                      const SimulatedBagOptions& options);

namespace bag {

/// @brief The LiDAR message type of a topic from its MD5 sum (nullopt: not one limo reads).
std::optional<LidarMessageType> LidarTypeOf(const std::string& md5);
/// @brief The motor message type from its MD5 sum and, for header + integer types, its message
/// definition (nullopt: not one limo reads).
std::optional<MotorMessageType> MotorTypeOf(const std::string& md5, const std::string& definition);
/// The LiDAR / motor message type of a stored topic: ROS 1 by MD5, ROS 2 by type name (and, for
/// header + integer types, the definition).
std::optional<LidarMessageType> LidarTypeOf(const StoredTopic& topic);
std::optional<MotorMessageType> MotorTypeOf(const StoredTopic& topic);

}  // namespace bag
}  // namespace limo
