// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Decoders and encoders of the messages limo reads and writes, on bytes, in ROS 1
/// serialisation and in ROS 2 CDR (cdr.hpp): no ROS header is included, every read is
/// bounds-checked (a short or corrupt message throws limo::Error(kParse), never reads past the
/// buffer), so they can be fuzzed directly and fed by anything that has the bytes (a bag of
/// either ROS, a live subscription). The functions without a MessageEncoding are ROS 1.
///
/// ROS1 serialisation: little-endian, no padding; strings and variable arrays are a uint32
/// length followed by the elements; fixed arrays have no length. ROS 2 (CDR): see cdr.hpp;
/// std_msgs/Header has no seq there (decoded as 0) and a signed int32 sec.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "limo/bag/bag.hpp"
#include "limo/bag/cdr.hpp"
#include "limo/bag/storage.hpp"  // MessageEncoding only: bag_messages does not link bag_storage

namespace limo::bag {

/// livox_ros_driver/CustomMsg and livox_ros_driver2/CustomMsg share this MD5.
inline constexpr const char* kLivoxCustomMsgMd5 = "e4d6829bdfe657cb6c21a746c86b21a6";

/// Bounds-checked little-endian reader over one message.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t U8();
  bool Bool() { return U8() != 0; }
  std::uint16_t U16();
  std::uint32_t U32();
  std::uint64_t U64();
  std::int32_t I32() { return static_cast<std::int32_t>(U32()); }
  float F32();
  double F64();
  std::string String();
  /// A uint32 element count, checked against the bytes left (each element >= min_bytes).
  std::uint32_t Count(std::size_t min_element_bytes);
  /// Returns a pointer to the next n bytes and skips them.
  const std::uint8_t* Take(std::size_t n);
  /// ROS 1 has no padding: a no-op (so that one decoder serves both encodings).
  void Align(std::size_t /*n*/) {}
  /// ROS 1 is little-endian, as the hosts are.
  bool swapped() const { return false; }
  std::size_t offset() const { return pos_; }
  std::size_t remaining() const { return size_ - pos_; }

 private:
  void Need(std::size_t n) const;
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_ = 0;
};

/// std_msgs/Header.
struct Header {
  std::uint32_t seq = 0;  ///< ROS 1 only (0 for ROS 2)
  double stamp_s = 0.0;
  std::string frame_id;
};
/// ROS 1 std_msgs/Header: uint32 seq, uint32 sec, uint32 nsec, string frame_id.
Header ReadHeader(ByteReader* r);
/// ROS 2 std_msgs/msg/Header: int32 sec, uint32 nanosec, string frame_id.
Header ReadHeader(CdrReader* r);

/// ROS time (sec, nsec) to seconds.
double ToSeconds(std::uint32_t sec, std::uint32_t nsec);

/// State kept across the frames of one stream, so that every frame is read the same way.
struct LidarDecodeState {
  bool decided = false;  ///< the time interpretation has been fixed by a frame with points
  TimeInterpretation time;
  // PointCloud2: resolved per-point time conversion
  double time_scale = 1.0;  ///< value * scale = seconds
  bool time_relative = true;
};

/// livox_ros_driver(2)/CustomMsg: point time = base + offset_time [ns], base = header.stamp or
/// timebase per `lidar.livox_time_base`. Drops (0, 0, 0) and non-finite points.
void DecodeLivoxCustom(const std::uint8_t* data,
                       std::size_t size,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame);
/// The same in either encoding: ROS 2 livox_ros_driver2/msg/CustomMsg (and
/// livox_interfaces/msg/CustomMsg, the same layout) in CDR, where a point takes 20 bytes in the
/// array (19 and the alignment of the next one's offset_time).
void DecodeLivoxCustom(const std::uint8_t* data,
                       std::size_t size,
                       MessageEncoding encoding,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame);

/// sensor_msgs/PointCloud2 with x y z (float32/float64), optional intensity, ring/line and a
/// per-point time field (named by `lidar.time_field`, else the first of timestamp, t, time,
/// offset_time, time_stamp); unit and reference per `lidar` or detected (see LidarStream).
void DecodePointCloud2(const std::uint8_t* data,
                       std::size_t size,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame);
/// The same in either encoding (ROS 2 sensor_msgs/msg/PointCloud2 in CDR). Point data with
/// is_bigendian set is read byte-swapped in CDR; in ROS 1 it is rejected (kParse), as before.
void DecodePointCloud2(const std::uint8_t* data,
                       std::size_t size,
                       MessageEncoding encoding,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame);

/// What a message definition says about a "Header header + one integer" message.
struct StampedIntLayout {
  bool valid = false;
  int bytes = 4;  ///< 1, 2, 4 or 8
  bool is_signed = true;
};
/// Parses a ROS message definition (a ROS 1 connection's message_definition, or a ROS 2
/// `ros2msg` schema with its `====` / `MSG: pkg/Type` dependency sections): valid when its
/// fields are exactly `Header header` (or std_msgs/Header, std_msgs/msg/Header) followed by one
/// integer field.
StampedIntLayout ParseStampedIntDefinition(const std::string& definition);

/// Decodes one motor message into `out` (raw value and header stamp); `joint` selects a
/// JointState joint by name (empty: the first). Throws kParse on a malformed message and
/// kInvalidInput on a valid message without the value (no such joint, empty position, a
/// String without a number).
void DecodeMotor(MotorMessageType type,
                 const StampedIntLayout& layout,
                 const std::uint8_t* data,
                 std::size_t size,
                 const std::string& joint,
                 MotorMessage* out);
/// The same in either encoding (ROS 2: std_msgs/msg/String, sensor_msgs/msg/JointState,
/// std_msgs/msg/Float64, std_msgs/msg/Float32, a Header + one integer, in CDR).
void DecodeMotor(MotorMessageType type,
                 const StampedIntLayout& layout,
                 const std::uint8_t* data,
                 std::size_t size,
                 MessageEncoding encoding,
                 const std::string& joint,
                 MotorMessage* out);

/// The LiDAR type of a ROS 2 topic type: livox_ros_driver2/msg/CustomMsg,
/// livox_interfaces/msg/CustomMsg (the ROS 2 driver of Livox's older lidars; the same layout)
/// and, when `definition` (the ros2msg schema) has the Livox fields, any other `*/msg/CustomMsg`
/// (copies of the message under another package name); sensor_msgs/msg/PointCloud2.
std::optional<LidarMessageType> LidarTypeOfRos2(const std::string& type,
                                                const std::string& definition = {});
/// The motor type of a ROS 2 topic type: std_msgs/msg/String, sensor_msgs/msg/JointState,
/// std_msgs/msg/Float64, std_msgs/msg/Float32, and a Header + one integer: any type whose
/// ros2msg `definition` says so (ParseStampedIntDefinition), or, with no definition (Humble's
/// sqlite3 stores none), limo's own kStampedInt32Type.ros2_type.
std::optional<MotorMessageType> MotorTypeOfRos2(const std::string& type,
                                                const std::string& definition);
/// The layout of a ROS 2 stamped-integer topic: from its definition, or for limo's own type
/// without one, int32.
StampedIntLayout StampedIntLayoutOfRos2(const std::string& type, const std::string& definition);

/// The value of a `Position:<deg>,...` string (also a bare number, or `name:value` pairs where
/// the first value is taken). Returns false when it holds no number.
bool ParsePositionString(const std::string& text, double* value);

/// Little-endian writer: the inverse of ByteReader, for the messages limo writes itself.
class ByteWriter {
 public:
  void U8(std::uint8_t v) { bytes_.push_back(v); }
  void Bool(bool v) { bytes_.push_back(v ? 1 : 0); }
  void U16(std::uint16_t v) { Put(&v, 2); }
  void U32(std::uint32_t v) { Put(&v, 4); }
  void U64(std::uint64_t v) { Put(&v, 8); }
  void I32(std::int32_t v) { Put(&v, 4); }
  void F32(float v) { Put(&v, 4); }
  void F64(double v) { Put(&v, 8); }
  void String(const std::string& s) {
    U32(static_cast<std::uint32_t>(s.size()));
    Put(s.data(), s.size());
  }
  void Put(const void* p, std::size_t n) {
    const auto* b = static_cast<const std::uint8_t*>(p);
    bytes_.insert(bytes_.end(), b, b + n);
  }
  /// ROS 1 has no padding: a no-op.
  void Align(std::size_t /*n*/) {}
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

/// ROS 1 std_msgs/Header from seconds (split into sec and a rounded nsec).
void WriteHeader(ByteWriter* w, std::uint32_t seq, double stamp_s, const std::string& frame_id);
/// ROS 2 std_msgs/msg/Header (no seq) from seconds.
void WriteHeader(CdrWriter* w, double stamp_s, const std::string& frame_id);
/// Seconds split into (sec, nsec) as WriteHeader does (nsec rounded, < 1e9).
void SplitStamp(double stamp_s, std::uint32_t* sec, std::uint32_t* nsec);

/// One livox CustomPoint.
struct LivoxPoint {
  std::uint32_t offset_time = 0;  ///< [ns] after timebase
  float x = 0, y = 0, z = 0;
  std::uint8_t reflectivity = 0, tag = 0, line = 0;
};

/// Serialises a livox CustomMsg (header.stamp = timebase, as livox_ros_driver2 does); `seq` is
/// not written in CDR.
std::vector<std::uint8_t> EncodeLivoxCustom(std::uint32_t seq,
                                            std::uint64_t timebase_ns,
                                            const std::string& frame_id,
                                            const std::vector<LivoxPoint>& points,
                                            MessageEncoding encoding = MessageEncoding::kRos1);

/// Serialises a "Header header + int32 data" message (kStampedInt32Type).
std::vector<std::uint8_t> EncodeStampedInt32(std::uint32_t seq,
                                             double stamp_s,
                                             const std::string& frame_id,
                                             std::int32_t value,
                                             MessageEncoding encoding = MessageEncoding::kRos1);

/// Serialises a sensor_msgs/JointState with `names` and `positions` (velocity and effort
/// empty).
std::vector<std::uint8_t> EncodeJointState(std::uint32_t seq,
                                           double stamp_s,
                                           const std::string& frame_id,
                                           const std::vector<std::string>& names,
                                           const std::vector<double>& positions,
                                           MessageEncoding encoding = MessageEncoding::kRos1);

/// Serialises a std_msgs/String.
std::vector<std::uint8_t> EncodeString(const std::string& data,
                                       MessageEncoding encoding = MessageEncoding::kRos1);
/// Serialises a std_msgs/Float64.
std::vector<std::uint8_t> EncodeFloat64(double data,
                                        MessageEncoding encoding = MessageEncoding::kRos1);
/// Serialises a std_msgs/Float32.
std::vector<std::uint8_t> EncodeFloat32(float data,
                                        MessageEncoding encoding = MessageEncoding::kRos1);

/// Message definitions (as the drivers' .msg files, nested types appended) and MD5 sums of the
/// two non-standard types limo writes.
extern const char* const kLivoxCustomMsgDefinition;
extern const char* const kStampedInt32Definition;
inline constexpr const char* kStampedInt32Md5 = "e7344a45486eefa24d2f337265df37ce";

/// What a writer needs to declare a topic of a type limo writes, in either ROS, without ROS
/// headers: the ROS 1 type, MD5 and message_definition (as ros::message_traits gives them for
/// Debian's generated headers), and the ROS 2 type and `ros2msg` schema text (the .msg file of
/// ROS 2 Jazzy, then for each dependency, depth first, in sorted order, a newline, a line of 80
/// '=', `MSG: pkg/Type` and its .msg text, as rosbag2 writes it).
struct MessageTypeInfo {
  const char* ros1_type;
  const char* ros1_md5;
  const char* ros1_definition;
  const char* ros2_type;
  const char* ros2_definition;
};
/// livox_ros_driver2 CustomMsg (ROS 1 type livox_ros_driver2/CustomMsg).
extern const MessageTypeInfo kLivoxCustomMsgType;
extern const MessageTypeInfo kPointCloud2Type;
extern const MessageTypeInfo kJointStateType;
extern const MessageTypeInfo kStringType;
extern const MessageTypeInfo kFloat64Type;
extern const MessageTypeInfo kFloat32Type;
/// "Header header + int32 data": ROS 1 fast_lio/StampedInt32, ROS 2 limo_msgs/msg/StampedInt32.
extern const MessageTypeInfo kStampedInt32Type;

}  // namespace limo::bag
