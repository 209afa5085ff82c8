// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The MCAP reader and writer (src/bag/mcap.cpp): real rosbag2-written files, round trips
// through the writer with every compression and chunk size, time windows and topic filters,
// files cut at every byte, corrupt bytes, hand-made records (unknown opcodes, undeclared
// channels, unsupported compression, foreign encodings).
// With LIMO_WRITE_MCAP_SEEDS=<dir> in the environment, McapSeeds.Write writes the fuzzer's seed
// files there.

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <tuple>
#include <vector>

#include "limo/bag/mcap.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {
namespace {

namespace fs = std::filesystem;

const std::string kRos2Data = std::string(LIMO_DATA_DIR) + "/ros2";

/// A fresh directory, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ =
        fs::temp_directory_path() / ("limo_test_mcap_" + std::string(info->name()) + "_" +
                                     std::to_string(::getpid()) + "_" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  std::string File(const std::string& name) const { return (path_ / name).string(); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

std::vector<std::uint8_t> ReadFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(in), {});
}

struct Msg {
  std::size_t topic = 0;
  std::int64_t log_ns = 0, publish_ns = 0;
  std::vector<std::uint8_t> data;
  bool operator==(const Msg& o) const {
    return topic == o.topic && log_ns == o.log_ns && publish_ns == o.publish_ns && data == o.data;
  }
};

std::vector<Msg> ReadAll(const MessageSource& src,
                         const std::vector<std::size_t>& topics = {},
                         std::int64_t begin = std::numeric_limits<std::int64_t>::min(),
                         std::int64_t end = std::numeric_limits<std::int64_t>::max()) {
  std::vector<Msg> out;
  src.Read(topics, begin, end, [&](const StoredMessage& m) {
    out.push_back(
        {m.topic, m.log_ns, m.publish_ns, std::vector<std::uint8_t>(m.data, m.data + m.size)});
    return true;
  });
  return out;
}

/// The text of a CDR std_msgs/msg/String: 4-byte encapsulation, u32 length with the NUL, bytes.
std::string CdrString(const std::vector<std::uint8_t>& d) {
  EXPECT_GE(d.size(), 8u);
  if (d.size() < 8) return {};
  std::uint32_t n = 0;
  std::memcpy(&n, d.data() + 4, 4);
  EXPECT_EQ(d[0], 0);
  EXPECT_EQ(d[1], 1);  // little endian
  EXPECT_LE(8u + n, d.size());
  EXPECT_GE(n, 1u);
  if (n == 0 || 8u + n > d.size()) return {};
  EXPECT_EQ(d[8 + n - 1], 0);
  return std::string(reinterpret_cast<const char*>(d.data() + 8), n - 1);
}

std::vector<std::uint8_t> CdrStringBytes(const std::string& s) {
  std::vector<std::uint8_t> d = {0, 1, 0, 0};
  const auto n = static_cast<std::uint32_t>(s.size() + 1);
  d.resize(8);
  std::memcpy(d.data() + 4, &n, 4);
  d.insert(d.end(), s.begin(), s.end());
  d.push_back(0);
  return d;
}

std::size_t TopicIndex(const MessageSource& src, const std::string& name) {
  for (std::size_t i = 0; i < src.topics().size(); ++i) {
    if (src.topics()[i].name == name) return i;
  }
  ADD_FAILURE() << "no topic " << name;
  return 0;
}

void ExpectTimeOrder(const std::vector<Msg>& msgs) {
  for (std::size_t i = 1; i < msgs.size(); ++i) ASSERT_LE(msgs[i - 1].log_ns, msgs[i].log_ns) << i;
}

void ExpectCountsMatch(const MessageSource& src) {
  const auto all = ReadAll(src);
  EXPECT_EQ(
      src.Count(
          {}, std::numeric_limits<std::int64_t>::min(), std::numeric_limits<std::int64_t>::max()),
      all.size());
  for (std::size_t t = 0; t < src.topics().size(); ++t) {
    std::vector<Msg> mine;
    for (const Msg& m : all) {
      if (m.topic == t) mine.push_back(m);
    }
    const StoredTopic& st = src.topics()[t];
    EXPECT_EQ(st.messages, mine.size()) << st.name;
    if (!mine.empty()) {
      EXPECT_EQ(st.first_ns, mine.front().log_ns) << st.name;
      EXPECT_EQ(st.last_ns, mine.back().log_ns) << st.name;
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Real files written by rosbag2.
// ---------------------------------------------------------------------------------------------

TEST(McapReal, TalkerTopicsTypesCountsAndTexts) {
  const auto src = OpenMcap(kRos2Data + "/talker_mcap/talker.mcap");
  EXPECT_EQ(src->format(), StorageFormat::kMcap);
  EXPECT_TRUE(src->warnings().empty()) << src->warnings().front();
  EXPECT_EQ(src->file_bytes(), 12880u);
  const std::size_t topic = TopicIndex(*src, "/topic");
  const std::size_t rosout = TopicIndex(*src, "/rosout");
  const StoredTopic& t = src->topics()[topic];
  EXPECT_EQ(t.type, "std_msgs/msg/String");
  EXPECT_EQ(t.encoding, MessageEncoding::kCdr);
  EXPECT_EQ(t.messages, 10u);
  EXPECT_NE(t.definition.find("string data"), std::string::npos) << t.definition;
  EXPECT_NE(t.qos.find("history"), std::string::npos);
  const StoredTopic& r = src->topics()[rosout];
  EXPECT_EQ(r.type, "rcl_interfaces/msg/Log");
  EXPECT_EQ(r.messages, 10u);
  EXPECT_FALSE(r.definition.empty());
  ExpectCountsMatch(*src);

  const auto all = ReadAll(*src);
  ExpectTimeOrder(all);
  const auto texts = ReadAll(*src, {topic});
  ASSERT_EQ(texts.size(), 10u);
  for (std::size_t i = 0; i < texts.size(); ++i) {
    EXPECT_EQ(CdrString(texts[i].data), "Hello, world! " + std::to_string(i));
    EXPECT_GE(texts[i].log_ns, texts[i].publish_ns);  // received after it was sent
  }
  // A window around the 3rd..6th message.
  const auto window = ReadAll(*src, {topic}, texts[2].log_ns, texts[5].log_ns);
  ASSERT_EQ(window.size(), 4u);
  EXPECT_EQ(window.front(), texts[2]);
  EXPECT_EQ(src->Count({topic}, texts[2].log_ns, texts[5].log_ns), 4u);
}

TEST(McapReal, CdrTestTopicsAndCounts) {
  for (const auto& e : fs::directory_iterator(kRos2Data + "/cdr_test_mcap")) {
    if (e.path().extension() != ".mcap") continue;
    const auto src = OpenMcap(e.path().string());
    EXPECT_TRUE(src->warnings().empty());
    const StoredTopic& basic = src->topics()[TopicIndex(*src, "/test_topic")];
    const StoredTopic& arrays = src->topics()[TopicIndex(*src, "/array_topic")];
    EXPECT_EQ(basic.type, "test_msgs/msg/BasicTypes");
    EXPECT_EQ(arrays.type, "test_msgs/msg/Arrays");
    EXPECT_EQ(basic.messages, 3u);
    EXPECT_EQ(arrays.messages, 4u);
    EXPECT_FALSE(basic.definition.empty());
    EXPECT_FALSE(arrays.definition.empty());
    const auto all = ReadAll(*src);
    EXPECT_EQ(all.size(), 7u);
    ExpectTimeOrder(all);
    ExpectCountsMatch(*src);
  }
}

// ---------------------------------------------------------------------------------------------
// Round trips through the writer.
// ---------------------------------------------------------------------------------------------

std::vector<StoredTopic> TestTopics() {
  StoredTopic a;
  a.name = "/livox/lidar";
  a.type = "sensor_msgs/msg/PointCloud2";
  a.encoding = MessageEncoding::kCdr;
  a.definition = "std_msgs/Header header\nuint32 height\n";
  a.qos = "- history: 3\n  depth: 0\n";
  StoredTopic b;
  b.name = "/motor";
  b.type = "std_msgs/msg/String";
  b.encoding = MessageEncoding::kCdr;
  b.definition = "string data\n";
  StoredTopic c;
  c.name = "/old";
  c.type = "std_msgs/String";
  c.encoding = MessageEncoding::kRos1;
  c.definition = "string data\n";
  c.md5sum = "992ce8a1687cec8c8bd883ec73ca41d1";
  StoredTopic d = b;  // a second topic of the same schema
  d.name = "/motor2";
  return {a, b, c, d};
}

/// Messages on the 4 topics, times jittered so that chunks overlap in time (when `monotonic`
/// is false), with ties.
std::vector<Msg> TestMessages(std::size_t n, bool monotonic) {
  std::vector<Msg> out;
  std::uint32_t x = 12345;
  for (std::size_t i = 0; i < n; ++i) {
    x = x * 1103515245u + 12345u;
    Msg m;
    m.topic = (x >> 16) % 4;
    const std::int64_t jitter = monotonic ? 0 : static_cast<std::int64_t>((x >> 8) % 400) - 200;
    m.log_ns = 1700000000000000000LL + static_cast<std::int64_t>(i / 2) * 100 + jitter;
    m.publish_ns = m.log_ns - 7;
    m.data.resize(1 + (x >> 20) % (m.topic == 0 ? 120 : 20));
    for (std::size_t k = 0; k < m.data.size(); ++k) {
      m.data[k] = static_cast<std::uint8_t>(i * 31 + k);
    }
    out.push_back(std::move(m));
  }
  return out;
}

void WriteMcap(const std::string& path, const std::vector<Msg>& msgs, const SinkOptions& o) {
  auto sink = CreateMcap(path, o);
  for (const StoredTopic& t : TestTopics()) sink->AddTopic(t);
  for (const Msg& m : msgs)
    sink->Write(m.topic, m.log_ns, m.publish_ns, m.data.data(), m.data.size());
  sink->Finish();
}

/// The order a reader must give: by log time, ties in write (file) order.
std::vector<Msg> Sorted(std::vector<Msg> msgs) {
  std::stable_sort(
      msgs.begin(), msgs.end(), [](const Msg& a, const Msg& b) { return a.log_ns < b.log_ns; });
  return msgs;
}

std::vector<Msg> Filter(const std::vector<Msg>& msgs,
                        const std::vector<std::size_t>& topics,
                        std::int64_t begin,
                        std::int64_t end) {
  std::vector<Msg> out;
  for (const Msg& m : msgs) {
    const bool topic_ok =
        topics.empty() || std::find(topics.begin(), topics.end(), m.topic) != topics.end();
    if (topic_ok && m.log_ns >= begin && m.log_ns <= end) out.push_back(m);
  }
  return out;
}

class McapRoundTrip : public ::testing::TestWithParam<std::tuple<std::string, std::size_t>> {};

TEST_P(McapRoundTrip, MessagesTopicsWindowsAndFilters) {
  const auto [compression, chunk_bytes] = GetParam();
  TempDir dir;
  const std::string path = dir.File("out.mcap");
  const auto msgs = TestMessages(600, false);
  SinkOptions o;
  o.compression = compression;
  o.chunk_bytes = chunk_bytes;
  WriteMcap(path, msgs, o);
  EXPECT_EQ(std::distance(fs::directory_iterator(dir.path()), fs::directory_iterator()), 1)
      << "only the final file remains";

  for (int from_memory = 0; from_memory < 2; ++from_memory) {
    const auto src = from_memory ? OpenMcapBytes(path, ReadFile(path)) : OpenMcap(path);
    EXPECT_TRUE(src->warnings().empty()) << src->warnings().front();
    const auto topics = TestTopics();
    ASSERT_EQ(src->topics().size(), topics.size());
    for (std::size_t i = 0; i < topics.size(); ++i) {
      const StoredTopic& t = src->topics()[i];
      EXPECT_EQ(t.name, topics[i].name);
      EXPECT_EQ(t.type, topics[i].type);
      EXPECT_EQ(t.encoding, topics[i].encoding);
      EXPECT_EQ(t.definition, topics[i].definition);
      EXPECT_EQ(t.qos, topics[i].qos);
      EXPECT_EQ(t.md5sum, topics[i].md5sum);
    }
    const auto expected = Sorted(msgs);
    EXPECT_EQ(ReadAll(*src), expected);
    ExpectCountsMatch(*src);

    const std::int64_t t0 = expected.front().log_ns, t1 = expected.back().log_ns;
    const std::vector<std::vector<std::size_t>> filters = {{}, {0}, {1, 3}, {2}, {3, 0}};
    const std::vector<std::pair<std::int64_t, std::int64_t>> windows = {
        {t0, t1},
        {t0 + 5000, t0 + 9000},
        {t0 + 5000, t0 + 5000},
        {t1 - 3000, t1 + 100000},
        {t1 + 1, t1 + 5},
        {t0 + 100, t0 + 50},  // empty: begin > end
    };
    for (const auto& f : filters) {
      for (const auto& [b, e] : windows) {
        const auto want = Filter(expected, f, b, e);
        EXPECT_EQ(ReadAll(*src, f, b, e), want) << b - t0 << " " << e - t0;
        EXPECT_EQ(src->Count(f, b, e), want.size()) << b - t0 << " " << e - t0;
      }
    }
    // Stopping early.
    std::size_t seen = 0;
    src->Read({}, t0, t1, [&](const StoredMessage&) { return ++seen < 17; });
    EXPECT_EQ(seen, 17u);
    EXPECT_THROW(src->Read({9}, t0, t1, [](const StoredMessage&) { return true; }), Error);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Compressions,
    McapRoundTrip,
    ::testing::Combine(::testing::Values("", "zstd", "lz4", "none"),
                       ::testing::Values(std::size_t{4} << 20, std::size_t{300}, std::size_t{0})),
    [](const auto& p) {
      const std::string c = std::get<0>(p.param).empty() ? "default" : std::get<0>(p.param);
      return c + "_" + std::to_string(std::get<1>(p.param));
    });

TEST(McapWriter, ManyChunksAndEmptyFile) {
  TempDir dir;
  SinkOptions o;
  o.chunk_bytes = 64;
  const auto msgs = TestMessages(2000, false);
  WriteMcap(dir.File("a.mcap"), msgs, o);
  const auto src = OpenMcap(dir.File("a.mcap"));
  EXPECT_EQ(ReadAll(*src), Sorted(msgs));

  auto sink = CreateMcap(dir.File("empty.mcap"));
  sink->Finish();
  const auto empty = OpenMcap(dir.File("empty.mcap"));
  EXPECT_TRUE(empty->topics().empty());
  EXPECT_TRUE(ReadAll(*empty).empty());
  EXPECT_TRUE(empty->warnings().empty());
}

TEST(McapWriter, RefusesExistingPathsAndBadOptionsAndCleansUp) {
  TempDir dir;
  const std::string path = dir.File("x.mcap");
  std::ofstream(path) << "x";
  try {
    CreateMcap(path);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
  }
  SinkOptions o;
  o.compression = "bz2";
  try {
    CreateMcap(dir.File("y.mcap"), o);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidConfig);
    EXPECT_NE(std::string(e.what()).find("zstd, lz4, none"), std::string::npos);
  }
  {
    auto sink = CreateMcap(dir.File("z.mcap"));
    const std::size_t t = sink->AddTopic(TestTopics()[0]);
    const std::uint8_t b[3] = {1, 2, 3};
    sink->Write(t, 5, 5, b, 3);
    EXPECT_THROW(sink->Write(t, -1, 5, b, 3), Error);
    EXPECT_THROW(sink->Write(7, 1, 5, b, 3), Error);
    // destroyed without Finish
  }
  std::vector<std::string> left;
  for (const auto& e : fs::directory_iterator(dir.path())) left.push_back(e.path().filename());
  EXPECT_EQ(left, std::vector<std::string>{"x.mcap"});
}

// ---------------------------------------------------------------------------------------------
// Damage.
// ---------------------------------------------------------------------------------------------

/// Cuts the file at every byte: the reader throws limo::Error or gives a prefix of the
/// messages (warning that it recovered).
void CheckCuts(const std::vector<std::uint8_t>& bytes,
               const std::vector<Msg>& expected,
               std::size_t stride) {
  std::size_t recovered = 0, failed = 0;
  for (std::size_t n = 0; n < bytes.size(); n += stride) {
    std::vector<std::uint8_t> cut(bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(n));
    try {
      const auto src = OpenMcapBytes("cut", cut);
      const auto got = ReadAll(*src);
      ASSERT_LE(got.size(), expected.size()) << n;
      for (std::size_t i = 0; i < got.size(); ++i) ASSERT_EQ(got[i], expected[i]) << n << " " << i;
      EXPECT_FALSE(src->warnings().empty()) << n;
      EXPECT_GE(src->Count({},
                           std::numeric_limits<std::int64_t>::min(),
                           std::numeric_limits<std::int64_t>::max()),
                got.size());
      ++recovered;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kParse) << e.what();
      ++failed;
    }
  }
  EXPECT_GT(recovered, 0u);
  EXPECT_GT(failed, 0u);
}

TEST(McapDamage, CutAtEveryByte) {
  TempDir dir;
  const auto msgs = TestMessages(30, true);
  for (const std::string c : {"zstd", "lz4", "none"}) {
    for (const std::size_t chunk : {std::size_t{200}, std::size_t{0}}) {
      SinkOptions o;
      o.compression = c;
      o.chunk_bytes = chunk;
      const std::string path = dir.File(c + std::to_string(chunk) + ".mcap");
      WriteMcap(path, msgs, o);
      SCOPED_TRACE(path);
      CheckCuts(ReadFile(path), Sorted(msgs), 1);
    }
  }
}

TEST(McapDamage, TruncatedInsideAChunkSaysSo) {
  TempDir dir;
  SinkOptions o;
  o.chunk_bytes = 500;
  const auto msgs = TestMessages(100, true);
  WriteMcap(dir.File("a.mcap"), msgs, o);
  auto bytes = ReadFile(dir.File("a.mcap"));
  bytes.resize(bytes.size() / 2);
  const auto src = OpenMcapBytes("half", bytes);
  const auto got = ReadAll(*src);
  EXPECT_GT(got.size(), 10u);
  EXPECT_LT(got.size(), msgs.size());
  bool said = false;
  for (const auto& w : src->warnings()) said |= w.find("complete chunks") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(McapDamage, CorruptChunkByteIsACrcError) {
  TempDir dir;
  SinkOptions o;
  o.compression = "none";
  const auto msgs = TestMessages(50, false);
  WriteMcap(dir.File("a.mcap"), msgs, o);
  auto bytes = ReadFile(dir.File("a.mcap"));
  // The last message's last data byte, inside the (uncompressed) chunk.
  const auto& last = msgs.back().data;
  const auto at = std::search(bytes.begin(), bytes.end(), last.begin(), last.end());
  ASSERT_NE(at, bytes.end());
  *(at + static_cast<std::ptrdiff_t>(last.size()) - 1) ^= 0x40;
  const auto src = OpenMcapBytes("corrupt", bytes);  // opening reads no chunk
  try {
    ReadAll(*src);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kParse);
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  // zstd: a flipped byte gives a decompression or CRC error, never garbage.
  o.compression = "zstd";
  WriteMcap(dir.File("b.mcap"), msgs, o);
  const auto good = ReadFile(dir.File("b.mcap"));
  for (std::size_t i = 60; i < 300; i += 7) {
    auto b = good;
    b[i] ^= 0x10;
    try {
      const auto s = OpenMcapBytes("z", b);
      EXPECT_EQ(ReadAll(*s), Sorted(msgs)) << i;  // a byte the reader does not need
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kParse);
    }
  }
}

TEST(McapDamage, CorruptSummaryFallsBackToScanningAndDataCrcIsChecked) {
  TempDir dir;
  SinkOptions o;
  o.chunk_bytes = 300;
  const auto msgs = TestMessages(80, false);
  WriteMcap(dir.File("a.mcap"), msgs, o);
  auto bytes = ReadFile(dir.File("a.mcap"));
  // The summary's last Channel record holds "/motor2": flip a byte of it.
  const std::string motor2 = "/motor2";
  auto at = std::find_end(bytes.begin(), bytes.end(), motor2.begin(), motor2.end());
  ASSERT_NE(at, bytes.end());
  *(at + 6) = '9';
  const auto src = OpenMcapBytes("summary", bytes);
  ASSERT_FALSE(src->warnings().empty());
  EXPECT_NE(src->warnings().front().find("summary"), std::string::npos);
  EXPECT_EQ(ReadAll(*src), Sorted(msgs));
  EXPECT_EQ(src->topics()[3].name, "/motor2");  // from the chunk's copy

  // Unchunked: the scan checks the data section CRC.
  o.chunk_bytes = 0;
  WriteMcap(dir.File("b.mcap"), msgs, o);
  bytes = ReadFile(dir.File("b.mcap"));
  const auto& last = msgs.back().data;
  at = std::search(bytes.begin(), bytes.end(), last.begin(), last.end());
  ASSERT_NE(at, bytes.end());
  *at ^= 1;
  try {
    OpenMcapBytes("data", bytes);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
}

TEST(McapDamage, AChunkIndexStartingLaterThanItsChunkIsAnError) {
  TempDir dir;
  const auto msgs = TestMessages(40, false);
  WriteMcap(dir.File("a.mcap"), msgs, {});
  auto bytes = ReadFile(dir.File("a.mcap"));
  auto u64 = [&](std::size_t at) {
    std::uint64_t v = 0;
    std::memcpy(&v, bytes.data() + at, 8);
    return v;
  };
  const std::size_t footer = bytes.size() - 8 - 29;
  std::memset(bytes.data() + footer + 9 + 16, 0, 4);  // summary_crc 0: not checked
  // The Summary Offset of the Chunk Index group gives its start.
  std::size_t chunk_index = 0;
  for (std::size_t at = static_cast<std::size_t>(u64(footer + 17)); at < footer; at += 9 + 17) {
    if (bytes[at + 9] == 0x08) chunk_index = static_cast<std::size_t>(u64(at + 10));
  }
  ASSERT_NE(chunk_index, 0u);
  const std::uint64_t start = u64(chunk_index + 9) + 1;  // one ns after the first message
  std::memcpy(bytes.data() + chunk_index + 9, &start, 8);
  const auto src = OpenMcapBytes("index", bytes);
  try {
    ReadAll(*src);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kParse);
    EXPECT_NE(std::string(e.what()).find("index is corrupt"), std::string::npos) << e.what();
  }
}

TEST(McapDamage, WrongMagicGarbageAndEmpty) {
  TempDir dir;
  WriteMcap(dir.File("a.mcap"), TestMessages(10, false), {});
  auto bytes = ReadFile(dir.File("a.mcap"));
  EXPECT_TRUE(HasMcapMagic(bytes.data(), bytes.size()));
  bytes[3] = 'X';
  EXPECT_FALSE(HasMcapMagic(bytes.data(), bytes.size()));
  EXPECT_THROW(OpenMcapBytes("magic", bytes), Error);
  EXPECT_THROW(OpenMcapBytes("empty", {}), Error);
  std::vector<std::uint8_t> garbage(5000);
  std::uint32_t x = 7;
  for (auto& b : garbage) b = static_cast<std::uint8_t>((x = x * 1664525u + 1013904223u) >> 24);
  EXPECT_THROW(OpenMcapBytes("garbage", garbage), Error);
  EXPECT_THROW(OpenMcap(dir.File("missing.mcap")), Error);
  try {
    OpenMcap(dir.File("missing.mcap"));
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
  }
}

// ---------------------------------------------------------------------------------------------
// Hand-made records.
// ---------------------------------------------------------------------------------------------

class Builder {
 public:
  static constexpr std::ptrdiff_t kHeaderEnd = 8 + 9 + 8 + 8;  // magic, Header("ros2", "test")
  Builder() {
    const std::uint8_t magic[8] = {0x89, 'M', 'C', 'A', 'P', '0', '\r', '\n'};
    b_.assign(magic, magic + 8);
    std::vector<std::uint8_t> h;
    Str(&h, "ros2");
    Str(&h, "test");
    Record(0x01, h);
  }
  static void U16(std::vector<std::uint8_t>* v, std::uint16_t x) { Raw(v, &x, 2); }
  static void U32(std::vector<std::uint8_t>* v, std::uint32_t x) { Raw(v, &x, 4); }
  static void U64(std::vector<std::uint8_t>* v, std::uint64_t x) { Raw(v, &x, 8); }
  static void Raw(std::vector<std::uint8_t>* v, const void* p, std::size_t n) {
    const auto* s = static_cast<const std::uint8_t*>(p);
    v->insert(v->end(), s, s + n);
  }
  static void Str(std::vector<std::uint8_t>* v, const std::string& s) {
    U32(v, static_cast<std::uint32_t>(s.size()));
    Raw(v, s.data(), s.size());
  }
  void Record(std::uint8_t op, const std::vector<std::uint8_t>& body) {
    b_.push_back(op);
    U64(&b_, body.size());
    Raw(&b_, body.data(), body.size());
  }
  void Schema(std::uint16_t id, const std::string& name) {
    std::vector<std::uint8_t> s;
    U16(&s, id);
    Str(&s, name);
    Str(&s, "ros2msg");
    Str(&s, "string data");
    Record(0x03, s);
  }
  void Channel(std::uint16_t id,
               std::uint16_t schema,
               const std::string& topic,
               const std::string& encoding) {
    std::vector<std::uint8_t> c;
    U16(&c, id);
    U16(&c, schema);
    Str(&c, topic);
    Str(&c, encoding);
    U32(&c, 0);
    Record(0x04, c);
  }
  void Message(std::uint16_t channel, std::uint64_t t, const std::string& text) {
    std::vector<std::uint8_t> m;
    U16(&m, channel);
    U32(&m, 0);
    U64(&m, t);
    U64(&m, t);
    const auto d = CdrStringBytes(text);
    Raw(&m, d.data(), d.size());
    Record(0x05, m);
  }
  void Chunk(const std::string& compression, const std::vector<std::uint8_t>& records) {
    std::vector<std::uint8_t> c;
    U64(&c, 0);
    U64(&c, 0);
    U64(&c, records.size());
    U32(&c, 0);
    Str(&c, compression);
    U64(&c, records.size());
    Raw(&c, records.data(), records.size());
    Record(0x06, c);
  }
  std::vector<std::uint8_t>& bytes() { return b_; }

 private:
  std::vector<std::uint8_t> b_;
};

TEST(McapRecords, UnknownOpcodesForeignEncodingsAndSchemaZero) {
  Builder b;
  b.Schema(1, "std_msgs/msg/String");
  b.Channel(1, 1, "/a", "cdr");
  b.Channel(2, 0, "/json", "json");
  b.Channel(3, 0, "/noschema", "cdr");
  b.Record(0x80, {1, 2, 3});  // a private record
  b.Record(0x42, {});         // a future one
  b.Message(1, 10, "one");
  b.Message(2, 11, "{}");
  b.Message(3, 12, "three");
  b.Message(1, 9, "zero");
  const auto src = OpenMcapBytes("hand", b.bytes());
  ASSERT_EQ(src->topics().size(), 2u);
  EXPECT_EQ(src->topics()[0].name, "/a");
  EXPECT_EQ(src->topics()[1].name, "/noschema");
  EXPECT_TRUE(src->topics()[1].type.empty());
  bool json = false;
  for (const auto& w : src->warnings()) json |= w.find("json") != std::string::npos;
  EXPECT_TRUE(json);
  const auto got = ReadAll(*src);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(CdrString(got[0].data), "zero");
  EXPECT_EQ(CdrString(got[1].data), "one");
  EXPECT_EQ(CdrString(got[2].data), "three");
  ExpectCountsMatch(*src);
}

TEST(McapRecords, UndeclaredChannelAndUnsupportedCompression) {
  {
    Builder b;
    b.Message(5, 10, "x");
    try {
      OpenMcapBytes("undeclared", b.bytes());
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kParse);
      EXPECT_NE(std::string(e.what()).find("never declares"), std::string::npos) << e.what();
    }
  }
  {
    Builder b;
    Builder inner;
    inner.Schema(1, "std_msgs/msg/String");
    inner.Channel(1, 1, "/a", "cdr");
    inner.Message(1, 10, "x");
    std::vector<std::uint8_t> records(inner.bytes().begin() + Builder::kHeaderEnd,
                                      inner.bytes().end());
    Builder ok = b;
    ok.Chunk("", records);
    EXPECT_EQ(ReadAll(*OpenMcapBytes("chunk", ok.bytes())).size(), 1u);
    b.Chunk("bz2", records);
    try {
      OpenMcapBytes("bz2", b.bytes());
      FAIL();
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kParse);
      EXPECT_NE(std::string(e.what()).find("\"bz2\""), std::string::npos) << e.what();
    }
  }
}

// Writes the fuzzer's seeds (fuzz/corpus/mcap) when LIMO_WRITE_MCAP_SEEDS names a directory.
TEST(McapSeeds, Write) {
  const char* dir = std::getenv("LIMO_WRITE_MCAP_SEEDS");
  if (dir == nullptr) GTEST_SKIP() << "LIMO_WRITE_MCAP_SEEDS not set";
  const auto msgs = TestMessages(12, false);
  for (const std::string c : {"zstd", "lz4", "none"}) {
    for (const std::size_t chunk : {std::size_t{150}, std::size_t{0}}) {
      if (chunk == 0 && c != "none") continue;
      SinkOptions o;
      o.compression = c;
      o.chunk_bytes = chunk;
      const std::string path = std::string(dir) + "/" + (chunk == 0 ? "unchunked" : c) + ".mcap";
      fs::remove(path);
      WriteMcap(path, msgs, o);
    }
  }
}

}  // namespace
}  // namespace limo::bag
