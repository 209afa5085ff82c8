// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Converting any message between ROS 1 serialisation and ROS 2 CDR, driven by the
/// message definitions the bags carry (a ROS 1 connection's `message_definition`, an MCAP
/// `ros2msg` schema: the .msg text, then each dependency after a line of 80 '=' and
/// `MSG: pkg/Type`). `limo assemble` uses it to copy every topic of a ROS 1 bag into a ROS 2 bag
/// and back.
///
/// The mapping is the one ros1_bridge makes: the same fields in the same order; ROS 1 `time` /
/// `duration` <-> builtin_interfaces/Time / Duration (int32 sec, uint32 nanosec: the same 8
/// bytes); ROS 1 std_msgs/Header (seq, stamp, frame_id) <-> ROS 2 std_msgs/Header (stamp,
/// frame_id): seq is dropped on the way to ROS 2 and 0 on the way back; bool, byte and char are
/// one byte copied as is; bounded arrays and strings of ROS 2 become unbounded ones in ROS 1.
///
/// Every read is bounds-checked and every count is checked against the bytes that remain before
/// anything is allocated: malformed input throws limo::Error(kParse), never reads past the buffer.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace limo::bag {

/// Which message definition language (and so which serialisation) a definition is written in.
enum class Dialect {
  kRos1,  ///< ROS 1 .msg (genmsg): `time`, `duration`, `Header`; serialised packed, little-endian
  kRos2,  ///< ROS 2 .msg (rosidl): bounded arrays and strings, default values; serialised as CDR
};

/// The kind of a field's elements.
enum class FieldKind : std::uint8_t {
  kBool,
  kInt8,   ///< int8, and ROS 1 `byte`
  kUint8,  ///< uint8, `char`, and ROS 2 `byte` (an octet)
  kInt16,
  kUint16,
  kInt32,
  kUint32,
  kInt64,
  kUint64,
  kFloat32,
  kFloat64,
  kString,
  kTime,      ///< ROS 1 `time` (uint32 secs, uint32 nsecs)
  kDuration,  ///< ROS 1 `duration` (int32 secs, int32 nsecs)
  kMessage,   ///< a nested message: MessageField::message is its index in MessageSchema::types
};

/// Whether a field is an array, and of which kind.
enum class ArrayKind : std::uint8_t {
  kNone,       ///< a single value
  kFixed,      ///< `T[N]`: N elements, no count on the wire
  kUnbounded,  ///< `T[]`: a uint32 count, then the elements
  kBounded,    ///< ROS 2 `T[<=N]`: as kUnbounded on the wire, at most N elements
};

/// One field of a message definition.
struct MessageField {
  std::string name;
  /// The element type as in a definition: the primitive's name ("float64", "byte", "time") or
  /// the nested message's full name "pkg/Type" (bare names resolved, ROS 2 "pkg/msg/Type" as
  /// "pkg/Type").
  std::string type;
  FieldKind kind = FieldKind::kUint8;
  int message = -1;  ///< kMessage: the index of the nested type in MessageSchema::types
  ArrayKind array = ArrayKind::kNone;
  std::uint32_t array_size = 0;    ///< kFixed: N; kBounded: the bound
  std::uint32_t string_bound = 0;  ///< ROS 2 `string<=N`: N (0: unbounded)
};

/// A constant of a message definition (`int32 X=5`): not serialised, kept for the definition
/// text and the ROS 1 MD5.
struct MessageConstant {
  std::string type;
  std::string name;
  std::string value;  ///< as written, trimmed (a string constant's whole text after '=')
};

/// What the ROS 1 <-> ROS 2 mapping does with a type (detected from its name and fields).
enum class TypeRole : std::uint8_t {
  kPlain,
  kRos1Header,  ///< ROS 1 std_msgs/Header: uint32 seq, time stamp, string frame_id
  kRos2Header,  ///< ROS 2 std_msgs/Header: builtin_interfaces/Time stamp, string frame_id
  kRos2Time,    ///< builtin_interfaces/Time or Duration: int32 sec, uint32 nanosec
};

/// One message type of a definition.
struct MessageType {
  std::string name;  ///< "pkg/Type"
  std::vector<MessageField> fields;
  std::vector<MessageConstant> constants;
  TypeRole role = TypeRole::kPlain;
  /// The fewest bytes a value of this type takes in the dialect's serialisation (saturated):
  /// counts are checked against it. A ROS 2 type with no field is one byte in CDR.
  std::size_t min_size = 0;
};

/// A parsed message definition: the message and every type it uses.
struct MessageSchema {
  Dialect dialect = Dialect::kRos1;
  /// types[0] is the message itself; the nested types follow in the order first used.
  std::vector<MessageType> types;
  const MessageType& root() const { return types.front(); }
};

/// Parses the definition of message `type` ("pkg/Type" or "pkg/msg/Type") from its text (the
/// .msg text, then each dependency after a line of '=' and `MSG: pkg/Type`). Comments, blank
/// lines and constants are skipped (constants are kept in MessageType::constants); ROS 2 default
/// values are skipped. A bare type name `Point` in package p means p/Point; ROS 1 `Header` means
/// std_msgs/Header. builtin_interfaces/Time and Duration (ROS 2) and std_msgs/Header (ROS 1)
/// are known without a section. Throws limo::Error(kParse) naming the type, the line and what is
/// wrong: a malformed line, `wstring` (not supported), a nested type with no section, a type
/// that contains itself, nesting deeper than 64 levels.
MessageSchema ParseMessageDefinition(const std::string& type,
                                     const std::string& text,
                                     Dialect dialect);

/// A ROS 1 serialised message of definition `ros1` (Dialect::kRos1) as ROS 2 CDR: the 4-byte
/// encapsulation header 00 01 00 00 (little-endian CDR, XCDR1), then the fields aligned to their
/// size. Throws limo::Error(kParse) on a truncated or corrupt message, or one with bytes left
/// over after its last field ("does not match its definition"); kInvalidInput if `ros1` is not
/// a ROS 1 schema.
std::vector<std::uint8_t> Ros1ToCdr(const MessageSchema& ros1,
                                    const std::uint8_t* data,
                                    std::size_t size);

/// A ROS 2 CDR message (with its encapsulation header; little- or big-endian XCDR1) of definition
/// `ros2` (Dialect::kRos2) as ROS 1 serialisation. Other encapsulations (PL_CDR, XCDR2) are
/// rejected with a clear kParse error; so are truncated or corrupt messages and bytes left over
/// after the last field (up to 3 zero bytes that pad the message to a multiple of 4, or the
/// padding the encapsulation options announce, are allowed). kInvalidInput if `ros2` is not a
/// ROS 2 schema.
std::vector<std::uint8_t> CdrToRos1(const MessageSchema& ros2,
                                    const std::uint8_t* data,
                                    std::size_t size);

/// The ros2msg schema text of the ROS 2 message a ROS 1 message of this definition converts to
/// (as Ros1ToCdr writes it): the same fields and constants, `time`/`duration` as
/// builtin_interfaces/Time/Duration, std_msgs/Header without seq, nested types by full name, then
/// every dependency (builtin_interfaces/Time included) after a line of 80 '=' and `MSG: pkg/Type`,
/// as rosbag2 writes them. Comments are not kept. Throws as ParseMessageDefinition.
std::string Ros2DefinitionFromRos1(const std::string& ros1_type, const std::string& ros1_text);

/// The reverse: the ROS 1 `message_definition` text of the ROS 1 message a ROS 2 message of this
/// definition converts to (as CdrToRos1 writes it): builtin_interfaces/Time/Duration as
/// `time`/`duration`, std_msgs/Header with seq, bounded arrays and strings unbounded, default
/// values dropped, the dependencies after a line of 80 '=' and `MSG: pkg/Type`.
std::string Ros1DefinitionFromRos2(const std::string& ros2_type, const std::string& ros2_text);

/// The ROS 1 md5sum of a ROS 1 definition (genmsg's algorithm: the MD5 of the constants and
/// fields, one per line, with each nested type replaced by its own md5sum), lower-case hex.
/// kInvalidInput if `ros1` is not a ROS 1 schema.
std::string Ros1Md5Sum(const MessageSchema& ros1);

/// The same from the type and the definition text. Throws as ParseMessageDefinition.
std::string Ros1Md5Sum(const std::string& ros1_type, const std::string& ros1_text);

/// "pkg/Type" -> "pkg/msg/Type" (a name already in that form is returned as is).
std::string Ros2TypeName(const std::string& ros1_type);

/// "pkg/msg/Type" -> "pkg/Type" (a name already in that form is returned as is).
std::string Ros1TypeName(const std::string& ros2_type);

/// The MD5 (RFC 1321) of some bytes, lower-case hex.
std::string Md5Hex(const void* data, std::size_t size);

}  // namespace limo::bag
