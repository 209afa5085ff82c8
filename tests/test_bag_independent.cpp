// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// ROS 2 bags of independent writers, and limo's ROS 2 bags read by independent readers.
//
// One simulated recording (`limo simulate`, turned here into exact integer-nanosecond frames and
// motor samples, one no-return point per frame) is written by the MCAP reference implementation
// and the ROS 2 CDR serializer of the npm registry (tests/npm/write_bags.js: @mcap/core,
// @foxglove/rosmsg2-serialization) as livox_ros_driver2/msg/CustomMsg + std_msgs/msg/String and
// sensor_msgs/msg/PointCloud2 (Livox layout) + sensor_msgs/msg/JointState MCAP files: zstd, lz4
// and uncompressed chunks, no chunks, no summary or indexes, cut in the middle; and by python3's
// sqlite3 (tests/npm/write_db3.py) as .db3 files of the Humble and the Jazzy schema. limo reads
// every file back exactly (points, times, encoder samples), and `limo calibrate --bag` on them
// gives the calibration of the same data as plain files.
//
// The other way: MCAP files limo writes (`limo simulate --bag`, `limo assemble --out-bag` with each
// compression) are read by @mcap/core's readers (CRCs validated) and decoded by
// @foxglove/rosmsg2-serialization (tests/npm/read_bag.js), and .db3 files by python3's sqlite3
// (tests/npm/read_db3.py): the same topics, counts, times, points and motor values as limo reads.
//
// Needs node and the packages scripts/test.sh installs (tests/npm/npm_run.hpp: the tests skip
// without them, or fail with LIMO_REQUIRE_NPM=1).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "limo/bag/bag.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/storage.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/io/rig_yaml.hpp"
#include "npm/npm_run.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;
using test::CliResult;

constexpr double kPi = 3.14159265358979323846;
constexpr std::int64_t kFrameNs = 20000000;   // 20 ms LiDAR messages
constexpr std::int64_t kReceiveNs = 1000000;  // received 1 ms after their last point
constexpr const char* kLidarTopic = "/livox/lidar";
constexpr const char* kMotorTopic = "/motor";

std::string Format(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), format, v);
  return buf;
}

/// A fresh temporary directory, removed by the destructor.
class TempDir {
 public:
  explicit TempDir(const std::string& name)
      : path_(fs::temp_directory_path() /
              ("limo_bag_independent_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path_);
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  std::string P(const std::string& name) const { return (path_ / name).string(); }
  std::string str() const { return path_.string(); }

 private:
  fs::path path_;
};

CliResult Limo(const std::string& args, const std::string& scratch) {
  return test::RunShell(std::string(LIMO_CLI) + " " + args, scratch);
}

// ---------------------------------------------------------------------------------------------
// The recording the independent writers write: exact, in integer nanoseconds.

struct RecPoint {
  float x = 0, y = 0, z = 0;
  int intensity = 0;
  int line = 0;
  std::int64_t t_ns = 0;
  bool zero() const { return x == 0.0f && y == 0.0f && z == 0.0f; }
};

struct RecFrame {
  std::int64_t receive_ns = 0, stamp_ns = 0;
  std::size_t first = 0, count = 0;
};

struct RecMotor {
  std::int64_t receive_ns = 0, stamp_ns = 0;
  double rad = 0.0;
  std::string deg_text;  ///< the String message's number, verbatim
  double deg = 0.0;      ///< its value
};

struct Recording {
  std::vector<RecFrame> frames;
  std::vector<RecPoint> points;  ///< frame by frame, each with one (0, 0, 0) point
  std::vector<RecMotor> motor;
};

/// The simulator's scan in 20 ms frames (one no-return point added after a frame's third point),
/// its encoder samples (radians) as motor messages received when stamped.
Recording MakeRecording(const Scan& scan, const EncoderSamples& encoder, const Rig& rig) {
  Recording rec;
  std::size_t i = 0;
  while (i < scan.size()) {
    RecFrame f;
    f.first = rec.points.size();
    const std::int64_t t0 = bag::SecondsToNs(scan.times[i]);
    f.stamp_ns = t0;
    std::int64_t last = t0;
    for (std::size_t k = 0; i < scan.size(); ++i, ++k) {
      const std::int64_t t = bag::SecondsToNs(scan.times[i]);
      if (t - t0 >= kFrameNs) break;
      RecPoint p;
      p.x = static_cast<float>(scan.points[i].x());
      p.y = static_cast<float>(scan.points[i].y());
      p.z = static_cast<float>(scan.points[i].z());
      const float in = scan.intensity.empty() ? 0.0f : scan.intensity[i];
      p.intensity = static_cast<int>(std::lround(std::clamp(in, 0.0f, 255.0f)));
      p.line = static_cast<int>(k % 4);
      p.t_ns = t;
      last = std::max(last, t);
      rec.points.push_back(p);
      if (k == 2) {  // a no-return
        RecPoint zero = p;
        zero.x = zero.y = zero.z = 0.0f;
        rec.points.push_back(zero);
      }
    }
    f.count = rec.points.size() - f.first;
    f.receive_ns = last + kReceiveNs;
    rec.frames.push_back(f);
  }
  for (std::size_t k = 0; k < encoder.size(); ++k) {
    RecMotor m;
    m.stamp_ns = m.receive_ns = bag::SecondsToNs(encoder.times[k]);
    m.rad = rig.motor.ToRadians(encoder.angles[k]);
    m.deg_text = Format("%.17g", m.rad * 180.0 / kPi);
    m.deg = std::strtod(m.deg_text.c_str(), nullptr);
    rec.motor.push_back(m);
  }
  return rec;
}

/// The files write_bags.js reads (see its header), and limo's ros2msg schema texts.
void WriteRecording(const Recording& rec, const std::string& dir) {
  std::ofstream frames(dir + "/frames.csv");
  frames << "receive_ns,stamp_ns,first,count\n";
  for (const RecFrame& f : rec.frames)
    frames << f.receive_ns << ',' << f.stamp_ns << ',' << f.first << ',' << f.count << '\n';
  std::ofstream points(dir + "/points.csv");
  points << "x,y,z,intensity,line,t_ns\n";
  for (const RecPoint& p : rec.points) {
    points << Format("%.9g", p.x) << ',' << Format("%.9g", p.y) << ',' << Format("%.9g", p.z) << ','
           << p.intensity << ',' << p.line << ',' << p.t_ns << '\n';
  }
  std::ofstream motor(dir + "/motor.csv");
  motor << "receive_ns,stamp_ns,rad,deg_text\n";
  for (const RecMotor& m : rec.motor) {
    motor << m.receive_ns << ',' << m.stamp_ns << ',' << Format("%.17g", m.rad) << ',' << m.deg_text
          << '\n';
  }
  const std::pair<const char*, const bag::MessageTypeInfo*> schemas[] = {
      {"custom_msg", &bag::kLivoxCustomMsgType},
      {"point_cloud2", &bag::kPointCloud2Type},
      {"joint_state", &bag::kJointStateType},
      {"string", &bag::kStringType}};
  for (const auto& [name, info] : schemas)
    std::ofstream(dir + "/schema_" + name + ".msg", std::ios::binary) << info->ros2_definition;
}

/// The number of messages per topic of a manifest.json entry (write_bags.js), by a plain scan.
std::map<std::string, std::string> ManifestEntry(const std::string& manifest,
                                                 const std::string& key) {
  std::map<std::string, std::string> out;
  const std::size_t at = manifest.find("\"" + key + "\": {");
  if (at == std::string::npos) return out;
  const std::size_t end = manifest.find('}', at);
  std::string body = manifest.substr(at + key.size() + 5, end - at - key.size() - 5);
  std::istringstream in(body);
  std::string item;
  while (std::getline(in, item, ',')) {
    const std::size_t q1 = item.find('"'), q2 = item.find('"', q1 + 1);
    const std::size_t colon = item.find(':', q2);
    if (q1 == std::string::npos || q2 == std::string::npos || colon == std::string::npos) continue;
    std::string value = item.substr(colon + 1);
    value.erase(
        std::remove_if(
            value.begin(), value.end(), [](char c) { return c == ' ' || c == '\n' || c == '"'; }),
        value.end());
    out[item.substr(q1 + 1, q2 - q1 - 1)] = value;
  }
  return out;
}

/// The simulated recording and every file the independent writers made of it, once per process.
struct Written {
  std::unique_ptr<TempDir> dir;
  Scan scan;  ///< the simulator's plain files
  EncoderSamples encoder;
  Recording rec;
  std::string manifest;    ///< write_bags.js's manifest.json
  std::string sim_rig;     ///< the simulator's initial rig (radians)
  std::string rig_string;  ///< rigs for the two kinds: topics and units
  std::string rig_joint;
  std::string error;  ///< why the files could not be made
};

const Written& WrittenBags(int points) {
  static std::map<int, std::unique_ptr<Written>> made;
  std::unique_ptr<Written>& w = made[points];
  if (w) return *w;
  w = [points] {
    auto out = std::make_unique<Written>();
    out->dir = std::make_unique<TempDir>("written" + std::to_string(points));
    const TempDir& d = *out->dir;
    CliResult r =
        Limo("simulate -q --points " + std::to_string(points) + " --out " + d.P("sim"), d.str());
    if (r.code != 0) {
      out->error = "limo simulate: " + r.err;
      return out;
    }
    out->scan = ReadPointCloud(d.P("sim/scan.pcd"));
    out->encoder = ReadEncoderCsv(d.P("sim/encoder.csv"));
    out->sim_rig = d.P("sim/initial.yaml");
    Rig rig = ReadRig(out->sim_rig);
    out->rec = MakeRecording(out->scan, out->encoder, rig);
    fs::create_directories(d.P("rec"));
    WriteRecording(out->rec, d.P("rec"));
    rig.lidar = LidarStream{};
    rig.lidar.topic = kLidarTopic;
    rig.motor_stream = MotorStream{};
    rig.motor_stream.topic = kMotorTopic;
    rig.motor.units = AngleUnits::kDeg;
    out->rig_string = d.P("rig_string.yaml");
    WriteRig(out->rig_string, rig);
    rig.motor.units = AngleUnits::kRad;
    out->rig_joint = d.P("rig_joint.yaml");
    WriteRig(out->rig_joint, rig);
    r = test::RunNode("write_bags.js", d.P("rec") + " " + d.P("bags"), d.str());
    if (r.code != 0) {
      out->error = "node write_bags.js: " + r.out + r.err;
      return out;
    }
    r = test::RunPython("write_db3.py", d.P("rec") + " " + d.P("bags"), d.str());
    if (r.code != 0) {
      out->error = "python3 write_db3.py: " + r.out + r.err;
      return out;
    }
    out->manifest = test::Slurp(d.P("bags/manifest.json"));
    return out;
  }();
  return *w;
}

// Reading: a small recording (20k points: 5 LiDAR messages); calibrating: one the calibration can
// use (120k points: 0.6 s, 86 degrees of motor travel).
constexpr int kReadPoints = 20000;
constexpr int kCalibratePoints = 120000;

class IndependentBags : public ::testing::Test {
 protected:
  void SetUp() override { LIMO_NEED_NPM(); }
};

#define LIMO_WRITTEN_BAGS(w, points)      \
  const Written& w = WrittenBags(points); \
  ASSERT_TRUE(w.error.empty()) << w.error

InputConfig AllPoints() {
  InputConfig in;
  in.max_points = 0;
  return in;
}

double Seconds(std::int64_t ns) { return bag::NsToSeconds(ns); }

/// One written file: what it is, what ReadBag must give.
struct BagCase {
  const char* file;
  bool custom;  ///< CustomMsg + String, else PointCloud2 + JointState
  bag::StorageFormat format;
  bool summary;  ///< an MCAP file with its summary (no "no summary" warning)
};

const BagCase kCases[] = {
    {"custom_string_zstd.mcap", true, bag::StorageFormat::kMcap, true},
    {"custom_string_lz4.mcap", true, bag::StorageFormat::kMcap, true},
    {"custom_string_none.mcap", true, bag::StorageFormat::kMcap, true},
    {"custom_string_unchunked.mcap", true, bag::StorageFormat::kMcap, true},
    {"custom_string_nosummary.mcap", true, bag::StorageFormat::kMcap, false},
    {"cloud_joint_zstd.mcap", false, bag::StorageFormat::kMcap, true},
    {"cloud_joint_lz4.mcap", false, bag::StorageFormat::kMcap, true},
    {"cloud_joint_none.mcap", false, bag::StorageFormat::kMcap, true},
    {"cloud_joint_unchunked.mcap", false, bag::StorageFormat::kMcap, true},
    {"cloud_joint_nosummary.mcap", false, bag::StorageFormat::kMcap, false},
    {"custom_string.db3", true, bag::StorageFormat::kSqlite3, true},
    {"cloud_joint.db3", false, bag::StorageFormat::kSqlite3, true},
};

/// The frames [0, frames) read from `path` frame by frame: receive times, stamps, rings, points.
void ExpectFrames(const std::string& path, const Rig& rig, const Recording& rec, std::size_t n) {
  const BagReader reader(path);
  const BagStreams streams = reader.Resolve(rig.lidar, rig.motor_stream);
  std::size_t index = 0;
  reader.ForEachLidarFrame(streams, rig.lidar, -HUGE_VAL, HUGE_VAL, [&](LidarFrame& f) {
    if (index >= rec.frames.size()) {
      ADD_FAILURE() << "more frames than written";
      return false;
    }
    const RecFrame& rf = rec.frames[index++];
    EXPECT_NEAR(f.receive_s, Seconds(rf.receive_ns), 1e-9);
    EXPECT_NEAR(f.stamp_s, Seconds(rf.stamp_ns), 1e-9);
    EXPECT_EQ(f.dropped_zero, 1u);
    std::vector<std::uint16_t> rings;
    std::size_t k = 0;
    for (std::size_t i = rf.first; i < rf.first + rf.count; ++i) {
      const RecPoint& p = rec.points[i];
      if (p.zero()) continue;
      rings.push_back(static_cast<std::uint16_t>(p.line));
      if (k < f.scan.size()) {
        EXPECT_EQ(f.scan.points[k].x(), p.x) << i;
        EXPECT_EQ(f.scan.points[k].y(), p.y) << i;
        EXPECT_EQ(f.scan.points[k].z(), p.z) << i;
      }
      ++k;
    }
    EXPECT_EQ(f.scan.size(), k);
    EXPECT_EQ(f.ring, rings);
    return true;
  });
  EXPECT_EQ(index, n);
}

// Every file of the independent writers: exactly the points, times and encoder samples written.
TEST_F(IndependentBags, ReadBackExactly) {
  LIMO_WRITTEN_BAGS(w, kReadPoints);
  const Recording& rec = w.rec;
  for (const BagCase& c : kCases) {
    SCOPED_TRACE(c.file);
    const std::string path = w.dir->P(std::string("bags/") + c.file);
    const Rig rig = ReadRig(c.custom ? w.rig_string : w.rig_joint);
    const BagData data = ReadBag(path, rig, AllPoints());
    const BagReadInfo& info = data.info;
    // points: the written ones but the no-returns, float32 exactly; times: CustomMsg's integer
    // nanoseconds exactly as NsToSeconds gives them, the PointCloud2's float64 nanoseconds (256
    // ns steps at these dates) to one step of a double of UNIX seconds (2.4e-7 s)
    const double time_tol = c.custom ? 0.0 : 2.5e-7;
    std::size_t k = 0;
    bool same = data.scan.size() == rec.points.size() - rec.frames.size() &&
                data.scan.intensity.size() == data.scan.size();
    EXPECT_TRUE(same) << data.scan.size() << " points, " << data.scan.intensity.size()
                      << " intensities";
    for (std::size_t i = 0; same && i < rec.points.size(); ++i) {
      const RecPoint& p = rec.points[i];
      if (p.zero()) continue;
      same = data.scan.points[k].x() == p.x && data.scan.points[k].y() == p.y &&
             data.scan.points[k].z() == p.z &&
             data.scan.intensity.at(k) == static_cast<float>(p.intensity) &&
             std::abs(data.scan.times[k] - Seconds(p.t_ns)) <= time_tol;
      EXPECT_TRUE(same) << "point " << k << ": " << data.scan.points[k].transpose() << " at "
                        << Format("%.9f", data.scan.times[k]) << ", written " << p.x << " " << p.y
                        << " " << p.z << " at " << p.t_ns << " ns";
      ++k;
    }
    EXPECT_EQ(info.points, data.scan.size());
    EXPECT_EQ(info.lidar_messages, rec.frames.size());
    EXPECT_EQ(info.dropped_zero, rec.frames.size());
    EXPECT_EQ(info.dropped_nonfinite, 0u);
    EXPECT_NEAR(info.window_begin_s, Seconds(rec.frames.front().receive_ns), 1e-9);
    EXPECT_NEAR(info.window_end_s, Seconds(rec.frames.back().receive_ns), 1e-9);
    // streams and how the times were read
    EXPECT_EQ(info.streams.lidar_topic, kLidarTopic);
    EXPECT_EQ(info.streams.motor_topic, kMotorTopic);
    EXPECT_EQ(info.streams.lidar_type,
              c.custom ? LidarMessageType::kLivoxCustom : LidarMessageType::kPointCloud2);
    EXPECT_EQ(info.streams.motor_type,
              c.custom ? MotorMessageType::kString : MotorMessageType::kJointState);
    EXPECT_EQ(info.streams.lidar_datatype,
              c.custom ? "livox_ros_driver2/msg/CustomMsg" : "sensor_msgs/msg/PointCloud2");
    EXPECT_EQ(info.streams.motor_datatype,
              c.custom ? "std_msgs/msg/String" : "sensor_msgs/msg/JointState");
    EXPECT_EQ(info.streams.motor_stamp, c.custom ? StampSource::kReceive : StampSource::kHeader);
    EXPECT_EQ(info.time.field, c.custom ? "offset_time" : "timestamp");
    EXPECT_EQ(info.time.datatype, c.custom ? "uint32" : "float64");
    EXPECT_EQ(info.time.unit, "ns");
    EXPECT_EQ(info.time.reference, c.custom ? "relative to header.stamp" : "absolute");
    // encoder: every sample, the String's degrees / the JointState's radians exactly
    ASSERT_EQ(data.encoder.size(), rec.motor.size());
    EXPECT_EQ(info.motor_messages, rec.motor.size());
    EXPECT_EQ(info.motor_duplicates, 0u);
    EXPECT_EQ(info.motor_reordered, 0u);
    for (std::size_t i = 0; i < rec.motor.size(); ++i) {
      const RecMotor& m = rec.motor[i];
      ASSERT_NEAR(data.encoder.times[i], Seconds(c.custom ? m.receive_ns : m.stamp_ns), 1e-9) << i;
      ASSERT_EQ(data.encoder.angles[i], c.custom ? m.deg : m.rad) << i;
    }
    // the summary
    const BagReader reader(path);
    const BagSummary& sum = reader.summary();
    EXPECT_EQ(sum.format, c.format);
    ASSERT_EQ(sum.topics.size(), 2u);
    EXPECT_EQ(sum.topics[0].name, kLidarTopic);
    EXPECT_EQ(sum.topics[0].encoding, bag::MessageEncoding::kCdr);
    EXPECT_EQ(sum.topics[0].messages, rec.frames.size());
    EXPECT_EQ(sum.topics[1].name, kMotorTopic);
    EXPECT_EQ(sum.topics[1].messages, rec.motor.size());
    EXPECT_EQ(sum.messages, rec.frames.size() + rec.motor.size());
    EXPECT_NEAR(sum.start_s,
                Seconds(std::min(rec.motor.front().receive_ns, rec.frames.front().receive_ns)),
                1e-9);
    EXPECT_NEAR(sum.end_s,
                Seconds(std::max(rec.motor.back().receive_ns, rec.frames.back().receive_ns)),
                1e-9);
    EXPECT_EQ(sum.warnings.empty(), c.summary) << (sum.warnings.empty() ? "" : sum.warnings[0]);
    ExpectFrames(path, rig, rec, rec.frames.size());
  }
}

// A recording cut in the middle (no summary, the last chunk incomplete): what the reference
// stream reader recovers before the cut, frame by frame, and a warning.
TEST_F(IndependentBags, TruncatedRecordingReadsWhatIsComplete) {
  LIMO_WRITTEN_BAGS(w, kReadPoints);
  for (const char* kind : {"custom_string", "cloud_joint"}) {
    SCOPED_TRACE(kind);
    const std::string file = std::string(kind) + "_truncated.mcap";
    const std::string path = w.dir->P("bags/" + file);
    const auto counts = ManifestEntry(w.manifest, file);
    ASSERT_EQ(counts.count(kLidarTopic), 1u) << w.manifest;
    ASSERT_EQ(counts.count(kMotorTopic), 1u) << w.manifest;
    const std::size_t lidar = std::stoul(counts.at(kLidarTopic));
    const std::size_t motor = std::stoul(counts.at(kMotorTopic));
    ASSERT_GT(lidar, 1u);
    ASSERT_LT(lidar, w.rec.frames.size());
    const BagReader reader(path);
    const BagSummary& sum = reader.summary();
    EXPECT_FALSE(sum.warnings.empty());
    ASSERT_EQ(sum.topics.size(), 2u);
    EXPECT_EQ(sum.topics[0].messages, lidar);
    EXPECT_EQ(sum.topics[1].messages, motor);
    const Rig rig = ReadRig(std::string(kind) == "custom_string" ? w.rig_string : w.rig_joint);
    ExpectFrames(path, rig, w.rec, lidar);
    // the motor messages: the first `motor` written
    const BagStreams streams = reader.Resolve(rig.lidar, rig.motor_stream);
    const std::vector<MotorMessage> m =
        reader.ReadMotor(streams, rig.motor_stream, -HUGE_VAL, HUGE_VAL);
    ASSERT_EQ(m.size(), motor);
    for (std::size_t i = 0; i < motor; ++i) {
      ASSERT_EQ(m[i].raw,
                std::string(kind) == "custom_string" ? w.rec.motor[i].deg : w.rec.motor[i].rad)
          << i;
    }
  }
}

limo::Extrinsic ResultOf(const std::string& path) { return ReadRig(path).extrinsic; }

void ExpectSameExtrinsic(const Extrinsic& a, const Extrinsic& b, double tol) {
  EXPECT_NEAR(a.roll_rad, b.roll_rad, tol);
  EXPECT_NEAR(a.pitch_rad, b.pitch_rad, tol);
  EXPECT_NEAR(a.yaw_rad, b.yaw_rad, tol);
  EXPECT_NEAR(a.translation.x(), b.translation.x(), tol);
  EXPECT_NEAR(a.translation.y(), b.translation.y(), tol);
  EXPECT_NEAR(a.translation.z(), b.translation.z(), tol);
}

void ExpectIdenticalExtrinsic(const Extrinsic& a, const Extrinsic& b) {
  EXPECT_EQ(a.roll_rad, b.roll_rad);
  EXPECT_EQ(a.pitch_rad, b.pitch_rad);
  EXPECT_EQ(a.yaw_rad, b.yaw_rad);
  EXPECT_EQ(a.translation, b.translation);
}

// `limo calibrate --bag` on the independent writers' files = calibrating the simulator's plain
// files (up to the bags' nanosecond stamps and the String's decimal degrees), and = calibrating
// `limo extract` of the bag, bit for bit; both message pairs, both storages.
TEST_F(IndependentBags, CalibrateLikeThePlainFiles) {
  LIMO_WRITTEN_BAGS(w, kCalibratePoints);
  const std::string scratch = w.dir->str();
  const std::string plain = w.dir->P("plain.yaml");
  CliResult r = Limo("calibrate -q --points " + w.dir->P("sim/scan.pcd") + " --encoder " +
                         w.dir->P("sim/encoder.csv") + " --rig " + w.sim_rig + " -o " + plain,
                     scratch);
  ASSERT_EQ(r.code, 0) << r.err;
  // (ReadBackExactly has shown every file gives the same data: one of each storage and each
  // message pair here.)
  for (const BagCase& c : {kCases[0], kCases[3], kCases[6], kCases[9], kCases[10], kCases[11]}) {
    SCOPED_TRACE(c.file);
    const std::string path = w.dir->P(std::string("bags/") + c.file);
    const std::string rig = c.custom ? w.rig_string : w.rig_joint;
    const std::string out = w.dir->P(std::string(c.file) + ".yaml");
    r = Limo("calibrate -q --bag " + path + " --rig " + rig + " -o " + out, scratch);
    ASSERT_EQ(r.code, 0) << r.err;
    ExpectSameExtrinsic(ResultOf(out), ResultOf(plain), 1e-6);
    const std::string ex = w.dir->P(std::string(c.file) + ".ex");
    r = Limo("extract -q " + path + " --rig " + rig + " --out " + ex, scratch);
    ASSERT_EQ(r.code, 0) << r.err;
    r = Limo("calibrate -q --points " + ex + "/points.pcd --encoder " + ex + "/encoder.csv" +
                 " --rig " + ex + "/rig.yaml -o " + ex + ".yaml",
             scratch);
    ASSERT_EQ(r.code, 0) << r.err;
    ExpectIdenticalExtrinsic(ResultOf(out), ResultOf(ex + ".yaml"));
  }
}

// ---------------------------------------------------------------------------------------------
// limo's files, read by the reference readers.

/// One `topic` line of read_bag.js.
struct RefTopic {
  std::string name, type;
  std::size_t messages = 0;
  std::string first_ns, last_ns;
  std::size_t points = 0;
  std::string fnv, motor_sum, first_stamp_ns, last_stamp_ns;
};

std::map<std::string, RefTopic> ParseRefTopics(const std::string& out) {
  std::map<std::string, RefTopic> topics;
  std::istringstream in(out);
  std::string line;
  while (std::getline(in, line)) {
    std::istringstream row(line);
    std::string tag;
    row >> tag;
    if (tag != "topic") continue;
    RefTopic t;
    row >> t.name >> t.type >> t.messages >> t.first_ns >> t.last_ns >> t.points >> t.fnv >>
        t.motor_sum >> t.first_stamp_ns >> t.last_stamp_ns;
    topics[t.name] = t;
  }
  return topics;
}

/// FNV-1a (32 bit) of float32 x, y, z, as read_bag.js computes it.
struct Fnv {
  std::uint32_t h = 0x811c9dc5u;
  void Add(float v) {
    unsigned char b[4];
    std::memcpy(b, &v, 4);
    for (unsigned char c : b) h = (h ^ c) * 0x01000193u;
  }
  std::string Hex() const {
    char buf[16];
    std::snprintf(buf, sizeof(buf), "%08x", h);
    return buf;
  }
};

std::int64_t ParseNs(const std::string& s) { return std::stoll(s); }

/// limo's own reading of `path` against the reference reader's lines: every topic, its type,
/// count and receive times; LiDAR topics' points (a hash of their coordinates) and header stamps;
/// motor topics' values.
void ExpectSameAsReference(const std::string& path, const std::map<std::string, RefTopic>& ref) {
  const BagReader reader(path);
  const BagSummary& sum = reader.summary();
  ASSERT_EQ(ref.size(), sum.topics.size());
  for (const BagTopic& t : sum.topics) {
    SCOPED_TRACE(t.name);
    ASSERT_EQ(ref.count(t.name), 1u);
    const RefTopic& r = ref.at(t.name);
    EXPECT_EQ(r.messages, t.messages);
    EXPECT_NEAR(Seconds(ParseNs(r.first_ns)), t.first_s, 1e-9);
    EXPECT_NEAR(Seconds(ParseNs(r.last_ns)), t.last_s, 1e-9);
    EXPECT_NE(r.type.find(t.datatype.substr(t.datatype.rfind('/') + 1)), std::string::npos)
        << r.type << " vs " << t.datatype;
    if (t.lidar) {
      LidarStream lidar;
      lidar.topic = t.name;
      MotorStream motor;
      for (const BagTopic& m : sum.topics)
        if (m.motor) motor.topic = m.name;
      const BagStreams streams = reader.Resolve(lidar, motor);
      Fnv fnv;
      std::size_t points = 0, frames = 0;
      double first_stamp = 0, last_stamp = 0;
      reader.ForEachLidarFrame(streams, lidar, -HUGE_VAL, HUGE_VAL, [&](LidarFrame& f) {
        for (const Eigen::Vector3d& p : f.scan.points) {
          fnv.Add(static_cast<float>(p.x()));
          fnv.Add(static_cast<float>(p.y()));
          fnv.Add(static_cast<float>(p.z()));
        }
        points += f.scan.size();
        if (frames++ == 0) first_stamp = f.stamp_s;
        last_stamp = f.stamp_s;
        return true;
      });
      EXPECT_EQ(frames, r.messages);
      EXPECT_EQ(points, r.points);
      EXPECT_GT(points, 0u);
      EXPECT_EQ(fnv.Hex(), r.fnv);
      EXPECT_NEAR(first_stamp, Seconds(ParseNs(r.first_stamp_ns)), 1e-9);
      EXPECT_NEAR(last_stamp, Seconds(ParseNs(r.last_stamp_ns)), 1e-9);
    } else if (t.motor) {
      MotorStream motor;
      motor.topic = t.name;
      LidarStream lidar;
      for (const BagTopic& l : sum.topics)
        if (l.lidar) lidar.topic = l.name;
      const BagStreams streams = reader.Resolve(lidar, motor);
      double total = 0.0;
      for (const MotorMessage& m : reader.ReadMotor(streams, motor, -HUGE_VAL, HUGE_VAL))
        total += m.raw;
      ASSERT_NE(r.motor_sum, "-");
      EXPECT_EQ(total, std::strtod(r.motor_sum.c_str(), nullptr)) << r.motor_sum;
    }
  }
}

class LimoBags : public ::testing::Test {
 protected:
  void SetUp() override { LIMO_NEED_NPM(); }
};

// MCAP files limo writes (simulate: a file and a rosbag2 directory; assemble with each
// compression), read by @mcap/core.
TEST_F(LimoBags, McapReadByTheReferenceReader) {
  const TempDir d("limo_mcap");
  CliResult r = Limo("simulate -q --points 20000 --out " + d.P("s") + " --bag " +
                         d.P("s/scan.mcap") + " --bag-lidar livox --bag-motor string",
                     d.str());
  ASSERT_EQ(r.code, 0) << r.err;
  std::vector<std::string> files = {d.P("s/scan.mcap")};
  std::map<std::string, std::string> compressions;  // what assemble was asked for
  for (const char* compression : {"zstd", "lz4", "none"}) {
    const std::string out = d.P(std::string("assembled_") + compression + ".mcap");
    r = Limo("assemble -q --bag " + d.P("s/scan.mcap") + " --rig " + d.P("s/truth.yaml") +
                 " --out-bag " + out + " --compression " + compression,
             d.str());
    ASSERT_EQ(r.code, 0) << r.err;
    files.push_back(out);
    compressions[out] = compression;
  }
  // a rosbag2 directory (metadata.yaml and one MCAP file): limo reads the directory, the
  // reference reader its MCAP file
  r = Limo("simulate -q --points 20000 --out " + d.P("p") + " --bag " + d.P("p/bag") +
               " --bag-lidar pointcloud2 --bag-motor jointstate",
           d.str());
  ASSERT_EQ(r.code, 0) << r.err;
  ASSERT_TRUE(fs::exists(d.P("p/bag/metadata.yaml")));
  std::vector<std::pair<std::string, std::string>> bags;
  for (const std::string& file : files) bags.emplace_back(file, file);
  for (const auto& entry : fs::directory_iterator(d.P("p/bag")))
    if (entry.path().extension() == ".mcap") bags.emplace_back(d.P("p/bag"), entry.path().string());
  ASSERT_EQ(bags.size(), files.size() + 1) << "one MCAP file in the rosbag2 directory";
  for (const auto& [bag, file] : bags) {
    SCOPED_TRACE(file);
    r = test::RunNode("read_bag.js", "mcap " + file, d.str());
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    const auto ref = ParseRefTopics(r.out);
    ASSERT_GE(ref.size(), 2u) << r.out;
    if (compressions.count(file) != 0) {
      EXPECT_NE(r.out.find("chunks, compression " + compressions[file] + "\n"), std::string::npos)
          << r.out;
    }
    ExpectSameAsReference(bag, ref);
  }
}

// sqlite3 files limo writes, read by python3's sqlite3 and their CDR by the reference reader.
TEST_F(LimoBags, Db3ReadByPythonSqlite3) {
  const TempDir d("limo_db3");
  CliResult r = Limo("simulate -q --points 20000 --out " + d.P("s") + " --bag " +
                         d.P("s/scan.db3") + " --bag-lidar pointcloud2 --bag-motor jointstate",
                     d.str());
  ASSERT_EQ(r.code, 0) << r.err;
  r = Limo("assemble -q --bag " + d.P("s/scan.db3") + " --rig " + d.P("s/truth.yaml") +
               " --out-bag " + d.P("assembled.db3"),
           d.str());
  ASSERT_EQ(r.code, 0) << r.err;
  r = Limo("simulate -q --points 20000 --out " + d.P("c") + " --bag " + d.P("c/scan.db3") +
               " --bag-lidar livox --bag-motor string",
           d.str());
  ASSERT_EQ(r.code, 0) << r.err;
  for (const std::string& file : {d.P("s/scan.db3"), d.P("assembled.db3"), d.P("c/scan.db3")}) {
    SCOPED_TRACE(file);
    const std::string prefix = file + ".ref";
    r = test::RunPython("read_db3.py", file + " " + prefix, d.str());
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    const BagReader reader(file);
    const BagSummary& sum = reader.summary();
    // python's rows: name type format count first last
    std::istringstream in(r.out);
    std::string line;
    std::size_t rows = 0;
    while (std::getline(in, line)) {
      std::istringstream row(line);
      std::string tag, name, type, format;
      std::size_t count = 0;
      std::int64_t first = 0, last = 0;
      row >> tag;
      if (tag != "db3") continue;
      row >> name >> type >> format >> count >> first >> last;
      SCOPED_TRACE(name);
      const auto t = std::find_if(
          sum.topics.begin(), sum.topics.end(), [&](const BagTopic& b) { return b.name == name; });
      ASSERT_NE(t, sum.topics.end());
      EXPECT_EQ(format, "cdr");
      EXPECT_EQ(count, t->messages);
      EXPECT_NEAR(Seconds(first), t->first_s, 1e-9);
      EXPECT_NEAR(Seconds(last), t->last_s, 1e-9);
      ++rows;
    }
    EXPECT_EQ(rows, sum.topics.size()) << r.out;
    r = test::RunNode("read_bag.js", "records " + prefix, d.str());
    ASSERT_EQ(r.code, 0) << r.out << r.err;
    ExpectSameAsReference(file, ParseRefTopics(r.out));
  }
}

}  // namespace
}  // namespace limo
