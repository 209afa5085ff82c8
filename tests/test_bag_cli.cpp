// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The bag commands end to end, through the built `limo`: bags written by `limo simulate --bag`
// for every LiDAR x motor message type, and a bag written by Debian's python3-rosbag, read back
// through calibrate, inspect, extract and assemble; and the exit codes of bad bags.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/io/rig_yaml.hpp"

namespace fs = std::filesystem;

namespace {

using Result = limo::test::CliResult;
using limo::test::Slurp;

class BagCli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("limo_bag_cli_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string P(const std::string& name) const { return (dir_ / name).string(); }

  /// Runs `limo <args>` (stdout and stderr to files, stderr not a terminal).
  Result Limo(const std::string& args) const { return Sh(std::string(LIMO_CLI) + " " + args); }

  Result Sh(const std::string& command) const {
    return limo::test::RunShell(command, dir_.string());
  }

  /// Simulates `points` returns as a bag with the given message types (plus the plain files).
  void Simulate(const std::string& sub,
                const std::string& lidar,
                const std::string& motor,
                int points = 120000) {
    const Result r =
        Limo("simulate -q --points " + std::to_string(points) + " --out " + P(sub) + " --bag " +
             P(sub + "/scan.bag") + " --bag-lidar " + lidar + " --bag-motor " + motor);
    ASSERT_EQ(r.code, 0) << r.err;
  }

  fs::path dir_;
};

limo::Extrinsic ResultOf(const std::string& path) { return limo::ReadRig(path).extrinsic; }

void ExpectSameExtrinsic(const limo::Extrinsic& a, const limo::Extrinsic& b, double tol) {
  EXPECT_NEAR(a.roll_rad, b.roll_rad, tol);
  EXPECT_NEAR(a.pitch_rad, b.pitch_rad, tol);
  EXPECT_NEAR(a.translation.x(), b.translation.x(), tol);
  EXPECT_NEAR(a.translation.y(), b.translation.y(), tol);
}

struct Combo {
  const char* lidar;
  const char* motor;
};

}  // namespace

// Every LiDAR type x every motor type: calibrate from the bag = calibrate from the simulator's
// plain files (up to the bag's nanosecond stamps and the text precision of a String angle), and
// = calibrate from `limo extract` of the bag, bit for bit.
TEST_F(BagCli, EveryMessageTypeCalibratesLikeThePlainFiles) {
  const Combo combos[] = {{"livox", "string"},
                          {"livox1", "jointstate"},
                          {"pointcloud2", "float64"},
                          {"livox", "float32"},
                          {"pointcloud2", "stampedint"},
                          {"livox1", "string"},
                          {"pointcloud2", "jointstate"}};
  for (const Combo& c : combos) {
    SCOPED_TRACE(std::string(c.lidar) + " + " + c.motor);
    const std::string d = std::string(c.lidar) + "_" + c.motor;
    Simulate(d, c.lidar, c.motor);
    const std::string rig = P(d + "/initial.yaml");
    Result r = Limo("calibrate --bag " + P(d + "/scan.bag") + " --rig " + rig + " -o " +
                    P(d + "/bag.yaml"));
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("scan.bag"), std::string::npos);
    r = Limo("calibrate -q --points " + P(d + "/scan.pcd") + " --encoder " + P(d + "/encoder.csv") +
             " --rig " + rig + " -o " + P(d + "/files.yaml"));
    ASSERT_EQ(r.code, 0) << r.err;
    // float32 angles (Float32 type) and counts (stamped int) quantise the motor angle
    const bool quantised =
        std::string(c.motor) == "float32" || std::string(c.motor) == "stampedint";
    ExpectSameExtrinsic(
        ResultOf(P(d + "/bag.yaml")), ResultOf(P(d + "/files.yaml")), quantised ? 2e-4 : 1e-6);
    r = Limo("extract -q " + P(d + "/scan.bag") + " --rig " + rig + " --out " + P(d + "/ex"));
    ASSERT_EQ(r.code, 0) << r.err;
    r = Limo("calibrate -q --points " + P(d + "/ex/points.pcd") + " --encoder " +
             P(d + "/ex/encoder.csv") + " --rig " + P(d + "/ex/rig.yaml") + " -o " +
             P(d + "/ex.yaml"));
    ASSERT_EQ(r.code, 0) << r.err;
    ExpectSameExtrinsic(ResultOf(P(d + "/bag.yaml")), ResultOf(P(d + "/ex.yaml")), 0.0);
    r = Limo("inspect " + P(d + "/scan.bag") + " --rig " + rig);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find("counter-clockwise"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("24.00 rpm"), std::string::npos) << r.out;
  }
}

// A bag made by Python's rosbag with livox_ros_driver/CustomMsg and a String motor topic.
TEST_F(BagCli, ReadsABagWrittenByPythonRosbag) {
  const std::string bag = P("py.bag"), csv = P("expected.csv");
  Result r = Sh(std::string("/usr/bin/python3 ") + LIMO_SOURCE_DIR +
                "/tests/python/write_livox_bag.py " + bag + " " + csv);
  ASSERT_EQ(r.code, 0) << "needs Debian's python3-rosbag and python3-genpy: " << r.err;
  r = Limo("inspect " + bag);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("livox_ros_driver/CustomMsg"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("/rotorpos"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("40 no-return"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("-6.00 rpm"), std::string::npos) << r.out;  // 36 deg/s, degrees
  r = Limo("extract " + bag + " --out " + P("ex"));
  ASSERT_EQ(r.code, 0) << r.err;
  const limo::Scan scan = limo::ReadPointCloud(P("ex/points.pcd"));
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);
  std::size_t i = 0;
  while (std::getline(in, line)) {
    double x, y, z, t;
    ASSERT_EQ(std::sscanf(line.c_str(), "%lf,%lf,%lf,%lf", &x, &y, &z, &t), 4);
    ASSERT_LT(i, scan.size());
    EXPECT_EQ(scan.points[i].x(), static_cast<float>(x)) << i;
    EXPECT_EQ(scan.points[i].y(), static_cast<float>(y)) << i;
    EXPECT_EQ(scan.points[i].z(), static_cast<float>(z)) << i;
    EXPECT_NEAR(scan.times[i], t, 1e-6) << i;
    ++i;
  }
  EXPECT_EQ(i, scan.size());
  EXPECT_EQ(i, 1960u);
  const limo::EncoderSamples enc = limo::ReadEncoderCsv(P("ex/encoder.csv"));
  ASSERT_EQ(enc.size(), 240u);
  EXPECT_NEAR(enc.times[20] - enc.times[0], 0.1, 1e-6);     // doubles of UNIX seconds: 0.24 us
  EXPECT_NEAR(enc.angles[20] - enc.angles[0], -3.6, 1e-6);  // degrees as recorded
  // the extracted rig says how the bag was read
  const limo::Rig rig = limo::ReadRig(P("ex/rig.yaml"));
  EXPECT_EQ(rig.lidar.topic, "/livox/lidar");
  EXPECT_EQ(rig.motor_stream.topic, "/rotorpos");
  EXPECT_EQ(rig.motor.units, limo::AngleUnits::kDeg);
}

// assemble: the base-frame bag (PointCloud2 in frame `base` with time and ring) carries the same
// points as the assembled cloud file, one message per LiDAR frame, the other topics copied.
TEST_F(BagCli, AssembleWritesTheBaseFrameCloudAsBagAndFile) {
  Simulate("s", "livox", "string", 60000);
  const std::string rig = P("s/truth.yaml");
  Result r = Limo("assemble --bag " + P("s/scan.bag") + " --rig " + rig + " --out-bag " +
                  P("s/base.bag") + " --cloud " + P("s/base.pcd"));
  ASSERT_EQ(r.code, 0) << r.err;
  r = Limo("inspect " + P("s/base.bag") + " --lidar-topic /limo/points --rig " + rig);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("sensor_msgs/PointCloud2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("time (float32) in s, relative to header.stamp"), std::string::npos)
      << r.out;
  EXPECT_NE(r.out.find("/livox/lidar"), std::string::npos) << r.out;  // copied through
  // the same number of clouds as LiDAR frames
  const std::string topics = r.out;
  const auto count = [&](const std::string& topic) {
    const std::size_t at = topics.find("  " + topic + " ");
    EXPECT_NE(at, std::string::npos) << topic;
    std::istringstream row(topics.substr(at));
    std::string name, type;
    std::size_t n = 0;
    row >> name >> type >> n;
    return n;
  };
  EXPECT_EQ(count("/limo/points"), count("/livox/lidar"));
  EXPECT_GT(count("/rotorpos"), 0u);
  r = Limo("extract -q " + P("s/base.bag") + " --lidar-topic /limo/points --rig " + rig +
           " --out " + P("s/ex"));
  ASSERT_EQ(r.code, 0) << r.err;
  const limo::Scan from_bag = limo::ReadPointCloud(P("s/ex/points.pcd"));
  const limo::Scan from_file = limo::ReadPointCloud(P("s/base.pcd"));
  ASSERT_EQ(from_bag.size(), from_file.size());
  ASSERT_GT(from_bag.size(), 50000u);
  for (std::size_t i = 0; i < from_bag.size(); i += 97) {
    EXPECT_LT((from_bag.points[i] - from_file.points[i]).norm(), 1e-6) << i;
    EXPECT_NEAR(from_bag.times[i], from_file.times[i], 2e-6) << i;
  }
}

TEST_F(BagCli, BadBagsGetAClearMessageAndExitCode) {
  Simulate("s", "livox", "string", 40000);
  const std::string good = P("s/scan.bag"), rig = P("s/initial.yaml");
  const std::string bytes = Slurp(good);
  // truncated
  std::ofstream(P("trunc.bag"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  Result r = Limo("calibrate --bag " + P("trunc.bag") + " --rig " + rig);
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_NE(r.err.find("truncated or corrupt"), std::string::npos) << r.err;
  // unindexed: the bag header's index_pos set to 0, as a killed `rosbag record` leaves it
  std::string unindexed = bytes;
  const std::size_t at = unindexed.find("index_pos=");
  ASSERT_NE(at, std::string::npos);
  unindexed.replace(at + 10, 8, std::string(8, '\0'));
  std::ofstream(P("unindexed.bag"), std::ios::binary) << unindexed;
  r = Limo("inspect " + P("unindexed.bag"));
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_NE(r.err.find("rosbag reindex"), std::string::npos) << r.err;
  // missing file, missing topic, wrong type
  r = Limo("calibrate --bag " + P("none.bag") + " --rig " + rig);
  EXPECT_EQ(r.code, 4) << r.err;
  r = Limo("calibrate --bag " + good + " --rig " + rig + " --motor-topic /encoder");
  EXPECT_EQ(r.code, 6) << r.err;
  EXPECT_NE(r.err.find("no topic /encoder"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("/rotorpos"), std::string::npos) << r.err;  // the candidate
  r = Limo("calibrate --bag " + good + " --rig " + rig + " --lidar-topic /rotorpos");
  EXPECT_EQ(r.code, 6) << r.err;
  EXPECT_NE(r.err.find("cannot read as a LiDAR stream"), std::string::npos) << r.err;
  // both sources are two recordings of a joint calibration (x.pcd is missing); none is an error
  r = Limo("calibrate --bag " + good + " --points x.pcd --encoder e.csv --rig " + rig);
  EXPECT_EQ(r.code, 4) << r.err;
  EXPECT_NE(r.err.find("x.pcd: cannot open"), std::string::npos) << r.err;
  r = Limo("calibrate --rig " + rig);
  EXPECT_EQ(r.code, 3) << r.err;
}

TEST_F(BagCli, MotorTopicThatDoesNotCoverTheLidarIsAnError) {
  const std::string bag = P("short.bag");
  Result r = Sh(std::string("/usr/bin/python3 ") + LIMO_SOURCE_DIR +
                "/tests/python/write_livox_bag.py " + bag + " " + P("e.csv") + " 0.6");
  ASSERT_EQ(r.code, 0) << r.err;
  std::ofstream(P("rig.yaml"))
      << "extrinsic: {roll_deg: 0, pitch_deg: -60, yaw_deg: 0, x_m: 0, y_m: 0, z_m: 0}\n"
         "motor: {units: deg, sign: -1}\n";
  r = Limo("calibrate --bag " + bag + " --rig " + P("rig.yaml"));
  EXPECT_EQ(r.code, 6) << r.err;
  EXPECT_NE(r.err.find("does not cover the LiDAR's time span"), std::string::npos) << r.err;
}

TEST_F(BagCli, WindowOptionsAndNoProgressBarWithoutATerminal) {
  Simulate("s", "livox", "string", 60000);
  const std::string bag = P("s/scan.bag");
  Result r = Limo("extract -q " + bag + " --max-points 12345 --out " + P("a"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(limo::ReadPointCloud(P("a/points.pcd")).size(), 12345u);
  // --start / --duration select by bag time: the bag starts with the motor 0.2 s before the
  // first point; 0.1 s frames are received at their last point, so [0.35, 0.45] s holds one.
  r = Limo("extract -q " + bag + " --start 0.35 --duration 0.1 --out " + P("b"));
  ASSERT_EQ(r.code, 0) << r.err;
  const limo::Scan b = limo::ReadPointCloud(P("b/points.pcd"));
  ASSERT_GT(b.size(), 0u);
  EXPECT_LT(b.times.back() - b.times.front(), 0.1);
  r = Limo("calibrate --bag " + bag + " --rig " + P("s/initial.yaml") + " --start 100");
  EXPECT_EQ(r.code, 6) << r.err;
  EXPECT_NE(r.err.find("beyond the bag's duration"), std::string::npos) << r.err;
  // 60k points are 0.3 s, 43 degrees of motor travel: no point pair 60 degrees apart, a
  // degenerate scene (exit 7). stderr is a file here: no progress bar, no carriage returns.
  r = Limo("calibrate --bag " + bag + " --rig " + P("s/initial.yaml"));
  EXPECT_EQ(r.code, 7) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  EXPECT_EQ(r.out.find('\r'), std::string::npos);
}

// ROS 2: `limo simulate --bag` writes each storage (a rosbag2 MCAP directory by default, one
// .mcap or .db3 file by name, --bag-format to choose), and every command reads it: the
// calibration equals the ROS 1 bag's and `limo extract`'s plain files bit for bit.
TEST_F(BagCli, Ros2BagsCalibrateInspectExtractAndAssemble) {
  const std::string sim = "simulate -q --points 120000 --out " + P("s") + " --bag-lidar livox";
  Result r = Limo(sim + " --bag " + P("s/scan.bag"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string rig = P("s/initial.yaml");
  r = Limo("calibrate -q --bag " + P("s/scan.bag") + " --rig " + rig + " -o " + P("ros1.yaml"));
  ASSERT_EQ(r.code, 0) << r.err;
  struct Case {
    const char* name;
    const char* extra;
    const char* kind;
  };
  for (const Case& c : {Case{"scan_mcap", "", "ROS 2, MCAP"},
                        Case{"scan.mcap", "", "ROS 2, MCAP"},
                        Case{"scan.db3", "", "ROS 2, sqlite3"},
                        Case{"scan_db", " --bag-format sqlite3", "ROS 2, sqlite3"}}) {
    SCOPED_TRACE(c.name);
    const std::string bag = P(std::string("s/") + c.name);
    r = Limo(sim + " --bag " + bag + c.extra);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_EQ(fs::is_directory(bag), fs::path(bag).extension().empty());
    r = Limo("inspect " + bag + " --rig " + rig);
    ASSERT_EQ(r.code, 0) << r.err;
    EXPECT_NE(r.out.find(c.kind), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("livox_ros_driver2/msg/CustomMsg"), std::string::npos) << r.out;
    EXPECT_NE(r.out.find("std_msgs/msg/String"), std::string::npos) << r.out;
    const std::string out = P(std::string(c.name) + ".yaml");
    r = Limo("calibrate -q --bag " + bag + " --rig " + rig + " -o " + out);
    ASSERT_EQ(r.code, 0) << r.err;
    ExpectSameExtrinsic(ResultOf(out), ResultOf(P("ros1.yaml")), 0.0);
    // a rosbag2 directory also opens from its metadata.yaml
    if (fs::is_directory(bag)) {
      r = Limo("inspect " + bag + "/metadata.yaml --rig " + rig);
      EXPECT_EQ(r.code, 0) << r.err;
    }
  }
  // extract, then calibrate the files: the same result
  r = Limo("extract -q " + P("s/scan_mcap") + " --rig " + rig + " --out " + P("ex"));
  ASSERT_EQ(r.code, 0) << r.err;
  r = Limo("calibrate -q --points " + P("ex/points.pcd") + " --encoder " + P("ex/encoder.csv") +
           " --rig " + P("ex/rig.yaml") + " -o " + P("ex.yaml"));
  ASSERT_EQ(r.code, 0) << r.err;
  ExpectSameExtrinsic(ResultOf(P("ex.yaml")), ResultOf(P("ros1.yaml")), 0.0);
  // assemble: ROS 2 in, a rosbag2 MCAP directory out (zstd); on request a ROS 1 bag
  r = Limo("assemble -q --bag " + P("s/scan_mcap") + " --rig " + P("ros1.yaml") + " --out-bag " +
           P("base"));
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_TRUE(fs::exists(P("base/metadata.yaml")));
  EXPECT_TRUE(fs::exists(P("base/base_0.mcap")));
  r = Limo("assemble --bag " + P("s/scan_mcap") + " --rig " + P("ros1.yaml") +
           " --out-format ros1 --compression lz4 --out-bag " + P("base_ros1"));
  ASSERT_EQ(r.code, 0) << r.err;
  r = Limo("inspect " + P("base_ros1") + " --lidar-topic /limo/points");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("(ROS 1)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("sensor_msgs/PointCloud2"), std::string::npos) << r.out;
  r = Limo("inspect " + P("base") + " --lidar-topic /limo/points");
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("sensor_msgs/msg/PointCloud2"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("time (float32) in s, relative to header.stamp"), std::string::npos)
      << r.out;
}

TEST_F(BagCli, BadRos2BagsGetAClearMessageAndExitCode) {
  Result r = Limo("simulate -q --points 100000 --out " + P("s") + " --bag " + P("s/scan.mcap"));
  ASSERT_EQ(r.code, 0) << r.err;
  const std::string rig = P("s/initial.yaml");
  const std::string bytes = Slurp(P("s/scan.mcap"));
  // cut in the middle (an interrupted recording): the complete chunks are read, with a warning
  std::ofstream(P("cut.mcap"), std::ios::binary) << bytes.substr(0, bytes.size() / 2);
  r = Limo("inspect " + P("cut.mcap") + " --rig " + rig);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_NE(r.out.find("complete chunks"), std::string::npos) << r.out;
  // cut inside the header: not readable
  std::ofstream(P("head.mcap"), std::ios::binary) << bytes.substr(0, 20);
  r = Limo("calibrate --bag " + P("head.mcap") + " --rig " + rig);
  EXPECT_EQ(r.code, 5) << r.err;
  // garbage and wrong magic
  std::ofstream(P("garbage.mcap"), std::ios::binary) << std::string(4096, 'x');
  r = Limo("calibrate --bag " + P("garbage.mcap") + " --rig " + rig);
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_NE(r.err.find("not a bag limo can read"), std::string::npos) << r.err;
  std::string magic = bytes;
  magic[1] = 'X';
  std::ofstream(P("magic.mcap"), std::ios::binary) << magic;
  r = Limo("inspect " + P("magic.mcap"));
  EXPECT_EQ(r.code, 5) << r.err;
  // an empty directory, and a metadata.yaml listing a file that is not there
  fs::create_directories(P("empty"));
  r = Limo("inspect " + P("empty"));
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_NE(r.err.find("not a rosbag2 directory"), std::string::npos) << r.err;
  r = Limo("simulate -q --points 40000 --out " + P("s") + " --bag " + P("s/dir"));
  ASSERT_EQ(r.code, 0) << r.err;
  fs::remove(P("s/dir/dir_0.mcap"));
  r = Limo("inspect " + P("s/dir"));
  EXPECT_EQ(r.code, 5) << r.err;
  EXPECT_NE(r.err.find("dir_0.mcap"), std::string::npos) << r.err;
  // a topic of a type limo does not read, asked for: the candidates are named
  r = Limo("calibrate --bag " + P("s/scan.mcap") + " --rig " + rig + " --motor-topic /livox/lidar");
  EXPECT_EQ(r.code, 6) << r.err;
  EXPECT_NE(r.err.find("/rotorpos"), std::string::npos) << r.err;
  // livox_ros_driver (v1) has no ROS 2 version
  r = Limo("simulate -q --points 1000 --out " + P("v1") + " --bag " + P("v1/x.mcap") +
           " --bag-lidar livox1");
  EXPECT_EQ(r.code, 3) << r.err;
  EXPECT_NE(r.err.find("no ROS 2 version"), std::string::npos) << r.err;
  // assemble --help tells what --max-points does there
  r = Limo("assemble --help");
  EXPECT_NE(r.out.find("all points of the window"), std::string::npos) << r.out;
}
