// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// rosbag2 without ROS 2: the sqlite3 storage, metadata.yaml and bag directories. Real bags
// written by rosbag2 itself (data/ros2), files written by an independent writer
// (python3's sqlite3 module) and checked by it, round trips of the writers, split bags, and
// damaged files and directories.

#include <gtest/gtest.h>
#include <unistd.h>
#include <zstd.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <limits>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "bag/rosbag2_internal.hpp"
#include "bag/storage_internal.hpp"
#include "limo/bag/mcap.hpp"
#include "limo/bag/rosbag2.hpp"
#include "limo/bag/storage.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {
namespace {

namespace fs = std::filesystem;

const std::string kRos2 = LIMO_DATA_DIR "/ros2";
constexpr std::int64_t kMin = std::numeric_limits<std::int64_t>::min();
constexpr std::int64_t kMax = std::numeric_limits<std::int64_t>::max();

/// A fresh directory under the system's temporary directory, removed at the end.
class TempDir {
 public:
  TempDir() {
    static std::atomic<int> counter{0};
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("limo_test_rosbag2_" + std::to_string(::getpid()) + "_" +
                                         std::to_string(counter++) + "_" + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string operator/(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

struct Msg {
  std::size_t topic = 0;
  std::int64_t log_ns = 0;
  std::vector<std::uint8_t> bytes;
  bool operator==(const Msg& o) const {
    return topic == o.topic && log_ns == o.log_ns && bytes == o.bytes;
  }
};

std::vector<Msg> ReadAll(const MessageSource& s,
                         const std::vector<std::size_t>& topics = {},
                         std::int64_t begin = kMin,
                         std::int64_t end = kMax) {
  std::vector<Msg> out;
  s.Read(topics, begin, end, [&](const StoredMessage& m) {
    out.push_back({m.topic, m.log_ns, std::vector<std::uint8_t>(m.data, m.data + m.size)});
    return true;
  });
  return out;
}

std::size_t TopicNamed(const MessageSource& s, const std::string& name) {
  for (std::size_t i = 0; i < s.topics().size(); ++i) {
    if (s.topics()[i].name == name) return i;
  }
  ADD_FAILURE() << "no topic " << name << " in " << s.path();
  return 0;
}

/// std_msgs/msg/String in CDR: the 4-byte encapsulation header, u32 length with the NUL, bytes.
std::vector<std::uint8_t> CdrString(const std::string& s) {
  std::vector<std::uint8_t> b = {0, 1, 0, 0};
  const auto n = static_cast<std::uint32_t>(s.size() + 1);
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<std::uint8_t>(n >> (8 * i)));
  b.insert(b.end(), s.begin(), s.end());
  b.push_back(0);
  return b;
}

/// The text of a CDR std_msgs/msg/String, decoded by hand.
std::string DecodeCdrString(const std::vector<std::uint8_t>& b) {
  EXPECT_GE(b.size(), 8u);
  if (b.size() < 8) return {};
  EXPECT_EQ(b[0], 0);
  EXPECT_EQ(b[1], 1);  // little-endian CDR
  std::uint32_t n = 0;
  std::memcpy(&n, b.data() + 4, 4);
  EXPECT_GE(n, 1u);
  EXPECT_LE(8 + n, b.size());
  if (n < 1 || 8 + n > b.size()) return {};
  EXPECT_EQ(b[8 + n - 1], 0);
  return std::string(reinterpret_cast<const char*>(b.data() + 8), n - 1);
}

std::string ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary);
  out << text;
  ASSERT_TRUE(out.good()) << path;
}

std::set<std::string> Entries(const fs::path& dir) {
  std::set<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.insert(e.path().filename().string());
  return names;
}

/// Runs a python3 script (written to `dir`) with `args`; returns its exit status, its output in
/// `output`.
int RunPython(const TempDir& dir,
              const std::string& script,
              const std::string& args,
              std::string* output) {
  static int n = 0;
  const std::string file = dir / ("script_" + std::to_string(n++) + ".py");
  const std::string log = file + ".log";
  WriteFile(file, script);
  const std::string command = "python3 '" + file + "' " + args + " > '" + log + "' 2>&1";
  const int rc = std::system(command.c_str());
  *output = ReadFile(log);
  return rc;
}

bool HavePythonSqlite3() {
  return std::system("python3 -c 'import sqlite3' > /dev/null 2>&1") == 0;
}

template <class F>
Error Throws(F&& f) {
  try {
    f();
  } catch (const Error& e) {
    return e;
  }
  ADD_FAILURE() << "no limo::Error thrown";
  return Error(ErrorCode::kIo, "");
}

bool Contains(const std::string& s, const std::string& part) {
  return s.find(part) != std::string::npos;
}

// ---------------------------------------------------------------------------------------------
// Real bags written by rosbag2.
// ---------------------------------------------------------------------------------------------

void ExpectTalker(const MessageSource& s) {
  const std::size_t topic = TopicNamed(s, "/topic");
  const std::size_t rosout = TopicNamed(s, "/rosout");
  const std::size_t events = TopicNamed(s, "/parameter_events");
  EXPECT_EQ(s.topics()[topic].type, "std_msgs/msg/String");
  EXPECT_EQ(s.topics()[rosout].type, "rcl_interfaces/msg/Log");
  EXPECT_EQ(s.topics()[events].type, "rcl_interfaces/msg/ParameterEvent");
  EXPECT_EQ(s.topics()[topic].encoding, MessageEncoding::kCdr);
  EXPECT_EQ(s.topics()[topic].messages, 10u);
  EXPECT_EQ(s.topics()[rosout].messages, 10u);
  EXPECT_EQ(s.topics()[events].messages, 0u);
  EXPECT_TRUE(Contains(s.topics()[topic].qos, "history:"));
  const std::vector<Msg> texts = ReadAll(s, {topic});
  ASSERT_EQ(texts.size(), 10u);
  for (std::size_t i = 0; i < texts.size(); ++i) {
    EXPECT_EQ(DecodeCdrString(texts[i].bytes), "Hello, world! " + std::to_string(i));
    EXPECT_EQ(texts[i].topic, topic);
    if (i > 0) {
      EXPECT_GT(texts[i].log_ns, texts[i - 1].log_ns);
    }
  }
  EXPECT_EQ(texts.front().log_ns, s.topics()[topic].first_ns);
  EXPECT_EQ(texts.back().log_ns, s.topics()[topic].last_ns);
  const std::vector<Msg> all = ReadAll(s);
  ASSERT_EQ(all.size(), 20u);
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_GE(all[i].log_ns, all[i - 1].log_ns);
  EXPECT_EQ(all.front().log_ns, 1585866235112411371);             // metadata.yaml's starting_time
  EXPECT_EQ(all.back().log_ns - all.front().log_ns, 4531096768);  // and its duration
  EXPECT_EQ(s.Count({}, kMin, kMax), 20u);
  EXPECT_EQ(s.Count({topic}, kMin, kMax), 10u);
  // A window: the middle four texts.
  const std::vector<Msg> window = ReadAll(s, {topic}, texts[3].log_ns, texts[6].log_ns);
  ASSERT_EQ(window.size(), 4u);
  EXPECT_EQ(DecodeCdrString(window[0].bytes), "Hello, world! 3");
  EXPECT_EQ(s.Count({topic}, texts[3].log_ns, texts[6].log_ns), 4u);
}

TEST(RealRosbag2, TalkerSqlite3Directory) {
  const std::string dir = kRos2 + "/talker_sqlite3";
  const auto s = OpenRosbag2Directory(dir);
  EXPECT_EQ(s->format(), StorageFormat::kSqlite3);
  EXPECT_EQ(detail::Rosbag2DirectoryFormat(dir), StorageFormat::kSqlite3);
  EXPECT_EQ(DetectStorageFormat(dir), StorageFormat::kSqlite3);
  ExpectTalker(*s);
  EXPECT_TRUE(s->warnings().empty()) << s->warnings().front();
  // The bag's own topic order (metadata.yaml's).
  ASSERT_EQ(s->topics().size(), 3u);
  EXPECT_EQ(s->topics()[0].name, "/topic");
  EXPECT_EQ(s->file_bytes(), fs::file_size(dir + "/talker.db3"));
  // metadata.yaml's counts are the storage's.
  const Rosbag2Metadata m =
      ParseRosbag2Metadata(ReadFile(dir + "/metadata.yaml"), dir + "/metadata.yaml");
  for (const Rosbag2Topic& t : m.topics) {
    EXPECT_EQ(s->topics()[TopicNamed(*s, t.name)].messages, t.message_count) << t.name;
  }
  EXPECT_EQ(s->Count({}, kMin, kMax), m.message_count);
  // Through the format dispatch too, given the directory or its metadata.yaml.
  EXPECT_EQ(ReadAll(*OpenMessageSource(dir)).size(), 20u);
  EXPECT_EQ(ReadAll(*OpenMessageSource(dir + "/metadata.yaml")).size(), 20u);
}

TEST(RealRosbag2, TalkerDb3File) {
  const std::string file = kRos2 + "/talker_sqlite3/talker.db3";
  const auto s = OpenSqlite3(file);
  EXPECT_EQ(s->format(), StorageFormat::kSqlite3);
  EXPECT_EQ(s->path(), file);
  ExpectTalker(*s);
  // The file's own order (topics.id) and its message definitions.
  ASSERT_EQ(s->topics().size(), 3u);
  EXPECT_EQ(s->topics()[0].name, "/rosout");
  EXPECT_EQ(s->topics()[TopicNamed(*s, "/topic")].definition, "string data");
  EXPECT_EQ(DetectStorageFormat(file), StorageFormat::kSqlite3);
  EXPECT_EQ(ReadAll(*OpenMessageSource(file)).size(), 20u);
}

TEST(RealRosbag2, ReadingWritesNothingBesideTheBag) {
  // The shared data is read-only; a copy shows no journal, WAL or lock file appears either.
  TempDir tmp;
  fs::copy_file(kRos2 + "/talker_sqlite3/talker.db3", tmp / "talker.db3");
  {
    const auto s = OpenSqlite3(tmp / "talker.db3");
    EXPECT_EQ(ReadAll(*s).size(), 20u);
    EXPECT_EQ(Entries(tmp.path()), std::set<std::string>{"talker.db3"});
  }
  EXPECT_EQ(Entries(tmp.path()), std::set<std::string>{"talker.db3"});
}

TEST(RealRosbag2, TalkerWithoutMetadataYaml) {
  TempDir tmp;
  fs::create_directory(tmp / "bag");
  fs::copy_file(kRos2 + "/talker_sqlite3/talker.db3", tmp / "bag/talker.db3");
  const auto s = OpenRosbag2Directory(tmp / "bag");
  ExpectTalker(*s);
  const std::vector<std::string> w = s->warnings();
  ASSERT_EQ(w.size(), 1u);
  EXPECT_TRUE(Contains(w[0],
                       "no metadata.yaml; read the 1 storage files found (as `ros2 bag "
                       "reindex` would)"))
      << w[0];
  EXPECT_EQ(detail::Rosbag2DirectoryFormat(tmp / "bag"), StorageFormat::kSqlite3);
  // The same messages as with metadata.yaml (topic indices differ: the file's order).
  const auto with = OpenRosbag2Directory(kRos2 + "/talker_sqlite3");
  const std::vector<Msg> a = ReadAll(*s), b = ReadAll(*with);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].bytes, b[i].bytes);
    EXPECT_EQ(a[i].log_ns, b[i].log_ns);
    EXPECT_EQ(s->topics()[a[i].topic].name, with->topics()[b[i].topic].name);
  }
}

TEST(RealRosbag2, CdrTestSqlite3) {
  const std::string dir = kRos2 + "/cdr_test_sqlite3";
  const auto s = OpenRosbag2Directory(dir);
  const std::size_t basic = TopicNamed(*s, "/test_topic");
  const std::size_t arrays = TopicNamed(*s, "/array_topic");
  EXPECT_EQ(s->topics()[basic].type, "test_msgs/msg/BasicTypes");
  EXPECT_EQ(s->topics()[arrays].type, "test_msgs/msg/Arrays");
  EXPECT_EQ(s->topics()[basic].messages, 3u);
  EXPECT_EQ(s->topics()[arrays].messages, 4u);
  EXPECT_TRUE(Contains(s->topics()[basic].definition, "bool bool_value\nbyte byte_value"));
  EXPECT_TRUE(Contains(s->topics()[arrays].definition, "MSG: test_msgs/BasicTypes"));
  const std::vector<Msg> all = ReadAll(*s);
  ASSERT_EQ(all.size(), 7u);
  for (std::size_t i = 1; i < all.size(); ++i) EXPECT_GT(all[i].log_ns, all[i - 1].log_ns);
  for (const Msg& m : all) {
    EXPECT_EQ(m.bytes.size(), m.topic == basic ? 52u : 696u);
    EXPECT_EQ(m.bytes[1], 1);  // little-endian CDR
  }
  EXPECT_EQ(all.front().log_ns, 1586406456763032325);
  EXPECT_TRUE(s->warnings().empty());
  const Rosbag2Metadata m =
      ParseRosbag2Metadata(ReadFile(dir + "/metadata.yaml"), dir + "/metadata.yaml");
  for (const Rosbag2Topic& t : m.topics) {
    EXPECT_EQ(s->topics()[TopicNamed(*s, t.name)].messages, t.message_count) << t.name;
  }
  // Through OpenSqlite3 on the bare file: the same messages.
  const auto file = OpenSqlite3(dir + "/cdr_test_0.db3");
  EXPECT_EQ(ReadAll(*file).size(), 7u);
}

// The MCAP directories need the MCAP reader (mcap.cpp); skipped while it is a placeholder.
void ExpectSameMessages(const MessageSource& a, const MessageSource& b) {
  ASSERT_EQ(a.topics().size(), b.topics().size());
  for (std::size_t i = 0; i < a.topics().size(); ++i) {
    EXPECT_EQ(a.topics()[i].name, b.topics()[i].name);
    EXPECT_EQ(a.topics()[i].type, b.topics()[i].type);
    EXPECT_EQ(a.topics()[i].messages, b.topics()[i].messages);
  }
  const std::vector<Msg> x = ReadAll(a), y = ReadAll(b);
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i) EXPECT_TRUE(x[i] == y[i]) << "message " << i;
}

TEST(RealRosbag2, McapDirectoriesEqualTheirSqlite3Copies) {
  for (const std::string name : {"talker", "cdr_test"}) {
    const std::unique_ptr<MessageSource> mcap = OpenRosbag2Directory(kRos2 + "/" + name + "_mcap");
    EXPECT_EQ(mcap->format(), StorageFormat::kMcap);
    EXPECT_EQ(detail::Rosbag2DirectoryFormat(kRos2 + "/" + name + "_mcap"), StorageFormat::kMcap);
    const auto sqlite = OpenRosbag2Directory(kRos2 + "/" + name + "_sqlite3");
    ExpectSameMessages(*mcap, *sqlite);
    if (name == "talker") ExpectTalker(*mcap);
  }
}

TEST(RealRosbag2, McapDirectoryWithoutMetadataYaml) {
  TempDir tmp;
  fs::create_directory(tmp / "bag");
  fs::copy_file(kRos2 + "/talker_mcap/talker.mcap", tmp / "bag/talker.mcap");
  EXPECT_EQ(detail::Rosbag2DirectoryFormat(tmp / "bag"), StorageFormat::kMcap);
  const std::unique_ptr<MessageSource> s = OpenRosbag2Directory(tmp / "bag");
  ExpectTalker(*s);
  EXPECT_FALSE(s->warnings().empty());
}

// ---------------------------------------------------------------------------------------------
// metadata.yaml.
// ---------------------------------------------------------------------------------------------

TEST(Metadata, TheRealFilesParse) {
  struct Case {
    const char* dir;
    int version;
    const char* storage;
    const char* file;
    std::size_t topics, messages;
  };
  for (const Case& c : {Case{"talker_sqlite3", 4, "sqlite3", "talker.db3", 3, 20},
                        Case{"talker_mcap", 4, "mcap", "talker.mcap", 3, 20},
                        Case{"cdr_test_sqlite3", 7, "sqlite3", "cdr_test_0.db3", 2, 7},
                        Case{"cdr_test_mcap", 7, "mcap", "cdr_test_0.mcap", 2, 7}}) {
    const std::string name = kRos2 + "/" + c.dir + "/metadata.yaml";
    const Rosbag2Metadata m = ParseRosbag2Metadata(ReadFile(name), name);
    EXPECT_EQ(m.version, c.version) << c.dir;
    EXPECT_EQ(m.storage_identifier, c.storage);
    ASSERT_EQ(m.relative_file_paths.size(), 1u);
    EXPECT_EQ(m.relative_file_paths[0], c.file);
    EXPECT_EQ(m.topics.size(), c.topics);
    EXPECT_EQ(m.message_count, c.messages);
    std::size_t sum = 0;
    for (const Rosbag2Topic& t : m.topics) {
      sum += t.message_count;
      EXPECT_EQ(t.serialization_format, "cdr");
      EXPECT_EQ(t.offered_qos_profiles.rfind("- history: 3\n  depth: ", 0), 0u)
          << t.offered_qos_profiles;
    }
    EXPECT_EQ(sum, c.messages);
    EXPECT_EQ(m.compression_format, "");
    EXPECT_EQ(m.compression_mode, "");
    if (c.version >= 5) {
      ASSERT_EQ(m.files.size(), 1u);
      EXPECT_EQ(m.files[0].path, c.file);
      EXPECT_EQ(m.files[0].message_count, c.messages);
      EXPECT_EQ(m.files[0].starting_time_ns, m.starting_time_ns);
      EXPECT_EQ(m.files[0].duration_ns, m.duration_ns);
    } else {
      EXPECT_TRUE(m.files.empty());
    }
  }
}

Rosbag2Metadata SampleMetadata(int version) {
  Rosbag2Metadata m;
  m.version = version;
  m.storage_identifier = version % 2 == 0 ? "mcap" : "sqlite3";
  m.relative_file_paths = {"run_0.db3", "run_1.db3"};
  m.starting_time_ns = 1700000000123456789;
  m.duration_ns = 9876543210;
  m.message_count = 1234;
  Rosbag2Topic a;
  a.name = "/livox/lidar";
  a.type = "livox_ros_driver2/msg/CustomMsg";
  a.offered_qos_profiles = detail::kRosbag2DefaultQos;
  a.message_count = 1000;
  Rosbag2Topic b;
  b.name = "/motor";
  b.type = "sensor_msgs/msg/JointState";
  b.message_count = 234;
  if (version >= 7) a.type_description_hash = "RIHS01_0123456789abcdef";
  m.topics = {a, b};
  if (version >= 5) {
    m.files = {{"run_0.db3", 1700000000123456789, 5000000000, 600},
               {"run_1.db3", 1700000005123456789, 4876543210, 634}};
  }
  m.compression_format = version == 6 ? "zstd" : "";
  m.compression_mode = version == 6 ? "MESSAGE" : "";
  if (version >= 8) m.ros_distro = "jazzy";
  return m;
}

void ExpectEqual(const Rosbag2Metadata& a, const Rosbag2Metadata& b) {
  EXPECT_EQ(a.version, b.version);
  EXPECT_EQ(a.storage_identifier, b.storage_identifier);
  EXPECT_EQ(a.relative_file_paths, b.relative_file_paths);
  EXPECT_EQ(a.starting_time_ns, b.starting_time_ns);
  EXPECT_EQ(a.duration_ns, b.duration_ns);
  EXPECT_EQ(a.message_count, b.message_count);
  EXPECT_EQ(a.compression_format, b.compression_format);
  EXPECT_EQ(a.compression_mode, b.compression_mode);
  EXPECT_EQ(a.ros_distro, b.ros_distro);
  ASSERT_EQ(a.topics.size(), b.topics.size());
  for (std::size_t i = 0; i < a.topics.size(); ++i) {
    EXPECT_EQ(a.topics[i].name, b.topics[i].name);
    EXPECT_EQ(a.topics[i].type, b.topics[i].type);
    EXPECT_EQ(a.topics[i].serialization_format, b.topics[i].serialization_format);
    EXPECT_EQ(a.topics[i].offered_qos_profiles, b.topics[i].offered_qos_profiles);
    EXPECT_EQ(a.topics[i].type_description_hash, b.topics[i].type_description_hash);
    EXPECT_EQ(a.topics[i].message_count, b.topics[i].message_count);
  }
  ASSERT_EQ(a.files.size(), b.files.size());
  for (std::size_t i = 0; i < a.files.size(); ++i) {
    EXPECT_EQ(a.files[i].path, b.files[i].path);
    EXPECT_EQ(a.files[i].starting_time_ns, b.files[i].starting_time_ns);
    EXPECT_EQ(a.files[i].duration_ns, b.files[i].duration_ns);
    EXPECT_EQ(a.files[i].message_count, b.files[i].message_count);
  }
}

TEST(Metadata, WrittenParsesBackForEveryVersion) {
  for (int v = 4; v <= 9; ++v) {
    SCOPED_TRACE("version " + std::to_string(v));
    const Rosbag2Metadata m = SampleMetadata(v);
    const std::string text = WriteRosbag2Metadata(m);
    ExpectEqual(ParseRosbag2Metadata(text, "metadata.yaml"), m);
    EXPECT_EQ(text.rfind("rosbag2_bagfile_information:\n  version: " + std::to_string(v), 0), 0u)
        << text;
    // The fields of each version as rosbag2 writes them.
    EXPECT_EQ(Contains(text, "\n  files:"), v >= 5);
    EXPECT_EQ(Contains(text, "\n  custom_data: ~"), v >= 6);
    EXPECT_EQ(Contains(text, "type_description_hash:"), v >= 7);
    EXPECT_EQ(Contains(text, "\n  ros_distro: jazzy"), v >= 8);
    // offered_qos_profiles: a string before 9, a list from 9.
    EXPECT_EQ(Contains(text, "offered_qos_profiles: \"- history: 1"), v < 9) << text;
    EXPECT_EQ(Contains(text, "offered_qos_profiles:\n          - history: 1"), v == 9) << text;
  }
}

TEST(Metadata, RealFilesWriteBackTheSame) {
  for (const char* dir : {"talker_sqlite3", "talker_mcap", "cdr_test_sqlite3", "cdr_test_mcap"}) {
    const std::string name = kRos2 + "/" + dir + "/metadata.yaml";
    const Rosbag2Metadata m = ParseRosbag2Metadata(ReadFile(name), name);
    ExpectEqual(ParseRosbag2Metadata(WriteRosbag2Metadata(m), "again"), m);
    // Written as version 9 (a list of QoS maps) and back: the same profiles.
    Rosbag2Metadata v9 = m;
    v9.version = 9;
    const Rosbag2Metadata back = ParseRosbag2Metadata(WriteRosbag2Metadata(v9), "v9");
    ASSERT_EQ(back.topics.size(), m.topics.size());
    for (std::size_t i = 0; i < m.topics.size(); ++i) {
      EXPECT_EQ(back.topics[i].offered_qos_profiles, m.topics[i].offered_qos_profiles);
    }
  }
}

TEST(Metadata, ErrorsNameTheKeyAndLine) {
  const std::string good = WriteRosbag2Metadata(SampleMetadata(5));
  auto replaced = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    const std::size_t at = t.find(from);
    EXPECT_NE(at, std::string::npos) << from;
    if (at != std::string::npos) t.replace(at, from.size(), to);
    return t;
  };
  struct Case {
    std::string text;
    std::vector<std::string> says;
  };
  const std::vector<Case> cases = {
      {replaced("version: 5", "version: 3"), {"line 2", "metadata version 3", "versions 4 to 9"}},
      {replaced("version: 5", "version: 10"), {"line 2", "version 10", "versions 4 to 9"}},
      {replaced("version: 5", "version: five"), {"line 2", "`version` must be an integer"}},
      {replaced("  version: 5\n", ""), {"no `version`"}},
      {replaced("storage_identifier", "storage"), {"no `storage_identifier`"}},
      {replaced("relative_file_paths", "paths"), {"no `relative_file_paths`"}},
      {replaced("topics_with_message_count", "topics"), {"no `topics_with_message_count`"}},
      {replaced("name: /motor", "nome: /motor"), {"line ", "no `name`"}},
      {replaced("message_count: 234", "message_count: -2"), {"line ", "must not be negative"}},
      {replaced("nanoseconds: 9876543210", "nanoseconds: [1]"),
       {"line ", "`nanoseconds` must be an integer"}},
      {"rosbag2_bagfile_information: [", {"line ", "not YAML"}},
      {"", {"no `rosbag2_bagfile_information`"}},
      {"hello: 1\n", {"no `rosbag2_bagfile_information`"}},
      {"rosbag2_bagfile_information: 3\n", {"not a map"}},
  };
  for (const Case& c : cases) {
    const Error e = Throws([&] { ParseRosbag2Metadata(c.text, "bag/metadata.yaml"); });
    EXPECT_EQ(e.code(), ErrorCode::kParse);
    EXPECT_TRUE(Contains(e.what(), "bag/metadata.yaml")) << e.what();
    for (const std::string& s : c.says) EXPECT_TRUE(Contains(e.what(), s)) << e.what();
  }
  // Found by fuzz_rosbag2_metadata: a name with an invalid UTF-8 byte and a NUL did not write
  // back as it was read; such text is refused.
  for (const std::string& bad : {std::string("/a\xff\0b", 5), std::string("/a\x01b")}) {
    const Error e = Throws([&] { ParseRosbag2Metadata(replaced("/motor", bad), "m.yaml"); });
    EXPECT_EQ(e.code(), ErrorCode::kParse);
    EXPECT_TRUE(Contains(e.what(), "`name` is not UTF-8 text")) << e.what();
  }
  EXPECT_EQ(ParseRosbag2Metadata(replaced("/motor", "/mot\xc3\xb6r"), "m").topics[1].name,
            "/mot\xc3\xb6r");
  // The writer refuses versions it does not know.
  Rosbag2Metadata bad = SampleMetadata(5);
  bad.version = 10;
  EXPECT_EQ(Throws([&] { WriteRosbag2Metadata(bad); }).code(), ErrorCode::kInvalidInput);
}

// ---------------------------------------------------------------------------------------------
// Writing and reading back.
// ---------------------------------------------------------------------------------------------

std::vector<StoredTopic> SampleTopics() {
  StoredTopic a;
  a.name = "/chatter";
  a.type = "std_msgs/msg/String";
  a.encoding = MessageEncoding::kCdr;
  a.definition = "string data\n";
  StoredTopic b;
  b.name = "/motor";
  b.type = "sensor_msgs/msg/JointState";
  b.encoding = MessageEncoding::kCdr;
  b.qos = "- history: 1\n  depth: 5\n  reliability: 2\n  durability: 2\n";
  StoredTopic c;
  c.name = "/livox/lidar";
  c.type = "livox_ros_driver2/msg/CustomMsg";
  c.encoding = MessageEncoding::kCdr;
  c.definition = "uint64 timebase\nuint32 point_num\n";
  return {a, b, c};
}

/// Messages of the three sample topics: times with ties and a few out of order, sizes from 0 to
/// 70 kB.
std::vector<Msg> SampleMessages(std::size_t n, std::int64_t t0) {
  std::vector<Msg> out;
  std::mt19937 rng(7);
  for (std::size_t i = 0; i < n; ++i) {
    Msg m;
    m.topic = i % 3;
    m.log_ns = t0 + static_cast<std::int64_t>(i / 2) * 1000000;  // pairs share a time
    if (i % 37 == 5) m.log_ns -= 3500000;                        // a few come late
    if (m.topic == 0) {
      m.bytes = CdrString("Hello, world! " + std::to_string(i));
    } else {
      const std::size_t size = m.topic == 2 && i % 50 == 2 ? 70000 : rng() % 300;
      for (std::size_t k = 0; k < size; ++k) m.bytes.push_back(static_cast<std::uint8_t>(rng()));
    }
    out.push_back(std::move(m));
  }
  return out;
}

void WriteAll(MessageSink* sink,
              const std::vector<StoredTopic>& topics,
              const std::vector<Msg>& ms) {
  std::vector<std::size_t> ids;
  for (const StoredTopic& t : topics) ids.push_back(sink->AddTopic(t));
  for (const Msg& m : ms) {
    sink->Write(ids[m.topic], m.log_ns, m.log_ns + 7, m.bytes.data(), m.bytes.size());
  }
}

/// `ms` in log-time order (stable: ties keep their order), as a reader gives them.
std::vector<Msg> Sorted(std::vector<Msg> ms) {
  std::stable_sort(
      ms.begin(), ms.end(), [](const Msg& a, const Msg& b) { return a.log_ns < b.log_ns; });
  return ms;
}

void ExpectReadsBack(const MessageSource& s, const std::vector<Msg>& written) {
  const std::vector<StoredTopic> topics = SampleTopics();
  ASSERT_EQ(s.topics().size(), topics.size());
  for (std::size_t i = 0; i < topics.size(); ++i) {
    EXPECT_EQ(s.topics()[i].name, topics[i].name);
    EXPECT_EQ(s.topics()[i].type, topics[i].type);
    EXPECT_EQ(s.topics()[i].encoding, MessageEncoding::kCdr);
    EXPECT_EQ(s.topics()[i].definition, topics[i].definition);
  }
  EXPECT_EQ(s.topics()[0].qos, detail::kRosbag2DefaultQos);
  EXPECT_EQ(s.topics()[1].qos, topics[1].qos);
  const std::vector<Msg> expected = Sorted(written);
  const std::vector<Msg> got = ReadAll(s);
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t i = 0; i < got.size(); ++i) ASSERT_TRUE(got[i] == expected[i]) << i;
  for (std::size_t t = 0; t < 3; ++t) {
    std::size_t n = 0;
    for (const Msg& m : written) n += m.topic == t ? 1 : 0;
    EXPECT_EQ(s.topics()[t].messages, n);
  }
  // Windows and topic filters.
  const std::int64_t lo = expected[40].log_ns, hi = expected[200].log_ns;
  for (const std::vector<std::size_t>& filter :
       std::vector<std::vector<std::size_t>>{{}, {1}, {0, 2}, {2, 0}, {0, 1, 2}}) {
    std::vector<Msg> want;
    for (const Msg& m : expected) {
      const bool in_filter =
          filter.empty() || std::find(filter.begin(), filter.end(), m.topic) != filter.end();
      if (in_filter && m.log_ns >= lo && m.log_ns <= hi) want.push_back(m);
    }
    EXPECT_TRUE(ReadAll(s, filter, lo, hi) == want);
    EXPECT_EQ(s.Count(filter, lo, hi), want.size());
  }
  EXPECT_TRUE(ReadAll(s, {}, hi, lo).empty());
  EXPECT_EQ(s.Count({}, hi, lo), 0u);
  // Stopping early.
  std::size_t seen = 0;
  s.Read({}, kMin, kMax, [&](const StoredMessage&) { return ++seen < 5; });
  EXPECT_EQ(seen, 5u);
  EXPECT_EQ(Throws([&] { ReadAll(s, {3}); }).code(), ErrorCode::kInvalidInput);
}

TEST(Sqlite3Write, FileRoundTrip) {
  TempDir tmp;
  const std::string path = tmp / "out.db3";
  const std::vector<Msg> ms = SampleMessages(600, 1700000000000000000);
  {
    auto sink = CreateSqlite3(path);
    WriteAll(sink.get(), SampleTopics(), ms);
    EXPECT_FALSE(fs::exists(path));  // nothing under the final name before Finish
    sink->Finish();
  }
  EXPECT_EQ(Entries(tmp.path()), std::set<std::string>{"out.db3"});
  const auto s = OpenSqlite3(path);
  ExpectReadsBack(*s, ms);
  EXPECT_TRUE(s->warnings().empty());
  EXPECT_EQ(DetectStorageFormat(path), StorageFormat::kSqlite3);
  // Through the dispatch of storage.cpp.
  SinkOptions single;
  single.rosbag2_directory = false;
  auto again = OpenMessageSink(tmp / "again.db3", StorageFormat::kSqlite3, single);
  WriteAll(again.get(), SampleTopics(), ms);
  again->Finish();
  ExpectReadsBack(*OpenMessageSource(tmp / "again.db3"), ms);
}

TEST(Sqlite3Write, WithoutFinishLeavesNothing) {
  TempDir tmp;
  {
    auto sink = CreateSqlite3(tmp / "a.db3");
    WriteAll(sink.get(), SampleTopics(), SampleMessages(50, 0));
  }
  {
    auto sink = CreateRosbag2Directory(tmp / "bag", StorageFormat::kSqlite3);
    WriteAll(sink.get(), SampleTopics(), SampleMessages(50, 0));
  }
  EXPECT_TRUE(Entries(tmp.path()).empty());
}

TEST(Sqlite3Write, RefusesWhatItCannotWrite) {
  TempDir tmp;
  auto sink = CreateSqlite3(tmp / "a.db3");
  StoredTopic ros1;
  ros1.name = "/x";
  ros1.type = "std_msgs/String";
  ros1.encoding = MessageEncoding::kRos1;
  EXPECT_EQ(Throws([&] { sink->AddTopic(ros1); }).code(), ErrorCode::kInvalidInput);
  StoredTopic bad_qos = SampleTopics()[0];
  bad_qos.qos = "not: [a list";
  EXPECT_EQ(Throws([&] { sink->AddTopic(bad_qos); }).code(), ErrorCode::kInvalidInput);
  StoredTopic other = SampleTopics()[0];
  other.type = "std_msgs/msg/Int32";
  EXPECT_EQ(sink->AddTopic(SampleTopics()[0]), 0u);
  EXPECT_EQ(sink->AddTopic(SampleTopics()[0]), 0u);  // the same topic again
  EXPECT_EQ(Throws([&] { sink->AddTopic(other); }).code(), ErrorCode::kInvalidInput);
  EXPECT_EQ(Throws([&] { sink->Write(5, 0, 0, nullptr, 0); }).code(), ErrorCode::kInvalidInput);
  SinkOptions lz4;
  lz4.compression = "lz4";
  EXPECT_EQ(Throws([&] { CreateSqlite3(tmp / "b.db3", lz4); }).code(), ErrorCode::kInvalidConfig);
}

TEST(Rosbag2Write, Sqlite3DirectoryRoundTrip) {
  TempDir tmp;
  const std::string path = tmp / "calib_run";
  const std::vector<Msg> ms = SampleMessages(600, 1700000000000000000);
  {
    auto sink = CreateRosbag2Directory(path, StorageFormat::kSqlite3);
    WriteAll(sink.get(), SampleTopics(), ms);
    EXPECT_FALSE(fs::exists(path));
    sink->Finish();
  }
  EXPECT_EQ(Entries(tmp.path()), std::set<std::string>{"calib_run"});
  EXPECT_EQ(Entries(path), (std::set<std::string>{"calib_run_0.db3", "metadata.yaml"}));
  const auto s = OpenRosbag2Directory(path);
  EXPECT_EQ(s->format(), StorageFormat::kSqlite3);
  ExpectReadsBack(*s, ms);
  EXPECT_TRUE(s->warnings().empty()) << s->warnings().front();
  const Rosbag2Metadata m =
      ParseRosbag2Metadata(ReadFile(path + "/metadata.yaml"), path + "/metadata.yaml");
  EXPECT_EQ(m.version, 5);
  EXPECT_EQ(m.storage_identifier, "sqlite3");
  EXPECT_EQ(m.relative_file_paths, std::vector<std::string>{"calib_run_0.db3"});
  EXPECT_EQ(m.message_count, ms.size());
  const std::vector<Msg> sorted = Sorted(ms);
  EXPECT_EQ(m.starting_time_ns, sorted.front().log_ns);
  EXPECT_EQ(m.duration_ns, sorted.back().log_ns - sorted.front().log_ns);
  ASSERT_EQ(m.files.size(), 1u);
  EXPECT_EQ(m.files[0].message_count, ms.size());
  ASSERT_EQ(m.topics.size(), 3u);
  EXPECT_EQ(m.topics[0].message_count, 200u);
  EXPECT_EQ(m.topics[0].offered_qos_profiles, detail::kRosbag2DefaultQos);
  // The dispatch writes a directory by default.
  auto again = OpenMessageSink(tmp / "again", StorageFormat::kSqlite3);
  WriteAll(again.get(), SampleTopics(), ms);
  again->Finish();
  ExpectReadsBack(*OpenMessageSource(tmp / "again"), ms);
  EXPECT_EQ(DetectStorageFormat(tmp / "again"), StorageFormat::kSqlite3);
}

TEST(Rosbag2Write, McapDirectoryRoundTrip) {
  TempDir tmp;
  const std::string path = tmp / "run";
  const std::vector<Msg> ms = SampleMessages(600, 1700000000000000000);
  {
    auto sink = CreateRosbag2Directory(path, StorageFormat::kMcap);
    WriteAll(sink.get(), SampleTopics(), ms);
    sink->Finish();
  }
  EXPECT_EQ(Entries(path), (std::set<std::string>{"run_0.mcap", "metadata.yaml"}));
  const Rosbag2Metadata m =
      ParseRosbag2Metadata(ReadFile(path + "/metadata.yaml"), path + "/metadata.yaml");
  EXPECT_EQ(m.version, 9);
  EXPECT_EQ(m.storage_identifier, "mcap");
  const auto s = OpenRosbag2Directory(path);
  EXPECT_EQ(s->format(), StorageFormat::kMcap);
  ExpectReadsBack(*s, ms);
}

TEST(Rosbag2Write, UnwritableDestinations) {
  TempDir tmp;
  const std::string missing = tmp / "no/such/dir";
  EXPECT_EQ(Throws([&] { CreateSqlite3(missing + "/a.db3"); }).code(), ErrorCode::kIo);
  EXPECT_EQ(
      Throws([&] { CreateRosbag2Directory(missing + "/bag", StorageFormat::kSqlite3); }).code(),
      ErrorCode::kIo);
  WriteFile(tmp / "exists.db3", "x");
  fs::create_directory(tmp / "exists");
  EXPECT_EQ(Throws([&] { CreateSqlite3(tmp / "exists.db3"); }).code(), ErrorCode::kIo);
  EXPECT_EQ(Throws([&] { CreateRosbag2Directory(tmp / "exists", StorageFormat::kSqlite3); }).code(),
            ErrorCode::kIo);
  // A file where the directory should be made.
  WriteFile(tmp / "file", "x");
  EXPECT_EQ(Throws([&] { CreateSqlite3(tmp / "file/a.db3"); }).code(), ErrorCode::kIo);
  EXPECT_EQ(Throws([&] { CreateRosbag2Directory(tmp / "file/b", StorageFormat::kSqlite3); }).code(),
            ErrorCode::kIo);
  EXPECT_EQ(Throws([&] { CreateRosbag2Directory(tmp / "ros1", StorageFormat::kRos1); }).code(),
            ErrorCode::kInvalidInput);
  EXPECT_EQ(Entries(tmp.path()), (std::set<std::string>{"exists", "exists.db3", "file"}));
}

// ---------------------------------------------------------------------------------------------
// An independent writer and reader: python3's sqlite3 module.
// ---------------------------------------------------------------------------------------------

constexpr char kHumbleWriter[] = R"PY(
import sqlite3, struct, sys
db = sqlite3.connect(sys.argv[1])
db.executescript('''
CREATE TABLE topics(id INTEGER PRIMARY KEY,name TEXT NOT NULL,type TEXT NOT NULL,serialization_format TEXT NOT NULL,offered_qos_profiles TEXT NOT NULL);
CREATE TABLE messages(id INTEGER PRIMARY KEY,topic_id INTEGER NOT NULL,timestamp INTEGER NOT NULL, data BLOB NOT NULL);
CREATE INDEX timestamp_idx ON messages (timestamp ASC);
''')
qos = "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n"
db.execute("INSERT INTO topics VALUES (?,?,?,?,?)", (1, "/chatter", "std_msgs/msg/String", "cdr", qos))
db.execute("INSERT INTO topics VALUES (?,?,?,?,?)", (2, "/motor", "sensor_msgs/msg/JointState", "cdr", ""))
db.execute("INSERT INTO topics VALUES (?,?,?,?,?)", (5, "/json", "std_msgs/msg/String", "json", ""))
def cdr_string(s):
    b = s.encode() + b"\0"
    return b"\x00\x01\x00\x00" + struct.pack("<I", len(b)) + b
rows = []
for i in range(50):
    rows.append((1, 1000 + 10 * i, cdr_string("Hello, world! %d" % i)))
    rows.append((2, 1000 + 10 * i + 5, bytes([i % 256]) * i))
rows.append((5, 1003, b"{}"))
rows.append((99, 1004, b"orphan"))
for r in reversed(rows):  # stored out of time order: the reader sorts by timestamp
    db.execute("INSERT INTO messages (topic_id, timestamp, data) VALUES (?,?,?)", r)
db.commit()
db.close()
)PY";

TEST(Python, ReadsAHumbleDb3WrittenByPython) {
  if (!HavePythonSqlite3()) GTEST_SKIP() << "python3 with its sqlite3 module is not installed";
  TempDir tmp;
  std::string out;
  ASSERT_EQ(RunPython(tmp, kHumbleWriter, "'" + (tmp / "humble.db3") + "'", &out), 0) << out;
  const auto s = OpenSqlite3(tmp / "humble.db3");
  ASSERT_EQ(s->topics().size(), 2u);  // the json topic is skipped
  EXPECT_EQ(s->topics()[0].name, "/chatter");
  EXPECT_EQ(s->topics()[0].qos, "- history: 3\n  depth: 0\n  reliability: 1\n  durability: 2\n");
  EXPECT_EQ(s->topics()[0].definition, "");  // Humble stores none
  EXPECT_EQ(s->topics()[1].name, "/motor");
  EXPECT_EQ(s->topics()[0].messages, 50u);
  EXPECT_EQ(s->topics()[1].messages, 50u);
  EXPECT_EQ(s->topics()[0].first_ns, 1000);
  EXPECT_EQ(s->topics()[1].last_ns, 1495);
  const std::vector<std::string> w = s->warnings();
  ASSERT_EQ(w.size(), 2u);
  EXPECT_TRUE(Contains(w[0], "/json") && Contains(w[0], "'json'")) << w[0];
  EXPECT_TRUE(Contains(w[1], "2 messages belong to no readable topic")) << w[1];
  const std::vector<Msg> all = ReadAll(*s);
  ASSERT_EQ(all.size(), 100u);
  for (std::size_t i = 0; i < all.size(); ++i) {
    const std::size_t k = i / 2;
    EXPECT_EQ(all[i].topic, i % 2);
    EXPECT_EQ(all[i].log_ns, static_cast<std::int64_t>(1000 + 10 * k + 5 * (i % 2)));
    if (i % 2 == 0) {
      EXPECT_EQ(DecodeCdrString(all[i].bytes), "Hello, world! " + std::to_string(k));
    } else {
      EXPECT_EQ(all[i].bytes, std::vector<std::uint8_t>(k, static_cast<std::uint8_t>(k)));
    }
  }
  EXPECT_EQ(s->Count({}, kMin, kMax), 100u);
  EXPECT_EQ(s->Count({1}, 1000, 1100), 10u);
  EXPECT_EQ(ReadAll(*s, {1}, 1000, 1100).size(), 10u);
  // A directory holding it, without metadata.yaml.
  fs::create_directory(tmp / "bag");
  fs::copy_file(tmp / "humble.db3", tmp / "bag/humble.db3");
  EXPECT_EQ(ReadAll(*OpenRosbag2Directory(tmp / "bag")).size(), 100u);
}

constexpr char kChecker[] = R"PY(
import sqlite3, sys
ours = sqlite3.connect("file:" + sys.argv[1] + "?mode=ro", uri=True)
theirs = sqlite3.connect("file:" + sys.argv[2] + "?immutable=1", uri=True)  # shared, read-only
def schema(db):
    return sorted(db.execute("SELECT type, name, tbl_name, sql FROM sqlite_master"))
# The same tables, columns and index as the file rosbag2 (Rolling, schema 4) wrote.
assert schema(ours) == schema(theirs), (schema(ours), schema(theirs))
assert list(ours.execute("SELECT schema_version, ros_distro FROM schema")) == [(4, "")]
topics = list(ours.execute("SELECT id, name, type, serialization_format, type_description_hash FROM topics ORDER BY id"))
assert topics == [(1, "/chatter", "std_msgs/msg/String", "cdr", ""),
                  (2, "/motor", "sensor_msgs/msg/JointState", "cdr", ""),
                  (3, "/livox/lidar", "livox_ros_driver2/msg/CustomMsg", "cdr", "")], topics
qos = list(ours.execute("SELECT offered_qos_profiles FROM topics ORDER BY id"))
assert qos[0][0].startswith("- history: 1\n  depth: 10\n"), qos
assert qos[1][0] == "- history: 1\n  depth: 5\n  reliability: 2\n  durability: 2\n", qos
defs = list(ours.execute("SELECT topic_type, encoding, encoded_message_definition, type_description_hash FROM message_definitions ORDER BY id"))
assert defs == [("std_msgs/msg/String", "ros2msg", "string data\n", ""),
                ("livox_ros_driver2/msg/CustomMsg", "ros2msg", "uint64 timebase\nuint32 point_num\n", "")], defs
rows = list(ours.execute("SELECT topic_id, timestamp, data FROM messages ORDER BY id"))
assert len(rows) == int(sys.argv[3]), len(rows)
assert rows[0][0] == 1 and rows[0][1] == int(sys.argv[4]), rows[0]
assert rows[0][2] == b"\x00\x01\x00\x00\x10\x00\x00\x00Hello, world! 0\x00", rows[0][2]
assert all(type(r[2]) is bytes for r in rows)
meta = list(ours.execute("SELECT metadata_version, metadata FROM metadata"))
assert len(meta) == 1 and meta[0][0] == 5, meta
assert "storage_identifier: sqlite3" in meta[0][1] and "message_count: %s" % sys.argv[3] in meta[0][1], meta
assert "rosbag2_bagfile_information" not in meta[0][1]
assert list(ours.execute("PRAGMA integrity_check")) == [("ok",)]
print("OK")
)PY";

TEST(Python, ChecksTheSchemaAndRowsOfOurFile) {
  if (!HavePythonSqlite3()) GTEST_SKIP() << "python3 with its sqlite3 module is not installed";
  TempDir tmp;
  const std::vector<Msg> ms = SampleMessages(300, 1700000000000000000);
  {
    auto sink = CreateSqlite3(tmp / "ours.db3");
    WriteAll(sink.get(), SampleTopics(), ms);
    sink->Finish();
  }
  std::string out;
  const std::string args = "'" + (tmp / "ours.db3") + "' '" + kRos2 +
                           "/cdr_test_sqlite3/cdr_test_0.db3' " + std::to_string(ms.size()) + " " +
                           std::to_string(ms[0].log_ns);
  EXPECT_EQ(RunPython(tmp, kChecker, args, &out), 0) << out;
  EXPECT_TRUE(Contains(out, "OK")) << out;
  // The metadata row parses as rosbag2's metadata (the map without its wrapper).
  std::string row;
  ASSERT_EQ(RunPython(tmp,
                      "import sqlite3, sys\n"
                      "db = sqlite3.connect('file:' + sys.argv[1] + '?mode=ro', uri=True)\n"
                      "sys.stdout.write(list(db.execute('SELECT metadata FROM metadata'))[0][0])\n",
                      "'" + (tmp / "ours.db3") + "'",
                      &row),
            0)
      << row;
  const Rosbag2Metadata m = ParseRosbag2Metadata(
      "rosbag2_bagfile_information:\n" +
          [&] {
            std::string indented, line;
            std::istringstream in(row);
            while (std::getline(in, line)) indented += "  " + line + "\n";
            return indented;
          }(),
      "metadata row");
  EXPECT_EQ(m.message_count, ms.size());
  EXPECT_EQ(m.relative_file_paths, std::vector<std::string>{"ours.db3"});
  EXPECT_EQ(m.topics.size(), 3u);
}

TEST(Python, ADatabaseThatIsNotABag) {
  if (!HavePythonSqlite3()) GTEST_SKIP() << "python3 with its sqlite3 module is not installed";
  TempDir tmp;
  std::string out;
  ASSERT_EQ(RunPython(tmp,
                      "import sqlite3, sys\n"
                      "db = sqlite3.connect(sys.argv[1])\n"
                      "db.execute('CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT, type "
                      "TEXT, serialization_format TEXT)')\n"
                      "db.commit()\n"
                      "db = sqlite3.connect(sys.argv[2])\n"
                      "db.execute('CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT)')\n"
                      "db.execute('CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id "
                      "INTEGER, timestamp INTEGER, data BLOB)')\n"
                      "db.commit()\n",
                      "'" + (tmp / "a.db3") + "' '" + (tmp / "b.db3") + "'",
                      &out),
            0)
      << out;
  Error e = Throws([&] { OpenSqlite3(tmp / "a.db3"); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "a.db3") && Contains(e.what(), "no `messages` table")) << e.what();
  e = Throws([&] { OpenSqlite3(tmp / "b.db3"); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "no `type` column")) << e.what();
}

// ---------------------------------------------------------------------------------------------
// Split bags.
// ---------------------------------------------------------------------------------------------

/// Writes `ms` of the sample topics `use` (in that declaration order) to a sqlite3 file.
void WriteSqlite3(const std::string& path,
                  const std::vector<std::size_t>& use,
                  const std::vector<Msg>& ms) {
  const std::vector<StoredTopic> all = SampleTopics();
  auto sink = CreateSqlite3(path);
  std::vector<std::size_t> id(all.size(), 99);
  for (const std::size_t t : use) id[t] = sink->AddTopic(all[t]);
  for (const Msg& m : ms)
    sink->Write(id[m.topic], m.log_ns, m.log_ns, m.bytes.data(), m.bytes.size());
  sink->Finish();
}

std::vector<Msg> Only(const std::vector<Msg>& ms, const std::vector<std::size_t>& topics) {
  std::vector<Msg> out;
  for (const Msg& m : ms) {
    if (std::find(topics.begin(), topics.end(), m.topic) != topics.end()) out.push_back(m);
  }
  return out;
}

std::string SplitMetadata(const std::vector<std::string>& files) {
  Rosbag2Metadata m;
  m.version = 5;
  m.storage_identifier = "sqlite3";
  m.relative_file_paths = files;
  for (const StoredTopic& t : SampleTopics()) {
    Rosbag2Topic r;
    r.name = t.name;
    r.type = t.type;
    m.topics.push_back(r);
  }
  return WriteRosbag2Metadata(m);
}

TEST(SplitBag, TwoFilesReadInOrder) {
  TempDir tmp;
  const std::vector<Msg> ms = SampleMessages(600, 1700000000000000000);
  const std::vector<Msg> first(ms.begin(), ms.begin() + 300), second(ms.begin() + 300, ms.end());
  fs::create_directory(tmp / "bag");
  // The first file has no /livox/lidar; the second declares its topics in another order.
  WriteSqlite3(tmp / "bag/bag_0.db3", {0, 1}, Only(first, {0, 1}));
  WriteSqlite3(tmp / "bag/bag_1.db3", {2, 1, 0}, second);
  WriteFile(tmp / "bag/metadata.yaml", SplitMetadata({"bag_0.db3", "bag_1.db3"}));
  const auto s = OpenRosbag2Directory(tmp / "bag");
  std::vector<Msg> expected = Only(first, {0, 1});
  expected.insert(expected.end(), second.begin(), second.end());
  ASSERT_EQ(s->topics().size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) EXPECT_EQ(s->topics()[i].name, SampleTopics()[i].name);
  EXPECT_TRUE(ReadAll(*s) == Sorted(expected));
  EXPECT_EQ(s->Count({}, kMin, kMax), expected.size());
  // A window across the split, a filter.
  const std::int64_t lo = ms[250].log_ns, hi = ms[350].log_ns;
  std::vector<Msg> want;
  for (const Msg& m : Sorted(expected)) {
    if (m.topic == 1 && m.log_ns >= lo && m.log_ns <= hi) want.push_back(m);
  }
  EXPECT_TRUE(ReadAll(*s, {1}, lo, hi) == want);
  EXPECT_EQ(s->Count({1}, lo, hi), want.size());
  // Only the second file holds /livox/lidar.
  EXPECT_TRUE(ReadAll(*s, {2}) == Only(Sorted(expected), {2}));
  EXPECT_EQ(s->topics()[2].messages, Only(expected, {2}).size());
  EXPECT_EQ(s->topics()[0].first_ns, ms[0].log_ns);
  EXPECT_EQ(s->file_bytes(),
            fs::file_size(tmp / "bag/bag_0.db3") + fs::file_size(tmp / "bag/bag_1.db3"));
  // The warning about metadata.yaml's counts (it says 0).
  bool counted = false;
  for (const std::string& w : s->warnings()) counted |= Contains(w, "metadata.yaml counts 0");
  EXPECT_TRUE(counted);
}

TEST(SplitBag, OverlappingFilesAreMerged) {
  TempDir tmp;
  fs::create_directory(tmp / "bag");
  // Two files whose time ranges overlap (10000 messages each, interleaved times), plus ties.
  std::vector<Msg> a, b;
  for (int i = 0; i < 10000; ++i) {
    a.push_back({0, 1000 + 2 * i, CdrString("a" + std::to_string(i))});
    b.push_back({1, 1001 + 2 * i + (i % 7 == 0 ? -1 : 0), CdrString("b" + std::to_string(i))});
  }
  b.push_back({1, 50000, CdrString("late")});
  WriteSqlite3(tmp / "bag/x_0.db3", {0}, a);
  WriteSqlite3(tmp / "bag/x_1.db3", {1}, b);
  WriteFile(tmp / "bag/metadata.yaml", SplitMetadata({"x_0.db3", "x_1.db3"}));
  const auto s = OpenRosbag2Directory(tmp / "bag");
  std::vector<Msg> expected = a;  // file order breaks ties
  expected.insert(expected.end(), b.begin(), b.end());
  expected = Sorted(expected);
  const std::vector<Msg> got = ReadAll(*s);
  ASSERT_EQ(got.size(), expected.size());
  EXPECT_TRUE(got == expected);
  // A window inside the overlap, and stopping early there.
  std::vector<Msg> want;
  for (const Msg& m : expected) {
    if (m.log_ns >= 5000 && m.log_ns <= 9000) want.push_back(m);
  }
  EXPECT_TRUE(ReadAll(*s, {}, 5000, 9000) == want);
  std::size_t seen = 0;
  s->Read({}, kMin, kMax, [&](const StoredMessage&) { return ++seen < 10; });
  EXPECT_EQ(seen, 10u);
}

TEST(SplitBag, WithoutMetadataInNaturalOrder) {
  TempDir tmp;
  fs::create_directory(tmp / "bag");
  // bag_2 before bag_10; each file's one topic is named after it, so the topics' order shows
  // the files'.
  for (int i : {10, 0, 2, 1}) {
    auto sink = CreateSqlite3(tmp / ("bag/bag_" + std::to_string(i) + ".db3"));
    StoredTopic t = SampleTopics()[0];
    t.name = "/t" + std::to_string(i);
    const auto bytes = CdrString(std::to_string(i));
    sink->Write(sink->AddTopic(t), i, i, bytes.data(), bytes.size());
    sink->Finish();
  }
  WriteFile(tmp / "bag/notes.txt", "not a storage file");
  const auto s = OpenRosbag2Directory(tmp / "bag");
  ASSERT_EQ(s->topics().size(), 4u);
  EXPECT_EQ(s->topics()[0].name, "/t0");
  EXPECT_EQ(s->topics()[1].name, "/t1");
  EXPECT_EQ(s->topics()[2].name, "/t2");
  EXPECT_EQ(s->topics()[3].name, "/t10");
  ASSERT_EQ(s->warnings().size(), 1u);
  EXPECT_TRUE(Contains(s->warnings()[0], "read the 4 storage files found")) << s->warnings()[0];
  const std::vector<Msg> all = ReadAll(*s);
  ASSERT_EQ(all.size(), 4u);
  EXPECT_EQ(DecodeCdrString(all[3].bytes), "10");
}

// ---------------------------------------------------------------------------------------------
// Compression.
// ---------------------------------------------------------------------------------------------

TEST(Compression, PerMessageZstdIsDecompressed) {
  TempDir tmp;
  fs::create_directory(tmp / "bag");
  const std::vector<Msg> ms = SampleMessages(90, 0);
  std::vector<Msg> compressed = ms;
  for (Msg& m : compressed) {
    std::vector<std::uint8_t> out(ZSTD_compressBound(m.bytes.size()));
    const std::size_t n = ZSTD_compress(out.data(), out.size(), m.bytes.data(), m.bytes.size(), 3);
    ASSERT_EQ(ZSTD_isError(n), 0u);
    out.resize(n);
    m.bytes = out;
  }
  WriteSqlite3(tmp / "bag/c_0.db3", {0, 1, 2}, compressed);
  Rosbag2Metadata m = ParseRosbag2Metadata(SplitMetadata({"c_0.db3"}), "m");
  m.compression_format = "zstd";
  m.compression_mode = "MESSAGE";
  WriteFile(tmp / "bag/metadata.yaml", WriteRosbag2Metadata(m));
  EXPECT_TRUE(ReadAll(*OpenRosbag2Directory(tmp / "bag")) == Sorted(ms));
  // A message that is not zstd.
  fs::create_directory(tmp / "bad");
  WriteSqlite3(tmp / "bad/c_0.db3", {0, 1, 2}, ms);
  WriteFile(tmp / "bad/metadata.yaml", WriteRosbag2Metadata(m));
  const Error e = Throws([&] { ReadAll(*OpenRosbag2Directory(tmp / "bad")); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "not zstd-compressed")) << e.what();
  // Whole-file compression: a clear refusal.
  m.compression_mode = "FILE";
  m.relative_file_paths = {"c_0.db3.zstd"};
  WriteFile(tmp / "bag/metadata.yaml", WriteRosbag2Metadata(m));
  const Error f = Throws([&] { OpenRosbag2Directory(tmp / "bag"); });
  EXPECT_EQ(f.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(f.what(), "ros2 bag decompress")) << f.what();
  m.compression_mode = "MESSAGE";
  m.compression_format = "lz4";
  WriteFile(tmp / "bag/metadata.yaml", WriteRosbag2Metadata(m));
  EXPECT_EQ(Throws([&] { OpenRosbag2Directory(tmp / "bag"); }).code(), ErrorCode::kParse);
}

// ---------------------------------------------------------------------------------------------
// Damage.
// ---------------------------------------------------------------------------------------------

TEST(Damage, TruncatedDb3NeverCrashes) {
  TempDir tmp;
  const std::vector<Msg> ms = SampleMessages(600, 1700000000000000000);
  {
    auto sink = CreateSqlite3(tmp / "full.db3");
    WriteAll(sink.get(), SampleTopics(), ms);
    sink->Finish();
  }
  const std::string full = ReadFile(tmp / "full.db3");
  ASSERT_GT(full.size(), 100000u);
  std::vector<std::size_t> cuts = {0, 1, 15, 16, 17, 99, 100, 101, 1000, 4095, 4096, 4097, 8192};
  for (std::size_t k = 1; k < 24; ++k) cuts.push_back(full.size() * k / 24);
  cuts.push_back(full.size() - 4096);
  cuts.push_back(full.size() - 1);
  std::size_t read = 0, refused = 0;
  for (const std::size_t cut : cuts) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    const std::string path = tmp / ("cut_" + std::to_string(cut) + ".db3");
    WriteFile(path, full.substr(0, cut));
    try {
      const auto s = OpenSqlite3(path);
      const std::vector<Msg> got = ReadAll(*s);
      EXPECT_LE(got.size(), ms.size());
      s->Count({}, kMin, kMax);
      ++read;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kParse) << e.what();
      EXPECT_TRUE(Contains(e.what(), path)) << e.what();
      ++refused;
    }
  }
  EXPECT_GT(refused, 10u);
  // The bytes after the last page are not needed: everything of the full file reads.
  EXPECT_EQ(ReadAll(*OpenSqlite3(tmp / "full.db3")).size(), ms.size());
  std::printf(
      "truncated .db3: %zu cuts refused with kParse, %zu read what sqlite could\n", refused, read);
}

TEST(Damage, GarbageNamedDb3) {
  TempDir tmp;
  std::mt19937 rng(3);
  std::string garbage(20000, '\0');
  for (char& c : garbage) c = static_cast<char>(rng());
  WriteFile(tmp / "garbage.db3", garbage);
  Error e = Throws([&] { OpenSqlite3(tmp / "garbage.db3"); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "not a sqlite3 database")) << e.what();
  // The sqlite3 magic, then garbage.
  WriteFile(tmp / "magic.db3", std::string("SQLite format 3\0", 16) + garbage);
  e = Throws([&] { ReadAll(*OpenSqlite3(tmp / "magic.db3")); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "magic.db3")) << e.what();
  WriteFile(tmp / "empty.db3", "");
  EXPECT_EQ(Throws([&] { OpenSqlite3(tmp / "empty.db3"); }).code(), ErrorCode::kParse);
  EXPECT_EQ(Throws([&] { OpenSqlite3(tmp / "missing.db3"); }).code(), ErrorCode::kIo);
  // A directory of such files.
  fs::create_directory(tmp / "bag");
  fs::copy_file(tmp / "garbage.db3", tmp / "bag/garbage.db3");
  e = Throws([&] { OpenRosbag2Directory(tmp / "bag"); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "neither an MCAP file nor a sqlite3 database")) << e.what();
}

TEST(Damage, DirectoriesThatAreNoBag) {
  TempDir tmp;
  fs::create_directory(tmp / "empty");
  for (const auto& f :
       {std::function<void()>([&] { OpenRosbag2Directory(tmp / "empty"); }),
        std::function<void()>([&] { detail::Rosbag2DirectoryFormat(tmp / "empty"); })}) {
    const Error e = Throws(f);
    EXPECT_EQ(e.code(), ErrorCode::kParse);
    EXPECT_TRUE(
        Contains(e.what(), "not a rosbag2 directory: no metadata.yaml and no .mcap or .db3 file"))
        << e.what();
  }
  fs::create_directory(tmp / "bag");
  fs::copy_file(kRos2 + "/talker_sqlite3/talker.db3", tmp / "bag/talker.db3");
  const std::string meta = ReadFile(kRos2 + "/talker_sqlite3/metadata.yaml");
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = meta;
    t.replace(t.find(from), from.size(), to);
    WriteFile(tmp / "bag/metadata.yaml", t);
  };
  with("version: 4", "version: 11");
  Error e = Throws([&] { OpenRosbag2Directory(tmp / "bag"); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "metadata.yaml: line 2: metadata version 11")) << e.what();
  with("    - talker.db3", "    - talker.db3\n    - talker_1.db3");
  e = Throws([&] { OpenRosbag2Directory(tmp / "bag"); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "talker_1.db3, which is missing")) << e.what();
  with("storage_identifier: sqlite3", "storage_identifier: rosbags");
  e = Throws([&] { OpenRosbag2Directory(tmp / "bag"); });
  EXPECT_TRUE(Contains(e.what(), "storage_identifier 'rosbags'")) << e.what();
  EXPECT_EQ(Throws([&] { detail::Rosbag2DirectoryFormat(tmp / "bag"); }).code(), ErrorCode::kParse);
  with("  storage_identifier: sqlite3\n", "");
  e = Throws([&] { OpenRosbag2Directory(tmp / "bag"); });
  EXPECT_TRUE(Contains(e.what(), "no `storage_identifier`")) << e.what();
  with("  relative_file_paths:\n    - talker.db3\n", "");
  e = Throws([&] { OpenRosbag2Directory(tmp / "bag"); });
  EXPECT_TRUE(Contains(e.what(), "no `relative_file_paths`")) << e.what();
  with("    - talker.db3", "    []");
  e = Throws([&] { OpenRosbag2Directory(tmp / "bag"); });
  EXPECT_TRUE(Contains(e.what(), "lists no storage file")) << e.what();
  // The storage file is garbage.
  with("version: 4", "version: 4");
  WriteFile(tmp / "bag/talker.db3", "garbage, not a database");
  e = Throws([&] { OpenRosbag2Directory(tmp / "bag"); });
  EXPECT_EQ(e.code(), ErrorCode::kParse);
  EXPECT_TRUE(Contains(e.what(), "talker.db3")) << e.what();
}

}  // namespace
}  // namespace limo::bag
