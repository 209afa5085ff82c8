// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The definition-driven transcoder between ROS 1 serialisation and ROS 2 CDR
// (limo/bag/transcode.hpp): the definition parser; the ROS 1 md5sum against Debian's ROS 1
// message headers; ROS 1 -> CDR -> ROS 1 on messages serialised by Debian's roscpp_serialization;
// CDR -> ROS 1 -> CDR on the real rosbag2 recordings of data/ros2 (schemas from the
// MCAP files, messages from the sqlite3 copies); big-endian CDR, hand-computed CDR bytes, and
// damage (truncation at every byte, garbage, trailing bytes, other encapsulations, missing or
// recursive types).

#include "limo/bag/transcode.hpp"

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <map>
#include <string>
#include <vector>

#include "limo/core/error.hpp"
#include "npm/npm_run.hpp"

#ifdef LIMO_HAVE_ROSBAG
#include <geometry_msgs/TransformStamped.h>
#include <ros/serialization.h>
#include <sensor_msgs/Image.h>
#include <sensor_msgs/Imu.h>
#include <sensor_msgs/JointState.h>
#include <sensor_msgs/PointCloud2.h>
#include <std_msgs/Header.h>
#include <std_msgs/String.h>
#include <tf2_msgs/TFMessage.h>
#endif

namespace limo::bag {
namespace {

using Bytes = std::vector<std::uint8_t>;

const std::string kRos2Data = LIMO_DATA_DIR "/ros2";

/// Runs `f`; expects a limo::Error of `code` whose message contains every one of `parts`.
template <class F>
void ExpectError(F f, ErrorCode code, const std::vector<std::string>& parts) {
  try {
    f();
    ADD_FAILURE() << "no error thrown";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    for (const std::string& p : parts) {
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << "'" << p << "' missing from: " << e.what();
    }
  }
}

Bytes Ros1(const MessageSchema& s2, const Bytes& cdr) {
  return CdrToRos1(s2, cdr.data(), cdr.size());
}
Bytes Cdr(const MessageSchema& s1, const Bytes& ros1) {
  return Ros1ToCdr(s1, ros1.data(), ros1.size());
}

// ---------------------------------------------------------------------------------------------
// MD5 and type names.
// ---------------------------------------------------------------------------------------------

TEST(Md5, Rfc1321Vectors) {
  const std::pair<std::string, std::string> kVectors[] = {
      {"", "d41d8cd98f00b204e9800998ecf8427e"},
      {"a", "0cc175b9c0f1b6a831c399e269772661"},
      {"abc", "900150983cd24fb0d6963f7d28e17f72"},
      {"message digest", "f96b697d7cb7938d525a2f31aaf161d0"},
      {"abcdefghijklmnopqrstuvwxyz", "c3fcd3d76192e4007dfb496cca67e13b"},
      {"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789",
       "d174ab98d277d9f5a5611c2c9f419d9f"},
      {"12345678901234567890123456789012345678901234567890123456789012345678901234567890",
       "57edf4a22be3c955ac49da2e2107b67a"},
      {"The quick brown fox jumps over the lazy dog", "9e107d9d372bb6826bd81d3542a419d6"},
  };
  for (const auto& [text, md5] : kVectors) EXPECT_EQ(Md5Hex(text.data(), text.size()), md5) << text;
  // Lengths around the 55/56/64-byte padding boundaries give distinct digests.
  std::map<std::string, int> seen;
  for (int n = 50; n < 140; ++n) {
    const std::string s(static_cast<std::size_t>(n), 'x');
    EXPECT_EQ(seen[Md5Hex(s.data(), s.size())]++, 0);
  }
}

TEST(TypeNames, Ros1AndRos2) {
  EXPECT_EQ(Ros2TypeName("sensor_msgs/Imu"), "sensor_msgs/msg/Imu");
  EXPECT_EQ(Ros2TypeName("sensor_msgs/msg/Imu"), "sensor_msgs/msg/Imu");
  EXPECT_EQ(Ros1TypeName("sensor_msgs/msg/Imu"), "sensor_msgs/Imu");
  EXPECT_EQ(Ros1TypeName("sensor_msgs/Imu"), "sensor_msgs/Imu");
  EXPECT_EQ(Ros1TypeName("example/srv/Foo"), "example/srv/Foo");
}

// ---------------------------------------------------------------------------------------------
// The parser.
// ---------------------------------------------------------------------------------------------

TEST(Parse, FieldsArraysConstantsCommentsAndDefaults) {
  const std::string text =
      "# a comment\n"
      "  \n"
      "int32 X=5  # a constant\n"
      "string S = a#b=c   \n"
      "uint8[] data   # bytes\n"
      "float64[9] covariance\n"
      "int16[<=3] bounded\n"
      "string<=10 name \"dflt\"\n"
      "string<=4[<=2] names\n"
      "int32 count 7\n"
      "Point p\n"
      "geometry_msgs/msg/Point q\n"
      "================================================================================\n"
      "MSG: geometry_msgs/Point\n"
      "float64 x\nfloat64 y\nfloat64 z\n";
  const MessageSchema s = ParseMessageDefinition("geometry_msgs/msg/Thing", text, Dialect::kRos2);
  ASSERT_EQ(s.types.size(), 2u);
  const MessageType& t = s.root();
  EXPECT_EQ(t.name, "geometry_msgs/Thing");
  ASSERT_EQ(t.constants.size(), 2u);
  EXPECT_EQ(t.constants[0].value, "5");
  EXPECT_EQ(t.constants[1].name, "S");
  EXPECT_EQ(t.constants[1].value, "a#b=c");
  ASSERT_EQ(t.fields.size(), 8u);
  EXPECT_EQ(t.fields[0].array, ArrayKind::kUnbounded);
  EXPECT_EQ(t.fields[1].array, ArrayKind::kFixed);
  EXPECT_EQ(t.fields[1].array_size, 9u);
  EXPECT_EQ(t.fields[2].array, ArrayKind::kBounded);
  EXPECT_EQ(t.fields[2].array_size, 3u);
  EXPECT_EQ(t.fields[3].kind, FieldKind::kString);
  EXPECT_EQ(t.fields[3].string_bound, 10u);
  EXPECT_EQ(t.fields[4].string_bound, 4u);
  EXPECT_EQ(t.fields[4].array, ArrayKind::kBounded);
  EXPECT_EQ(t.fields[5].name, "count");
  EXPECT_EQ(t.fields[6].type, "geometry_msgs/Point");
  EXPECT_EQ(t.fields[6].message, 1);
  EXPECT_EQ(t.fields[7].message, 1);
  EXPECT_EQ(s.types[1].min_size, 24u);
}

TEST(Parse, Ros2ConstantsBecomeRos1Constants) {
  const std::string def1 = Ros1DefinitionFromRos2(
      "a/msg/B", "string<=8 NAME=\"x # y = z\"\nstring EMPTY=''\nint8 K = -3 # c\nint8 k 4\n");
  EXPECT_EQ(def1, "string NAME=x # y = z\nstring EMPTY=\nint8 K=-3\nint8 k\n");
  const MessageSchema s1 = ParseMessageDefinition("a/B", def1, Dialect::kRos1);
  ASSERT_EQ(s1.root().constants.size(), 3u);
  EXPECT_EQ(s1.root().constants[0].value, "x # y = z");
  EXPECT_EQ(s1.root().constants[1].value, "");
}

TEST(Parse, Ros1HeaderTimeAndBareNames) {
  const std::string text =
      "Header header\ntime t\nduration d\nbyte b\nchar c\nQuaternion q\n"
      "================================================================================\n"
      "MSG: std_msgs/Header\nuint32 seq\ntime stamp\nstring frame_id\n"
      "================================================================================\n"
      "MSG: geometry_msgs/Quaternion\nfloat64 x\nfloat64 y\nfloat64 z\nfloat64 w\n";
  const MessageSchema s = ParseMessageDefinition("geometry_msgs/Foo", text, Dialect::kRos1);
  ASSERT_EQ(s.types.size(), 3u);
  EXPECT_EQ(s.types[1].name, "std_msgs/Header");
  EXPECT_EQ(s.types[1].role, TypeRole::kRos1Header);
  EXPECT_EQ(s.root().fields[1].kind, FieldKind::kTime);
  EXPECT_EQ(s.root().fields[2].kind, FieldKind::kDuration);
  EXPECT_EQ(s.root().fields[3].kind, FieldKind::kInt8);
  EXPECT_EQ(s.root().fields[4].kind, FieldKind::kUint8);
  EXPECT_EQ(s.root().fields[5].type, "geometry_msgs/Quaternion");
  // std_msgs/Header is known without its section in ROS 1; builtin_interfaces/Time in ROS 2.
  EXPECT_EQ(ParseMessageDefinition("a/B", "Header h", Dialect::kRos1).types[1].role,
            TypeRole::kRos1Header);
  const MessageSchema r2 = ParseMessageDefinition(
      "a/msg/B", "builtin_interfaces/Time t\nbuiltin_interfaces/Duration d", Dialect::kRos2);
  EXPECT_EQ(r2.types[1].role, TypeRole::kRos2Time);
  EXPECT_EQ(r2.types[2].role, TypeRole::kRos2Time);
}

TEST(Parse, ErrorsNameTheTypeTheLineAndWhatIsWrong) {
  ExpectError([] { ParseMessageDefinition("a/B", "int32 x\nfoo/Bar y\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"a/B", "unknown nested type", "foo/Bar"});
  ExpectError([] { ParseMessageDefinition("a/B", "int32 x\nint32 y 5\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"a/B", "line 2", "default"});
  ExpectError([] { ParseMessageDefinition("a/B", "int32\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"line 1", "no name"});
  ExpectError([] { ParseMessageDefinition("a/B", "wstring w\n", Dialect::kRos2); },
              ErrorCode::kParse,
              {"wstring", "not supported"});
  ExpectError([] { ParseMessageDefinition("a/B", "int32[x] v\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"array size"});
  ExpectError([] { ParseMessageDefinition("a/B", "int32[<=3] v\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"bounded"});
  ExpectError([] { ParseMessageDefinition("a/B", "int32[99999999999] v\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"array size"});
  ExpectError([] { ParseMessageDefinition("a/B", "a/b/c/D v\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"not a valid type name"});
  ExpectError([] { ParseMessageDefinition("a/B", "time T=5\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"constant"});
  ExpectError([] { ParseMessageDefinition("a/B", "int32 x\n=====\nint32 y\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"line 3", "MSG:"});
  ExpectError([] { ParseMessageDefinition("a/B", "int32 x\n=====\nMSG: a b/C\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"line 3", "pkg/Type"});
  // Found by fuzz_transcode: a qualified name is not matched to a section of another package
  // by its short name (that gave a type named "st\x80_msgs/Header").
  ExpectError(
      [] {
        ParseMessageDefinition(
            "a/msg/B", "std_msgs/Header h\n=====\nMSG: st\x80_msgs/Header\n", Dialect::kRos2);
      },
      ErrorCode::kParse,
      {"pkg/Type"});
  ExpectError(
      [] {
        ParseMessageDefinition(
            "a/msg/B", "std_msgs/Header h\n=====\nMSG: other/Header\n", Dialect::kRos2);
      },
      ErrorCode::kParse,
      {"unknown nested type std_msgs/Header"});
  // A bare name of another package's section (rosbag2 copies each dependency as written).
  EXPECT_EQ(ParseMessageDefinition(
                "a/msg/B", "Header h\n=====\nMSG: std_msgs/Header\nint8 x\n", Dialect::kRos2)
                .types[1]
                .name,
            "std_msgs/Header");
  // A type that contains itself, directly or through another.
  ExpectError([] { ParseMessageDefinition("a/B", "B again\n", Dialect::kRos1); },
              ErrorCode::kParse,
              {"contains itself"});
  ExpectError(
      [] {
        ParseMessageDefinition(
            "a/B", "C c\n=====\nMSG: a/C\nD d\n=====\nMSG: a/D\nB[] b\n", Dialect::kRos2);
      },
      ErrorCode::kParse,
      {"contains itself", "a/B -> a/C -> a/D -> a/B"});
  // Nesting deeper than 64 levels.
  std::string deep = "T0 t\n";
  for (int i = 0; i < 70; ++i) {
    deep += "=====\nMSG: a/T" + std::to_string(i) + "\nT" + std::to_string(i + 1) + " t\n";
  }
  deep += "=====\nMSG: a/T70\nint32 x\n";
  ExpectError([&] { ParseMessageDefinition("a/B", deep, Dialect::kRos1); },
              ErrorCode::kParse,
              {"deeper than 64"});
}

// ---------------------------------------------------------------------------------------------
// Hand-computed bytes, big-endian CDR, damage.
// ---------------------------------------------------------------------------------------------

TEST(Transcode, HandComputedCdrAlignmentAndStrings) {
  const MessageSchema s1 =
      ParseMessageDefinition("a/B",
                             "uint8 a\nfloat64 b\nstring s\nint16[] v\nuint8 c\n"
                             "float64[] e\nuint8 d\n",
                             Dialect::kRos1);
  const Bytes ros1 = {0x07,                                           // a
                      0,    0, 0, 0, 0,    0,    0xf0, 0x3f,          // b = 1.0
                      2,    0, 0, 0, 'h',  'i',                       // s
                      2,    0, 0, 0, 0x01, 0x02, 0x03, 0x04,          // v
                      0x09,                                           // c
                      0,    0, 0, 0,                                  // e (empty)
                      0x0a};                                          // d
  const Bytes cdr = {0x00, 0x01, 0x00, 0x00,                          // encapsulation
                     0x07, 0,    0,    0,    0,    0,    0,    0,     // a + padding to 8
                     0,    0,    0,    0,    0,    0,    0xf0, 0x3f,  // b
                     3,    0,    0,    0,    'h',  'i',  0,           // s with its NUL
                     0,                                               // padding to 4
                     2,    0,    0,    0,    0x01, 0x02, 0x03, 0x04,  // v
                     0x09, 0,    0,    0,                             // c + padding to 4
                     0,    0,    0,    0,                             // e: no alignment
                     0x0a};                                           // d, no tail padding
  EXPECT_EQ(Cdr(s1, ros1), cdr);
  const MessageSchema s2 = ParseMessageDefinition(
      "a/msg/B",
      Ros2DefinitionFromRos1("a/B",
                             "uint8 a\nfloat64 b\nstring s\nint16[] v\nuint8 c\n"
                             "float64[] e\nuint8 d\n"),
      Dialect::kRos2);
  EXPECT_EQ(Ros1(s2, cdr), ros1);
  // The same message in big-endian CDR.
  const Bytes be = {0x00, 0x00, 0x00, 0x00, 0x07, 0,    0,    0, 0, 0,   0,   0, 0x3f, 0xf0, 0,
                    0,    0,    0,    0,    0,    0,    0,    0, 3, 'h', 'i', 0, 0,    0,    0,
                    0,    2,    0x02, 0x01, 0x04, 0x03, 0x09, 0, 0, 0,   0,   0, 0,    0,    0x0a};
  EXPECT_EQ(Ros1(s2, be), ros1);
  // Padding bytes that pad the message to a multiple of 4 (some DDS implementations add them).
  Bytes padded = cdr;
  padded.resize(cdr.size() + 3, 0);
  EXPECT_EQ(Ros1(s2, padded), ros1);
}

TEST(Transcode, StdMsgsStringAndEmptyTypes) {
  const MessageSchema s1 = ParseMessageDefinition("std_msgs/String", "string data", Dialect::kRos1);
  EXPECT_EQ(Cdr(s1, Bytes({2, 0, 0, 0, 'h', 'i'})), Bytes({0, 1, 0, 0, 3, 0, 0, 0, 'h', 'i', 0}));
  // ROS 2 gives a message with no field one uint8; ROS 1 nothing.
  const MessageSchema e1 = ParseMessageDefinition("std_msgs/Empty", "", Dialect::kRos1);
  const MessageSchema e2 =
      ParseMessageDefinition("std_msgs/msg/Empty", "# nothing", Dialect::kRos2);
  EXPECT_EQ(Cdr(e1, Bytes()), Bytes({0, 1, 0, 0, 0}));
  EXPECT_EQ(Ros1(e2, Bytes({0, 1, 0, 0, 0})), Bytes());
  // An array of empty messages: its count is bounded, not the bytes.
  const MessageSchema many =
      ParseMessageDefinition("a/B", "C[] c\n=====\nMSG: a/C\n", Dialect::kRos1);
  EXPECT_EQ(Cdr(many, Bytes({3, 0, 0, 0})), Bytes({0, 1, 0, 0, 3, 0, 0, 0, 0, 0, 0}));
  ExpectError([&] { Cdr(many, Bytes({0xff, 0xff, 0xff, 0xff})); }, ErrorCode::kParse, {"no data"});
}

TEST(Transcode, HeaderSeqIsDroppedAndRestored) {
  const std::string def = "Header header\nint32 x\n";
  const MessageSchema s1 = ParseMessageDefinition("a/B", def, Dialect::kRos1);
  const Bytes ros1 = {7, 0, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 1, 0, 0, 0, 'f', 5, 0, 0, 0};
  const Bytes cdr = {0, 1, 0, 0, 1, 0, 0, 0, 2, 0, 0, 0, 2, 0, 0, 0, 'f', 0, 0, 0, 5, 0, 0, 0};
  EXPECT_EQ(Cdr(s1, ros1), cdr);
  const std::string def2 = Ros2DefinitionFromRos1("a/B", def);
  EXPECT_NE(def2.find("MSG: std_msgs/Header\nbuiltin_interfaces/Time stamp\nstring frame_id\n"),
            std::string::npos)
      << def2;
  EXPECT_NE(def2.find("MSG: builtin_interfaces/Time\nint32 sec\nuint32 nanosec\n"),
            std::string::npos)
      << def2;
  Bytes back = ros1;
  back[0] = 0;  // seq: ROS 2 has none
  EXPECT_EQ(Ros1(ParseMessageDefinition("a/msg/B", def2, Dialect::kRos2), cdr), back);
}

TEST(Transcode, OtherEncapsulationsAndLeftoverBytesAreClearErrors) {
  const MessageSchema s2 = ParseMessageDefinition("a/msg/B", "int32 x", Dialect::kRos2);
  ExpectError(
      [&] {
        Ros1(s2, Bytes({0, 3, 0, 0, 1, 0, 0, 0}));
      },
      ErrorCode::kParse,
      {"a/B", "PL_CDR"});
  ExpectError([&] { Ros1(s2, Bytes({0, 7, 0, 0, 1, 0, 0, 0})); }, ErrorCode::kParse, {"XCDR2"});
  ExpectError([&] { Ros1(s2, Bytes({0, 1, 0})); }, ErrorCode::kParse, {"no header"});
  ExpectError(
      [&] {
        Ros1(s2, Bytes({5, 1, 0, 0, 1, 0, 0, 0}));
      },
      ErrorCode::kParse,
      {"not a CDR message"});
  ExpectError(
      [&] {
        Ros1(s2, Bytes({0, 1, 0, 0, 1, 0, 0, 0, 1, 2, 3, 4, 5}));
      },
      ErrorCode::kParse,
      {"left over", "does not match its definition"});
  ExpectError(
      [&] {
        Ros1(s2, Bytes({0, 1, 0, 0, 1, 0, 0, 0, 1}));
      },
      ErrorCode::kParse,
      {"does not match its definition"});
  const MessageSchema s1 = ParseMessageDefinition("a/B", "int32 x", Dialect::kRos1);
  ExpectError(
      [&] {
        Cdr(s1, Bytes({1, 0, 0, 0, 0}));
      },
      ErrorCode::kParse,
      {"a/B", "1 bytes left over", "does not match its definition"});
  ExpectError(
      [&] {
        Cdr(s1, Bytes({1, 0}));
      },
      ErrorCode::kParse,
      {"a/B", "field a/B.x", "truncated"});
  ExpectError([&] { Ros1ToCdr(s2, nullptr, 0); }, ErrorCode::kInvalidInput, {"ROS 2"});
  ExpectError([&] { CdrToRos1(s1, nullptr, 0); }, ErrorCode::kInvalidInput, {"ROS 1"});
  // A huge count is rejected before anything is allocated.
  const MessageSchema v1 = ParseMessageDefinition("a/B", "float64[] v", Dialect::kRos1);
  ExpectError(
      [&] {
        Cdr(v1, Bytes({0xff, 0xff, 0xff, 0x7f, 0, 0, 0, 0}));
      },
      ErrorCode::kParse,
      {"2147483647 elements", "only 4 bytes follow"});
  const MessageSchema f1 = ParseMessageDefinition("a/B", "float64[4000000000] v", Dialect::kRos1);
  ExpectError([&] { Cdr(f1, Bytes(16, 0)); }, ErrorCode::kParse, {"4000000000 elements"});
  const MessageSchema str1 = ParseMessageDefinition("a/B", "string[] v", Dialect::kRos1);
  ExpectError(
      [&] {
        Cdr(str1, Bytes({1, 0, 0, 0, 0xff, 0xff, 0xff, 0xff}));
      },
      ErrorCode::kParse,
      {"string", "claims 4294967295 bytes"});
}

// ---------------------------------------------------------------------------------------------
// The real rosbag2 recordings: schemas from the MCAP files, messages from the sqlite3 copies.
// ---------------------------------------------------------------------------------------------

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot open " + path);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// The ros2msg schemas of an MCAP file by type name: its top-level Schema records (the summary
/// repeats them outside the chunks).
std::map<std::string, std::string> McapSchemas(const std::string& path) {
  const std::string d = ReadFile(path);
  auto u16 = [&](std::size_t at) {
    std::uint16_t v;
    std::memcpy(&v, d.data() + at, 2);
    return v;
  };
  auto u32 = [&](std::size_t at) {
    std::uint32_t v;
    std::memcpy(&v, d.data() + at, 4);
    return v;
  };
  std::map<std::string, std::string> out;
  std::size_t p = 8;
  while (p + 9 <= d.size()) {
    const auto op = static_cast<std::uint8_t>(d[p]);
    std::uint64_t len;
    std::memcpy(&len, d.data() + p + 1, 8);
    if (len > d.size() - p - 9) break;
    const std::size_t b = p + 9;
    if (op == 0x03) {
      std::size_t q = b + 2;
      (void)u16(b);
      const std::string name = d.substr(q + 4, u32(q));
      q += 4 + name.size();
      const std::string encoding = d.substr(q + 4, u32(q));
      q += 4 + encoding.size();
      if (encoding == "ros2msg") out.emplace(name, d.substr(q + 4, u32(q)));
    }
    p = b + len;
  }
  return out;
}

struct StoredCdr {
  std::string topic;
  std::string type;
  Bytes data;
};

std::vector<StoredCdr> Db3Messages(const std::string& path) {
  sqlite3* db = nullptr;
  std::vector<StoredCdr> out;
  if (sqlite3_open_v2(("file:" + path + "?immutable=1").c_str(),
                      &db,
                      SQLITE_OPEN_READONLY | SQLITE_OPEN_URI,
                      nullptr) != SQLITE_OK) {
    sqlite3_close(db);
    ADD_FAILURE() << "cannot open " << path;
    return out;
  }
  sqlite3_stmt* st = nullptr;
  const char* sql =
      "SELECT t.name, t.type, m.data FROM messages m JOIN topics t ON m.topic_id = t.id "
      "ORDER BY m.id";
  EXPECT_EQ(sqlite3_prepare_v2(db, sql, -1, &st, nullptr), SQLITE_OK) << sqlite3_errmsg(db);
  while (st != nullptr && sqlite3_step(st) == SQLITE_ROW) {
    StoredCdr m;
    m.topic = reinterpret_cast<const char*>(sqlite3_column_text(st, 0));
    m.type = reinterpret_cast<const char*>(sqlite3_column_text(st, 1));
    const auto* blob = static_cast<const std::uint8_t*>(sqlite3_column_blob(st, 2));
    m.data.assign(blob, blob + sqlite3_column_bytes(st, 2));
    out.push_back(std::move(m));
  }
  sqlite3_finalize(st);
  sqlite3_close(db);
  return out;
}

/// CDR -> ROS 1 (the ROS 2 schema) -> CDR (the ROS 1 schema made from it) must give the original
/// bytes (but for non-zero padding, counted in `nonzero_padding`); every strict prefix is a
/// kParse error. Returns the ROS 1 bytes by topic.
std::map<std::string, std::vector<Bytes>> RoundTripRecording(const std::string& mcap,
                                                             const std::string& db3,
                                                             std::size_t expected_messages,
                                                             int* nonzero_padding) {
  const auto schemas = McapSchemas(mcap);
  const auto messages = Db3Messages(db3);
  EXPECT_EQ(messages.size(), expected_messages);
  std::map<std::string, std::vector<Bytes>> ros1_by_topic;
  for (const StoredCdr& m : messages) {
    SCOPED_TRACE(m.topic + " " + m.type);
    const auto schema = schemas.find(m.type);
    if (schema == schemas.end()) {
      ADD_FAILURE() << "no schema for " << m.type;
      continue;
    }
    const MessageSchema s2 = ParseMessageDefinition(m.type, schema->second, Dialect::kRos2);
    const std::string def1 = Ros1DefinitionFromRos2(m.type, schema->second);
    const MessageSchema s1 = ParseMessageDefinition(Ros1TypeName(m.type), def1, Dialect::kRos1);
    const Bytes ros1 = Ros1(s2, m.data);
    const Bytes cdr = Cdr(s1, ros1);
    if (cdr != m.data) {
      // Only where the writer left its alignment padding uninitialised (ROS 2 Eloquent's
      // /rosout): we write zeros there, and the values are the same.
      EXPECT_EQ(cdr.size(), m.data.size()) << def1;
      for (std::size_t i = 0; i < std::min(cdr.size(), m.data.size()); ++i) {
        if (cdr[i] != m.data[i]) {
          EXPECT_EQ(cdr[i], 0) << "at byte " << i;
        }
      }
      EXPECT_EQ(Ros1(s2, cdr), ros1);
      ++(*nonzero_padding);
    }
    for (std::size_t n = 0; n < m.data.size(); ++n) {
      ExpectError([&] { CdrToRos1(s2, m.data.data(), n); }, ErrorCode::kParse, {});
    }
    for (std::size_t n = 0; n < ros1.size(); ++n) {
      ExpectError([&] { Ros1ToCdr(s1, ros1.data(), n); }, ErrorCode::kParse, {});
    }
    ros1_by_topic[m.topic].push_back(ros1);
  }
  return ros1_by_topic;
}

TEST(RealRosbag2, BasicTypesAndArraysRoundTrip) {
  int nonzero_padding = 0;
  const auto ros1 = RoundTripRecording(kRos2Data + "/cdr_test_mcap/cdr_test_0.mcap",
                                       kRos2Data + "/cdr_test_sqlite3/cdr_test_0.db3",
                                       7,
                                       &nonzero_padding);
  EXPECT_EQ(nonzero_padding, 0);  // byte-identical
  ASSERT_EQ(ros1.at("/test_topic").size(), 3u);
  ASSERT_EQ(ros1.at("/array_topic").size(), 4u);
  // BasicTypes in ROS 1 is packed: 1+1+1+4+8+1+1+2+2+4+4+8+8 bytes.
  for (const Bytes& b : ros1.at("/test_topic")) EXPECT_EQ(b.size(), 45u);
}

TEST(RealRosbag2, TalkerLogAndStringRoundTrip) {
  int nonzero_padding = 0;
  const auto ros1 = RoundTripRecording(kRos2Data + "/talker_mcap/talker.mcap",
                                       kRos2Data + "/talker_sqlite3/talker.db3",
                                       20,
                                       &nonzero_padding);
  EXPECT_GT(nonzero_padding, 0);   // /rosout: Eloquent left its padding uninitialised
  EXPECT_LE(nonzero_padding, 10);  // the /topic strings are byte-identical
  const std::vector<Bytes>& text = ros1.at("/topic");
  ASSERT_EQ(text.size(), 10u);
  for (std::size_t i = 0; i < text.size(); ++i) {
    const std::string want = "Hello, world! " + std::to_string(i);
    ASSERT_EQ(text[i].size(), 4 + want.size());
    EXPECT_EQ(std::string(text[i].begin() + 4, text[i].end()), want);
  }
  // rcl_interfaces/Log in ROS 1: time stamp, uint8 level, string name, msg, file, function,
  // uint32 line.
  const std::vector<Bytes>& log = ros1.at("/rosout");
  ASSERT_EQ(log.size(), 10u);
  const Bytes& l = log[0];
  ASSERT_GT(l.size(), 13u);
  EXPECT_EQ(l[8], 20);  // INFO
  std::uint32_t name_len;
  std::memcpy(&name_len, l.data() + 9, 4);
  EXPECT_EQ(std::string(l.begin() + 13, l.begin() + 13 + name_len), "minimal_publisher");
}

TEST(RealRosbag2, GarbageIsParseErrorOrConverts) {
  const auto schemas = McapSchemas(kRos2Data + "/cdr_test_mcap/cdr_test_0.mcap");
  const MessageSchema s2 = ParseMessageDefinition(
      "test_msgs/msg/Arrays", schemas.at("test_msgs/msg/Arrays"), Dialect::kRos2);
  const auto messages = Db3Messages(kRos2Data + "/cdr_test_sqlite3/cdr_test_0.db3");
  std::uint32_t state = 12345;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return state >> 24;
  };
  int converted = 0;
  for (int trial = 0; trial < 3000; ++trial) {
    Bytes b = messages.back().data;
    const int flips = 1 + static_cast<int>(next() % 8);
    for (int i = 0; i < flips; ++i) b[next() * b.size() / 256] = static_cast<std::uint8_t>(next());
    try {
      Ros1(s2, b);
      ++converted;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kParse) << e.what();
    }
  }
  EXPECT_GT(converted, 0);  // flipped values in fixed fields still convert
}

// ---------------------------------------------------------------------------------------------
// An independent serializer: vectors written by tests/npm/transcode.js (Foxglove's ROS 1 and
// ROS 2 CDR writers from the same objects; `write` into a fresh directory, or the one
// LIMO_TRANSCODE_VECTORS names), and limo's definitions and CDR checked by `transcode.js verify`.
// Skips without node and the packages of scripts/test.sh (fails with LIMO_REQUIRE_NPM=1).
// ---------------------------------------------------------------------------------------------

TEST(NpmVectors, FoxgloveWritersMapOneToTheOther) {
  const char* dir_env = std::getenv("LIMO_TRANSCODE_VECTORS");
  std::string dir;
  if (dir_env != nullptr) {
    dir = dir_env;
  } else {
    LIMO_NEED_NPM();
    dir = (std::filesystem::temp_directory_path() /
           ("limo_test_transcode_npm_" + std::to_string(::getpid())))
              .string();
    std::filesystem::remove_all(dir);
    std::filesystem::create_directories(dir);
    const limo::test::CliResult r = limo::test::RunNode("transcode.js", "write " + dir, dir);
    ASSERT_EQ(r.code, 0) << r.out << r.err;
  }
  int cases = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (entry.path().extension() != ".type") continue;
    std::string base = entry.path().string();
    base.resize(base.size() - 5);
    SCOPED_TRACE(base);
    ++cases;
    const std::string type = ReadFile(base + ".type");
    const std::string def1 = ReadFile(base + ".ros1.msg");
    const std::string def2 = ReadFile(base + ".ros2.msg");
    const std::string r1 = ReadFile(base + ".ros1");
    const std::string c2 = ReadFile(base + ".cdr");
    const Bytes ros1(r1.begin(), r1.end());
    const Bytes cdr(c2.begin(), c2.end());
    const MessageSchema s1 = ParseMessageDefinition(type, def1, Dialect::kRos1);
    const MessageSchema s2 = ParseMessageDefinition(Ros2TypeName(type), def2, Dialect::kRos2);
    const Bytes mine = Cdr(s1, ros1);
    EXPECT_EQ(mine, cdr);
    EXPECT_EQ(Ros1(s2, cdr), ros1);
    // limo's own definition texts, for tests/npm/transcode.js verify.
    const std::string limo2 = Ros2DefinitionFromRos1(type, def1);
    const std::string limo1 = Ros1DefinitionFromRos2(Ros2TypeName(type), def2);
    EXPECT_EQ(Ros1(ParseMessageDefinition(Ros2TypeName(type), limo2, Dialect::kRos2), cdr), ros1);
    EXPECT_EQ(Cdr(ParseMessageDefinition(type, limo1, Dialect::kRos1), ros1), cdr);
    EXPECT_EQ(Ros1Md5Sum(type, limo1), Ros1Md5Sum(type, def1));
    std::ofstream(base + ".limo.ros2.msg", std::ios::binary) << limo2;
    std::ofstream(base + ".limo.ros1.msg", std::ios::binary) << limo1;
    std::ofstream(base + ".limo.cdr", std::ios::binary)
        .write(reinterpret_cast<const char*>(mine.data()),
               static_cast<std::streamsize>(mine.size()));
  }
  EXPECT_GT(cases, 0);
  if (dir_env == nullptr) {
    const limo::test::CliResult r = limo::test::RunNode("transcode.js", "verify " + dir, dir);
    EXPECT_EQ(r.code, 0) << r.out << r.err;
    std::filesystem::remove_all(dir);
  }
}

#ifdef LIMO_HAVE_ROSBAG
// ---------------------------------------------------------------------------------------------
// Debian's ROS 1 messages.
// ---------------------------------------------------------------------------------------------

template <class M>
Bytes Serialize(const M& m) {
  Bytes b(ros::serialization::serializationLength(m));
  ros::serialization::OStream s(b.data(), static_cast<std::uint32_t>(b.size()));
  ros::serialization::serialize(s, m);
  return b;
}

template <class M>
M Deserialize(const Bytes& b) {
  M m;
  ros::serialization::IStream s(const_cast<std::uint8_t*>(b.data()),
                                static_cast<std::uint32_t>(b.size()));
  ros::serialization::deserialize(s, m);
  return m;
}

template <class M>
MessageSchema Ros1Schema() {
  return ParseMessageDefinition(ros::message_traits::DataType<M>::value(),
                                ros::message_traits::Definition<M>::value(),
                                Dialect::kRos1);
}

template <class M>
void ExpectMd5() {
  const std::string type = ros::message_traits::DataType<M>::value();
  const std::string def = ros::message_traits::Definition<M>::value();
  const std::string md5 = ros::message_traits::MD5Sum<M>::value();
  EXPECT_EQ(Ros1Md5Sum(type, def), md5) << type;
  // Through ROS 2 and back: the ROS 1 definition made from the ROS 2 one has the same md5sum.
  const std::string def2 = Ros2DefinitionFromRos1(type, def);
  EXPECT_EQ(Ros1Md5Sum(type, Ros1DefinitionFromRos2(Ros2TypeName(type), def2)), md5) << type << "\n"
                                                                                     << def2;
}

TEST(Ros1Md5, MatchesDebiansMessageHeaders) {
  ExpectMd5<sensor_msgs::Imu>();
  ExpectMd5<sensor_msgs::PointCloud2>();
  ExpectMd5<sensor_msgs::JointState>();
  ExpectMd5<sensor_msgs::Image>();
  ExpectMd5<geometry_msgs::TransformStamped>();
  ExpectMd5<tf2_msgs::TFMessage>();
  ExpectMd5<std_msgs::String>();
  ExpectMd5<std_msgs::Header>();
}

/// ROS 1 -> CDR -> ROS 1 byte-identical (seq 0), also through the ROS 2 schema text made from
/// the ROS 1 one; every strict prefix is a kParse error both ways.
template <class M>
Bytes RoundTrip(const M& m, bool prefixes = true) {
  const MessageSchema s1 = Ros1Schema<M>();
  const std::string type = ros::message_traits::DataType<M>::value();
  const MessageSchema s2 = ParseMessageDefinition(
      Ros2TypeName(type),
      Ros2DefinitionFromRos1(type, ros::message_traits::Definition<M>::value()),
      Dialect::kRos2);
  const Bytes ros1 = Serialize(m);
  const Bytes cdr = Cdr(s1, ros1);
  EXPECT_EQ(Ros1(s2, cdr), ros1) << type;
  if (prefixes) {
    for (std::size_t n = 0; n < ros1.size(); ++n) {
      ExpectError([&] { Ros1ToCdr(s1, ros1.data(), n); }, ErrorCode::kParse, {});
    }
    for (std::size_t n = 0; n < cdr.size(); ++n) {
      ExpectError([&] { CdrToRos1(s2, cdr.data(), n); }, ErrorCode::kParse, {});
    }
  }
  return cdr;
}

sensor_msgs::Imu MakeImu() {
  sensor_msgs::Imu m;
  m.header.stamp = ros::Time(1700000000, 123456789);
  m.header.frame_id = "imu_link";
  m.orientation.x = 0.1;
  m.orientation.y = -0.2;
  m.orientation.z = 0.3;
  m.orientation.w = 0.9;
  for (int i = 0; i < 9; ++i) {
    m.orientation_covariance[i] = 0.01 * i;
    m.angular_velocity_covariance[i] = -0.02 * i;
    m.linear_acceleration_covariance[i] = 0.5 + i;
  }
  m.angular_velocity.x = 1.5;
  m.angular_velocity.z = -2.5;
  m.linear_acceleration.y = 9.81;
  return m;
}

sensor_msgs::PointCloud2 MakeCloud(std::uint32_t points) {
  sensor_msgs::PointCloud2 m;
  m.header.stamp = ros::Time(1700000001, 5);
  m.header.frame_id = "livox_frame";
  m.height = 1;
  m.width = points;
  const char* names[] = {"x", "y", "z", "intensity", "time", "ring"};
  const std::uint8_t types[] = {7, 7, 7, 7, 8, 4};
  const std::uint32_t offsets[] = {0, 4, 8, 12, 16, 24};
  for (int i = 0; i < 6; ++i) {
    sensor_msgs::PointField f;
    f.name = names[i];
    f.offset = offsets[i];
    f.datatype = types[i];
    f.count = 1;
    m.fields.push_back(f);
  }
  m.is_bigendian = false;
  m.point_step = 32;
  m.row_step = 32 * points;
  m.data.resize(static_cast<std::size_t>(m.row_step));
  for (std::size_t i = 0; i < m.data.size(); ++i) m.data[i] = static_cast<std::uint8_t>(i * 7 + 3);
  m.is_dense = true;
  return m;
}

TEST(Ros1Messages, RoundTripByteIdentical) {
  const Bytes imu = RoundTrip(MakeImu());
  // The CDR Imu: header (sec, nanosec, frame_id "imu_link" + NUL: 4 + 9 bytes) ends at 4 + 21 =
  // 25; the orientation is aligned to 8 from the byte after the encapsulation: offset 4 + 24.
  double x;
  std::memcpy(&x, imu.data() + 4 + 24, 8);
  EXPECT_EQ(x, 0.1);
  std::int32_t sec;
  std::memcpy(&sec, imu.data() + 4, 4);
  EXPECT_EQ(sec, 1700000000);
  RoundTrip(MakeCloud(37));
  sensor_msgs::JointState js;
  js.header.frame_id = "";
  js.header.stamp = ros::Time(5, 6);
  js.name = {"motor", "", "wrist_joint"};
  js.position = {1.0, -2.0, 3.5};
  js.velocity = {0.25};
  RoundTrip(js);
  tf2_msgs::TFMessage tf;
  for (int i = 0; i < 3; ++i) {
    geometry_msgs::TransformStamped t;
    t.header.stamp = ros::Time(100 + i, 7 * i);
    t.header.frame_id = "map";
    t.child_frame_id = "base_link_" + std::to_string(i);
    t.transform.translation.x = i;
    t.transform.rotation.w = 1.0;
    t.transform.rotation.z = -0.5 * i;
    tf.transforms.push_back(t);
  }
  RoundTrip(tf);
  RoundTrip(tf.transforms[1]);
  tf2_msgs::TFMessage empty_tf;
  RoundTrip(empty_tf);
  std_msgs::String str;
  str.data = "Position:12.5";
  RoundTrip(str);
  sensor_msgs::Image img;
  img.header.frame_id = "cam";
  img.height = 2;
  img.width = 3;
  img.encoding = "mono8";
  img.step = 3;
  img.data = {1, 2, 3, 4, 5, 6};
  RoundTrip(img);
}

TEST(Ros1Messages, SeqIsZeroAfterTheRoundTripAndTheRestEqual) {
  sensor_msgs::Imu imu = MakeImu();
  imu.header.seq = 4242;
  const MessageSchema s1 = Ros1Schema<sensor_msgs::Imu>();
  const MessageSchema s2 = ParseMessageDefinition(
      "sensor_msgs/msg/Imu",
      Ros2DefinitionFromRos1("sensor_msgs/Imu",
                             ros::message_traits::Definition<sensor_msgs::Imu>::value()),
      Dialect::kRos2);
  const sensor_msgs::Imu back = Deserialize<sensor_msgs::Imu>(Ros1(s2, Cdr(s1, Serialize(imu))));
  EXPECT_EQ(back.header.seq, 0u);
  EXPECT_EQ(back.header.stamp, imu.header.stamp);
  EXPECT_EQ(back.header.frame_id, imu.header.frame_id);
  EXPECT_EQ(back.orientation, imu.orientation);
  EXPECT_EQ(back.angular_velocity, imu.angular_velocity);
  EXPECT_EQ(back.linear_acceleration, imu.linear_acceleration);
  EXPECT_EQ(back.orientation_covariance, imu.orientation_covariance);
  EXPECT_EQ(back.linear_acceleration_covariance, imu.linear_acceleration_covariance);
}

TEST(Ros1Messages, GarbageIsParseErrorOrConverts) {
  const MessageSchema s1 = Ros1Schema<sensor_msgs::PointCloud2>();
  const Bytes good = Serialize(MakeCloud(5));
  std::uint32_t state = 777;
  auto next = [&] {
    state = state * 1664525u + 1013904223u;
    return state >> 24;
  };
  for (int trial = 0; trial < 3000; ++trial) {
    Bytes b = good;
    const int flips = 1 + static_cast<int>(next() % 8);
    for (int i = 0; i < flips; ++i) b[next() * b.size() / 256] = static_cast<std::uint8_t>(next());
    try {
      Cdr(s1, b);
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kParse) << e.what();
    }
  }
}

#endif  // LIMO_HAVE_ROSBAG

}  // namespace
}  // namespace limo::bag
