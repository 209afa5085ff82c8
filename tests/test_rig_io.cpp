// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>

#include "limo/calibrate.hpp"
#include "limo/config.hpp"
#include "limo/error.hpp"
#include "limo/rig_io.hpp"
#include "limo/types.hpp"

namespace limo {
namespace {

constexpr double kPi = 3.14159265358979323846;

const char* const kExample =
    R"(extrinsic:          # T_motor_lidar: p_M = R p_L + t, R = Rz(yaw) Ry(pitch) Rx(roll)
  roll_deg: 0.0
  pitch_deg: -60.0
  yaw_deg: 0.0
  x_m: 0.0
  y_m: 0.0
  z_m: 0.0
motor:
  sign: 1             # theta = sign * angle + offset, counter-clockwise about +z of the base
  offset_deg: 0.0
  time_offset_s: 0.0  # added to LiDAR point times before the encoder is looked up
  units: rad          # rad | deg | counts
  counts_per_rev: 0   # for units: counts
)";

std::string TempPath(const std::string& name) { return testing::TempDir() + "limo_rig_io_" + name; }

std::string ErrorOf(const std::function<void()>& f, ErrorCode code) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no limo::Error thrown";
  return "";
}

std::string ParseError(const std::string& yaml, ErrorCode code) {
  return ErrorOf([&] { ParseRig(yaml); }, code);
}

void ExpectClose(double actual, double expected) {
  EXPECT_LE(std::abs(actual - expected), 1e-15 * std::abs(expected))
      << actual << " vs " << expected;
}

void ExpectSameRig(const Rig& a, const Rig& b) {
  ExpectClose(a.extrinsic.roll_rad, b.extrinsic.roll_rad);
  ExpectClose(a.extrinsic.pitch_rad, b.extrinsic.pitch_rad);
  ExpectClose(a.extrinsic.yaw_rad, b.extrinsic.yaw_rad);
  for (int i = 0; i < 3; ++i) EXPECT_EQ(a.extrinsic.translation[i], b.extrinsic.translation[i]);
  EXPECT_EQ(a.motor.sign, b.motor.sign);
  ExpectClose(a.motor.offset_rad, b.motor.offset_rad);
  EXPECT_EQ(a.motor.time_offset_s, b.motor.time_offset_s);
  EXPECT_EQ(a.motor.units, b.motor.units);
  EXPECT_EQ(a.motor.counts_per_rev, b.motor.counts_per_rev);
  EXPECT_EQ(a.motor_stream.topic, b.motor_stream.topic);
  EXPECT_EQ(a.motor_stream.stamp, b.motor_stream.stamp);
  EXPECT_EQ(a.motor_stream.joint, b.motor_stream.joint);
  EXPECT_EQ(a.lidar.topic, b.lidar.topic);
  EXPECT_EQ(a.lidar.time_field, b.lidar.time_field);
  EXPECT_EQ(a.lidar.time_unit, b.lidar.time_unit);
  EXPECT_EQ(a.lidar.time_reference, b.lidar.time_reference);
  EXPECT_EQ(a.lidar.livox_time_base, b.lidar.livox_time_base);
}

Rig AwkwardRig() {
  Rig rig;
  rig.extrinsic.roll_rad = 0.0123456789012345678;
  rig.extrinsic.pitch_rad = -kPi / 3.0;
  rig.extrinsic.yaw_rad = 3.0;
  rig.extrinsic.translation = {0.1 + 0.2, -1e-7, 123.456};
  rig.motor.sign = -1;
  rig.motor.offset_rad = 0.3;
  rig.motor.time_offset_s = 0.0123;
  rig.motor.units = AngleUnits::kCounts;
  rig.motor.counts_per_rev = 4096;
  rig.motor_stream.topic = "/rotor_encoder";
  rig.motor_stream.stamp = StampSource::kReceive;
  rig.motor_stream.joint = "joint: with \"quotes\" # and a hash";
  rig.lidar.topic = "/livox/lidar";
  rig.lidar.time_field = "off";  // a YAML 1.1 boolean word must stay a string
  rig.lidar.time_unit = TimeUnit::kMicroseconds;
  rig.lidar.time_reference = TimeReference::kRelative;
  rig.lidar.livox_time_base = LivoxTimeBase::kTimebase;
  return rig;
}

TEST(RigYaml, ParsesTheExample) {
  const Rig rig = ParseRig(kExample);
  EXPECT_DOUBLE_EQ(rig.extrinsic.pitch_rad, -60.0 * kPi / 180.0);
  EXPECT_EQ(rig.extrinsic.roll_rad, 0.0);
  EXPECT_EQ(rig.extrinsic.yaw_rad, 0.0);
  EXPECT_EQ(rig.extrinsic.translation, Eigen::Vector3d::Zero());
  EXPECT_EQ(rig.motor.sign, 1);
  EXPECT_EQ(rig.motor.offset_rad, 0.0);
  EXPECT_EQ(rig.motor.time_offset_s, 0.0);
  EXPECT_EQ(rig.motor.units, AngleUnits::kRad);
  EXPECT_EQ(rig.motor.counts_per_rev, 0);
}

TEST(RigYaml, MissingKeysKeepDefaultsAndExtraKeysAreIgnored) {
  const Rig rig = ParseRig("note: hello\nextrinsic:\n  pitch_deg: 90\n  extra: [1, 2]\n");
  EXPECT_DOUBLE_EQ(rig.extrinsic.pitch_rad, kPi / 2.0);
  EXPECT_EQ(rig.extrinsic.roll_rad, 0.0);
  EXPECT_EQ(rig.extrinsic.translation, Eigen::Vector3d::Zero());
  const MotorModel defaults;
  EXPECT_EQ(rig.motor.sign, defaults.sign);
  EXPECT_EQ(rig.motor.units, defaults.units);
  const Rig deg = ParseRig("extrinsic: {}\nmotor: {units: deg, sign: -1, offset_deg: 180}\n");
  EXPECT_EQ(deg.motor.units, AngleUnits::kDeg);
  EXPECT_EQ(deg.motor.sign, -1);
  EXPECT_DOUBLE_EQ(deg.motor.offset_rad, kPi);
}

TEST(RigYaml, WriteReadRoundTrip) {
  const std::string path = TempPath("roundtrip.yaml");
  const Rig rig = AwkwardRig();
  WriteRig(path, rig);
  ExpectSameRig(ReadRig(path), rig);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-kPi, kPi);
  for (int i = 0; i < 200; ++i) {
    Rig r;
    r.extrinsic.roll_rad = angle(rng);
    r.extrinsic.pitch_rad = angle(rng) / 2.0;
    r.extrinsic.yaw_rad = angle(rng) * 1e-6;
    r.extrinsic.translation = Eigen::Vector3d(angle(rng), angle(rng), angle(rng)) * 0.1;
    r.motor.offset_rad = angle(rng);
    r.motor.time_offset_s = angle(rng) * 1e-3;
    WriteRig(path, r);
    ExpectSameRig(ReadRig(path), r);
  }
  std::remove(path.c_str());
}

TEST(RigYaml, WrittenFileLooksLikeTheExample) {
  const std::string path = TempPath("example.yaml");
  WriteRig(path, ParseRig(kExample));
  const YAML::Node node = YAML::LoadFile(path);
  EXPECT_EQ(node.size(), 3u);  // extrinsic, motor, lidar
  EXPECT_EQ(node["lidar"]["livox_time_base"].as<std::string>(), "header");
  EXPECT_EQ(node["motor"]["stamp"].as<std::string>(), "auto");
  EXPECT_EQ(node["extrinsic"]["pitch_deg"].as<std::string>(), "-60.0");
  EXPECT_EQ(node["motor"]["units"].as<std::string>(), "rad");
  EXPECT_EQ(node["motor"]["sign"].as<std::string>(), "1");
  std::remove(path.c_str());
}

CalibrationResult SampleResult() {
  CalibrationResult r;
  r.initial.extrinsic.pitch_rad = -kPi / 3.0;
  r.rig = AwkwardRig();
  r.rig.motor.time_offset_s = 0.004321;
  r.converged = true;
  r.time_offset_estimated = true;
  r.time_offset_note = "speed varies: std/mean = 0.2 > 0.05";
  r.input_points = 1000000;
  r.used_points = 900000;
  r.residuals = 12345;
  r.initial_cost = 10.5;
  r.final_cost = 0.25;
  r.outer_iterations = 3;
  r.timings = {{"preprocess", 0.5}, {"solve", 1.25}};
  r.uncertainty.names = {"roll_deg", "pitch_deg", "x_m", "y_m", "time_offset_s"};
  r.uncertainty.stddev = {0.01, 0.02, 0.001, 0.002, 1e-5};
  r.uncertainty.verdict = {"ok", "ok", "weak", "ok", "unconstrained"};
  r.uncertainty.information_eigenvalues = {1.0, 0.5, 0.25, 1e-9, 0.0};
  r.uncertainty.condition_number = 1e9;
  PassReport pass;
  pass.level = 1;
  pass.voxel_size_m = 1.0;
  pass.estimate = r.rig.extrinsic;
  pass.time_offset_s = 0.004;
  r.passes = {pass, pass};
  r.warnings = {"a \"quoted\" warning: with colon\nand a second line", "plain"};
  return r;
}

TEST(ResultYaml, IsReadableAsARigAndComplete) {
  const std::string path = TempPath("result.yaml");
  const CalibrationResult result = SampleResult();
  const CalibrationConfig config = MakeVanillaConfig();
  WriteResult(path, result, config);

  ExpectSameRig(ReadRig(path), result.rig);
  EXPECT_EQ(ReadRig(path).motor.time_offset_s, 0.004321);

  const YAML::Node node = YAML::LoadFile(path);
  const Eigen::Matrix4d T = result.rig.extrinsic.Transform().matrix();
  ASSERT_EQ(node["matrix"].size(), 4u);
  for (int r = 0; r < 4; ++r) {
    ASSERT_EQ(node["matrix"][r].size(), 4u);
    for (int c = 0; c < 4; ++c) EXPECT_EQ(node["matrix"][r][c].as<double>(), T(r, c));
  }
  const YAML::Node cal = node["calibration"];
  EXPECT_EQ(cal["method"].as<std::string>(), "vanilla");
  EXPECT_EQ(cal["gauge"].as<std::string>(), "yaw and z held at their initial values");
  EXPECT_TRUE(cal["converged"].as<bool>());
  EXPECT_TRUE(cal["time_offset_estimated"].as<bool>());
  EXPECT_EQ(cal["time_offset_note"].as<std::string>(), result.time_offset_note);
  EXPECT_EQ(cal["counts"]["input_points"].as<std::size_t>(), 1000000u);
  EXPECT_EQ(cal["counts"]["residuals"].as<std::size_t>(), 12345u);
  EXPECT_EQ(cal["final_cost"].as<double>(), 0.25);
  EXPECT_EQ(cal["timings"]["solve"].as<double>(), 1.25);
  EXPECT_EQ(cal["uncertainty"]["stddev"]["time_offset_s"].as<double>(), 1e-5);
  EXPECT_EQ(cal["uncertainty"]["verdict"]["x_m"].as<std::string>(), "weak");
  EXPECT_EQ(cal["uncertainty"]["information_eigenvalues"].size(), 5u);
  EXPECT_EQ(cal["uncertainty"]["condition_number"].as<double>(), 1e9);
  ASSERT_EQ(cal["passes"].size(), 2u);
  EXPECT_EQ(cal["passes"][1]["level"].as<int>(), 1);
  EXPECT_NEAR(cal["passes"][0]["estimate"]["pitch_deg"].as<double>(), -60.0, 1e-12);
  EXPECT_EQ(cal["passes"][0]["estimate"]["y_m"].as<double>(), -1e-7);
  ASSERT_EQ(cal["warnings"].size(), 2u);
  EXPECT_EQ(cal["warnings"][0].as<std::string>(), result.warnings[0]);
  EXPECT_NEAR(cal["initial"]["pitch_deg"].as<double>(), -60.0, 1e-12);

  ASSERT_TRUE(cal["parameters"].IsMap());
  YAML::Emitter out;
  out << cal["parameters"];
  EXPECT_EQ(DumpConfig(ParseConfig(out.c_str())), DumpConfig(config));
  std::remove(path.c_str());
}

TEST(ResultYaml, EmptyResultIsStillValidYaml) {
  const std::string path = TempPath("empty_result.yaml");
  WriteResult(path, CalibrationResult{}, CalibrationConfig{});
  const YAML::Node node = YAML::LoadFile(path);
  EXPECT_TRUE(node["calibration"]["passes"].IsSequence());
  EXPECT_TRUE(node["calibration"]["warnings"].IsSequence());
  EXPECT_TRUE(node["calibration"]["timings"].IsMap());
  ExpectSameRig(ReadRig(path), Rig{});
  std::remove(path.c_str());
}

TEST(RigYaml, RejectsBadValues) {
  std::string m = ParseError("extrinsic: {}\nmotor:\n  sign: 2\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("motor.sign"), std::string::npos) << m;
  m = ParseError("extrinsic: {}\nmotor: {units: radians}\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("motor.units"), std::string::npos) << m;
  m = ParseError("extrinsic: {}\nmotor: {units: counts}\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("counts_per_rev"), std::string::npos) << m;
  m = ParseError("extrinsic: {}\nmotor: {units: counts, counts_per_rev: 0}\n",
                 ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("counts_per_rev"), std::string::npos) << m;
  m = ParseError("extrinsic:\n  roll_deg: .nan\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("extrinsic.roll_deg"), std::string::npos) << m;
}

TEST(RigYaml, StreamSettings) {
  const Rig rig = ParseRig(
      "extrinsic: {}\nmotor: {topic: /rotorpos, stamp: receive, joint: m}\n"
      "lidar: {topic: /points, time_field: t, time_unit: ns, time_reference: relative,\n"
      "        livox_time_base: timebase}\n");
  EXPECT_EQ(rig.motor_stream.topic, "/rotorpos");
  EXPECT_EQ(rig.motor_stream.stamp, StampSource::kReceive);
  EXPECT_EQ(rig.motor_stream.joint, "m");
  EXPECT_EQ(rig.lidar.topic, "/points");
  EXPECT_EQ(rig.lidar.time_field, "t");
  EXPECT_EQ(rig.lidar.time_unit, TimeUnit::kNanoseconds);
  EXPECT_EQ(rig.lidar.time_reference, TimeReference::kRelative);
  EXPECT_EQ(rig.lidar.livox_time_base, LivoxTimeBase::kTimebase);
  const Rig defaults = ParseRig("extrinsic: {}\n");
  EXPECT_EQ(defaults.motor_stream.stamp, StampSource::kAuto);
  EXPECT_EQ(defaults.lidar.livox_time_base, LivoxTimeBase::kHeader);
  EXPECT_TRUE(defaults.lidar.topic.empty());
  std::string m = ParseError("extrinsic: {}\nmotor: {stamp: bag}\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("motor.stamp"), std::string::npos) << m;
  EXPECT_NE(m.find("auto, header or receive"), std::string::npos) << m;
  m = ParseError("extrinsic: {}\nlidar: {time_unit: sec}\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("lidar.time_unit"), std::string::npos) << m;
  m = ParseError("extrinsic: {}\nlidar: {livox_time_base: 1}\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("header or timebase"), std::string::npos) << m;
  m = ParseError("extrinsic: {}\nlidar: [1]\n", ErrorCode::kParse);
  EXPECT_NE(m.find("lidar"), std::string::npos) << m;
}

TEST(RigYaml, RejectsWrongTypes) {
  std::string m = ParseError("extrinsic:\n  roll_deg: 0.0\n  pitch_deg: abc\n", ErrorCode::kParse);
  EXPECT_NE(m.find("'extrinsic.pitch_deg' at line 3"), std::string::npos) << m;
  m = ParseError("extrinsic: {}\nmotor: {counts_per_rev: 4096.5}\n", ErrorCode::kParse);
  EXPECT_NE(m.find("motor.counts_per_rev"), std::string::npos) << m;
  m = ParseError("extrinsic: {}\nmotor: [1, 2]\n", ErrorCode::kParse);
  EXPECT_NE(m.find("motor"), std::string::npos) << m;
  ParseError("extrinsic: {x_m: [1]}\n", ErrorCode::kParse);
  ParseError("extrinsic: {x_m: 1\n", ErrorCode::kParse);
}

TEST(RigYaml, MissingExtrinsicAndMissingFile) {
  std::string m = ParseError("motor: {sign: 1}\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("no extrinsic section"), std::string::npos) << m;
  ParseError("", ErrorCode::kInvalidInput);
  m = ErrorOf([] { ReadRig("/nonexistent/limo/rig.yaml"); }, ErrorCode::kIo);
  EXPECT_NE(m.find("/nonexistent/limo/rig.yaml"), std::string::npos) << m;
  ErrorOf([] { WriteRig("/nonexistent/limo/rig.yaml", Rig{}); }, ErrorCode::kIo);
  ErrorOf([] { WriteResult("/nonexistent/limo/result.yaml", {}, {}); }, ErrorCode::kIo);
  m = ErrorOf([] { ParseRig("extrinsic: {x_m: abc}", "rig.yaml"); }, ErrorCode::kParse);
  EXPECT_EQ(m.rfind("rig.yaml: ", 0), 0u) << m;
}

}  // namespace
}  // namespace limo
