// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Decoders and encoders of the ROS1 serialised messages limo reads and writes, on bytes:
/// no ROS header is included, every read is bounds-checked (a short or corrupt message throws
/// limo::Error(kParse), never reads past the buffer), so they can be fuzzed directly and fed by
/// anything that has the bytes (a bag, a live subscription).
///
/// ROS1 serialisation: little-endian, no padding; strings and variable arrays are a uint32
/// length followed by the elements; fixed arrays have no length.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "limo/bag/bag.hpp"

namespace limo::bag {

/// livox_ros_driver/CustomMsg and livox_ros_driver2/CustomMsg share this MD5.
inline constexpr const char* kLivoxCustomMsgMd5 = "e4d6829bdfe657cb6c21a746c86b21a6";

/// Bounds-checked little-endian reader over one message.
class ByteReader {
 public:
  ByteReader(const std::uint8_t* data, std::size_t size) : data_(data), size_(size) {}
  std::uint8_t U8();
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
  std::uint32_t seq = 0;
  double stamp_s = 0.0;
  std::string frame_id;
};
Header ReadHeader(ByteReader* r);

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

/// sensor_msgs/PointCloud2 with x y z (float32/float64), optional intensity, ring/line and a
/// per-point time field (named by `lidar.time_field`, else the first of timestamp, t, time,
/// offset_time, time_stamp); unit and reference per `lidar` or detected (see LidarStream).
void DecodePointCloud2(const std::uint8_t* data,
                       std::size_t size,
                       const LidarStream& lidar,
                       LidarDecodeState* state,
                       LidarFrame* frame);

/// What a message definition says about a "Header header + one integer" message.
struct StampedIntLayout {
  bool valid = false;
  int bytes = 4;  ///< 1, 2, 4 or 8
  bool is_signed = true;
};
/// Parses a ROS message definition (the connection's message_definition): valid when its
/// fields are exactly `Header header` (or std_msgs/Header) followed by one integer field.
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

/// The value of a `Position:<deg>,...` string (also a bare number, or `name:value` pairs where
/// the first value is taken). Returns false when it holds no number.
bool ParsePositionString(const std::string& text, double* value);

/// Little-endian writer: the inverse of ByteReader, for the messages limo writes itself.
class ByteWriter {
 public:
  void U8(std::uint8_t v) { bytes_.push_back(v); }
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
  std::vector<std::uint8_t>& bytes() { return bytes_; }

 private:
  std::vector<std::uint8_t> bytes_;
};

void WriteHeader(ByteWriter* w, std::uint32_t seq, double stamp_s, const std::string& frame_id);

/// One livox CustomPoint.
struct LivoxPoint {
  std::uint32_t offset_time = 0;  ///< [ns] after timebase
  float x = 0, y = 0, z = 0;
  std::uint8_t reflectivity = 0, tag = 0, line = 0;
};

/// Serialises a livox CustomMsg (header.stamp = timebase, as livox_ros_driver2 does).
std::vector<std::uint8_t> EncodeLivoxCustom(std::uint32_t seq,
                                            std::uint64_t timebase_ns,
                                            const std::string& frame_id,
                                            const std::vector<LivoxPoint>& points);

/// Serialises a "Header header + int32 data" message.
std::vector<std::uint8_t> EncodeStampedInt32(std::uint32_t seq,
                                             double stamp_s,
                                             const std::string& frame_id,
                                             std::int32_t value);

/// Message definitions (as the drivers' .msg files, nested types appended) and MD5 sums of the
/// two non-standard types limo writes.
extern const char* const kLivoxCustomMsgDefinition;
extern const char* const kStampedInt32Definition;
inline constexpr const char* kStampedInt32Md5 = "e7344a45486eefa24d2f337265df37ce";

}  // namespace limo::bag
