// SPDX-License-Identifier: Apache-2.0
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iterator>
#include <random>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "limo/core/config.hpp"
#include "limo/core/error.hpp"
#include "limo/core/types.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"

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

/// A complete extrinsic section on one line, for tests about the other sections.
const std::string kExtrinsicLine =
    "extrinsic: {roll_deg: 0, pitch_deg: -60, yaw_deg: 0, x_m: 0, y_m: 0, z_m: 0}\n";

/// A complete rig with `motor` as its motor section (flow or block text).
std::string WithMotor(const std::string& motor) {
  return kExtrinsicLine + "motor: " + motor + "\n";
}

/// kExample with its one occurrence of `from` replaced by `to`.
std::string Example(const std::string& from, const std::string& to) {
  std::string s = kExample;
  const std::size_t at = s.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  EXPECT_EQ(s.find(from, at + 1), std::string::npos) << from;
  return at == std::string::npos ? s : s.replace(at, from.size(), to);
}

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
  return ErrorOf([&] { ParseRig(yaml, "rig.yaml"); }, code);
}

bool Has(const std::string& text, const std::string& part) {
  return text.find(part) != std::string::npos;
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
  rig.extrinsic.translation = {0.1 + 0.2, -1e-7, 1.23456};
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

TEST(RigYaml, OptionalKeysDefaultToZero) {
  const Rig rig = ParseRig(WithMotor("{units: deg, sign: -1}"));
  EXPECT_DOUBLE_EQ(rig.extrinsic.pitch_rad, -kPi / 3.0);
  EXPECT_EQ(rig.motor.units, AngleUnits::kDeg);
  EXPECT_EQ(rig.motor.sign, -1);
  EXPECT_EQ(rig.motor.offset_rad, 0.0);
  EXPECT_EQ(rig.motor.time_offset_s, 0.0);
  EXPECT_EQ(rig.motor.counts_per_rev, 0);
  const Rig defaults;
  EXPECT_EQ(rig.motor_stream.topic, defaults.motor_stream.topic);
  EXPECT_EQ(rig.motor_stream.stamp, defaults.motor_stream.stamp);
  EXPECT_EQ(rig.lidar.time_unit, defaults.lidar.time_unit);
  EXPECT_EQ(rig.lidar.livox_time_base, defaults.lidar.livox_time_base);
  // Empty stream keys and an empty lidar section are detection too.
  const Rig empty = ParseRig(WithMotor("{units: rad, sign: 1, topic: , joint: }") + "lidar:\n");
  EXPECT_TRUE(empty.motor_stream.topic.empty());
  EXPECT_TRUE(empty.lidar.topic.empty());
  const Rig offset = ParseRig(WithMotor("{units: deg, sign: 1, offset_deg: 180}"));
  EXPECT_DOUBLE_EQ(offset.motor.offset_rad, kPi);
}

TEST(RigYaml, UnknownTopLevelSectionsAreIgnored) {
  const Rig rig =
      ParseRig("note: hello\n" + std::string(kExample) +
               "calibration: {method: limo}\nmatrix: [[1, 0], [0, 1]]\nextra: [1, 2]\n");
  EXPECT_DOUBLE_EQ(rig.extrinsic.pitch_rad, -kPi / 3.0);
  EXPECT_EQ(rig.motor.units, AngleUnits::kRad);
}

TEST(RigYaml, EachMissingExtrinsicKeyIsAnError) {
  for (const char* key : {"roll_deg", "pitch_deg", "yaw_deg", "x_m", "y_m", "z_m"}) {
    const std::string line = std::string("  ") + key + ":";
    const std::size_t at = std::string(kExample).find(line);
    ASSERT_NE(at, std::string::npos) << key;
    std::string text = kExample;
    text.erase(at, text.find('\n', at) + 1 - at);
    const std::string m = ParseError(text, ErrorCode::kInvalidInput);
    EXPECT_EQ(m.rfind("rig.yaml: '" + std::string("extrinsic.") + key + "' is missing: write ", 0),
              0u)
        << m;
    EXPECT_TRUE(Has(m, "section 'extrinsic' at line 1")) << m;
    EXPECT_TRUE(Has(m, std::string(key).back() == 'm' ? "metres" : "degrees")) << m;
  }
  // Several at once: each is named.
  const std::string m = ParseError("extrinsic: {pitch_deg: -60}\nmotor: {sign: 1, units: rad}\n",
                                   ErrorCode::kInvalidInput);
  EXPECT_EQ(m.rfind("rig.yaml: 'extrinsic.roll_deg', 'extrinsic.yaw_deg', 'extrinsic.x_m', "
                    "'extrinsic.y_m' and 'extrinsic.z_m' are missing: write all six, roll_deg, "
                    "pitch_deg, yaw_deg in degrees and x_m, y_m, z_m in metres",
                    0),
            0u)
      << m;
  // An empty section lacks all six.
  EXPECT_TRUE(
      Has(ParseError("extrinsic:\nmotor: {sign: 1, units: rad}\n", ErrorCode::kInvalidInput),
          "'extrinsic.y_m' and 'extrinsic.z_m' are missing"));
}

TEST(RigYaml, MissingMotorKeysAreErrors) {
  std::string m = ParseError(Example("  units: rad          # rad | deg | counts\n", ""),
                             ErrorCode::kInvalidInput);
  EXPECT_EQ(m.rfind("rig.yaml: 'motor.units' is missing: write rad, deg or counts", 0), 0u) << m;
  EXPECT_TRUE(Has(m, "section 'motor' at line 8")) << m;
  m = ParseError(Example("  sign: 1 ", "  #sign: 1 "), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'motor.sign' is missing: write 1 or -1")) << m;
  m = ParseError(WithMotor("{offset_deg: 0}"), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m,
                  "'motor.sign' and 'motor.units' are missing: write sign: 1 or -1 and units: "
                  "rad, deg or counts (section 'motor' at line 2)"))
      << m;
  m = ParseError(WithMotor("{units: counts, sign: 1}"), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'motor.counts_per_rev' is missing: write the encoder's counts per turn"))
      << m;
  m = ParseError(WithMotor("{units: counts, sign: 1, counts_per_rev: 0}"),
                 ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'motor.counts_per_rev' at line 2 must be > 0")) << m;
  // The whole section.
  m = ParseError(kExtrinsicLine, ErrorCode::kInvalidInput);
  EXPECT_EQ(m.rfind("rig.yaml: 'motor' is missing: write ", 0), 0u) << m;
  EXPECT_TRUE(Has(m, "rad, deg or counts")) << m;
  m = ParseError(kExtrinsicLine + "motor:\n", ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'motor.sign' and 'motor.units' are missing")) << m;
  // Counts per turn are optional for the other units.
  EXPECT_EQ(ParseRig(WithMotor("{units: rad, sign: 1}")).motor.counts_per_rev, 0);
  EXPECT_EQ(
      ParseRig(WithMotor("{units: counts, sign: 1, counts_per_rev: 4096}")).motor.counts_per_rev,
      4096);
}

TEST(RigYaml, UnknownKeyIsNamedWithASuggestionAndTheValidKeys) {
  std::string m = ParseError(Example("  roll_deg:", "  rol_deg:"), ErrorCode::kInvalidInput);
  EXPECT_EQ(
      m.rfind("rig.yaml: unknown key 'extrinsic.rol_deg' at line 2; did you mean 'roll_deg'?", 0),
      0u)
      << m;
  EXPECT_TRUE(Has(m, "expected one of: roll_deg, pitch_deg, yaw_deg, x_m, y_m, z_m")) << m;
  m = ParseError(Example("  units:", "  unit:"), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "unknown key 'motor.unit' at line 12; did you mean 'units'?")) << m;
  EXPECT_TRUE(Has(m, "sign, offset_deg, time_offset_s, units, counts_per_rev, topic, stamp, joint"))
      << m;
  m = ParseError(WithMotor("{units: rad, sign: 1}") + "lidar: {time_units: ns}\n",
                 ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "unknown key 'lidar.time_units' at line 3; did you mean 'time_unit'?")) << m;
  // Nothing close: the valid keys only.
  m = ParseError(Example("  z_m: 0.0\n", "  z_m: 0.0\n  translation: [0, 0, 0]\n"),
                 ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "unknown key 'extrinsic.translation' at line 8 (expected one of: roll_deg"))
      << m;
  EXPECT_FALSE(Has(m, "did you mean")) << m;
  m = ParseError(WithMotor("{units: rad, sign: 1, sign: -1}"), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "duplicate key 'motor.sign'")) << m;
}

TEST(RigYaml, OutOfRangeValuesNameTheBoundAndTheUnit) {
  struct Case {
    const char* from;
    const char* to;
    const char* expected;
  };
  const Case cases[] = {
      {"  roll_deg: 0.0",
       "  roll_deg: 180.5",
       "'extrinsic.roll_deg' at line 2 is 180.5, outside [-180, 180] deg: angles are in degrees"},
      {"  pitch_deg: -60.0",
       "  pitch_deg: -200",
       "'extrinsic.pitch_deg' at line 3 is -200, outside [-180, 180] deg"},
      {"  yaw_deg: 0.0",
       "  yaw_deg: 361",
       "'extrinsic.yaw_deg' at line 4 is 361, outside [-360, 360] deg"},
      {"  x_m: 0.0",
       "  x_m: 120",
       "'extrinsic.x_m' at line 5 is 120, outside [-2, 2] m: metres, not millimetres?"},
      {"  y_m: 0.0", "  y_m: -2.5", "'extrinsic.y_m' at line 6 is -2.5, outside [-2, 2] m"},
      {"  z_m: 0.0", "  z_m: 35.0", "'extrinsic.z_m' at line 7 is 35.0, outside [-2, 2] m: metres"},
      {"  offset_deg: 0.0",
       "  offset_deg: 720",
       "'motor.offset_deg' at line 10 is 720, outside [-360, 360] deg"},
      {"  time_offset_s: 0.0",
       "  time_offset_s: 12.5",
       "'motor.time_offset_s' at line 11 is 12.5, outside [-1, 1] s: seconds, not milliseconds?"},
  };
  for (const Case& c : cases) {
    const std::string m = ParseError(Example(c.from, c.to), ErrorCode::kInvalidInput);
    EXPECT_EQ(m.rfind(std::string("rig.yaml: ") + c.expected, 0), 0u) << m;
  }
  // The bounds themselves are in range.
  const Rig edge = ParseRig(
      "extrinsic: {roll_deg: -180, pitch_deg: 180, yaw_deg: 360, x_m: 2, y_m: -2, z_m: 2}\n"
      "motor: {sign: 1, units: deg, offset_deg: -360, time_offset_s: 1}\n");
  EXPECT_DOUBLE_EQ(edge.extrinsic.roll_rad, -kPi);
  EXPECT_EQ(edge.extrinsic.translation.y(), -2.0);
  EXPECT_EQ(edge.motor.time_offset_s, 1.0);
  std::string m =
      ParseError(Example("  roll_deg: 0.0", "  roll_deg: .nan"), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'extrinsic.roll_deg' at line 2 must be finite")) << m;
  m = ParseError(Example("  time_offset_s: 0.0", "  time_offset_s: -.inf"),
                 ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'motor.time_offset_s' at line 11 must be finite")) << m;
}

TEST(RigYaml, ErrorsFromAFileNameTheFileTheKeyAndTheLine) {
  const std::string path = TempPath("bad_line.yaml");
  std::ofstream(path) << Example("  y_m: 0.0", "  y_m: 150");
  std::string m = ErrorOf([&] { ReadRig(path); }, ErrorCode::kInvalidInput);
  EXPECT_EQ(m.rfind(path + ": 'extrinsic.y_m' at line 6 is 150", 0), 0u) << m;
  std::ofstream(path) << Example("  offset_deg: 0.0", "  offset_deg: zero");
  m = ErrorOf([&] { ReadRig(path); }, ErrorCode::kParse);
  EXPECT_EQ(m.rfind(path + ": wrong type for 'motor.offset_deg' at line 10: expected a number", 0),
            0u)
      << m;
  std::ofstream(path) << Example("  units: rad          # rad | deg | counts\n", "");
  m = ErrorOf([&] { ReadRig(path); }, ErrorCode::kInvalidInput);
  EXPECT_EQ(m.rfind(path + ": 'motor.units' is missing: write rad, deg or counts", 0), 0u) << m;
  std::remove(path.c_str());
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
  r.uncertainty.parameters = {
      Parameter::kRoll, Parameter::kPitch, Parameter::kX, Parameter::kY, Parameter::kTimeOffset};
  r.uncertainty.stddev = {0.01, 0.02, 0.001, 0.002, 1e-5};
  r.uncertainty.verdict = {ParameterVerdict::kOk,
                           ParameterVerdict::kOk,
                           ParameterVerdict::kWeak,
                           ParameterVerdict::kOk,
                           ParameterVerdict::kUnconstrained};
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
  std::string m = ParseError(WithMotor("\n  sign: 2\n  units: rad"), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'motor.sign' at line 3 must be 1 or -1, got 2")) << m;
  m = ParseError(WithMotor("{units: radians, sign: 1}"), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'motor.units' at line 2 must be rad, deg or counts, got 'radians'")) << m;
  m = ParseError(WithMotor("{units: rad, sign: 1, counts_per_rev: -4}"), ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'motor.counts_per_rev' at line 2 must be >= 0")) << m;
}

TEST(RigYaml, StreamSettings) {
  const Rig rig =
      ParseRig(kExtrinsicLine +
               "motor: {units: rad, sign: 1, topic: /rotorpos, stamp: receive, joint: m}\n" +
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
  const Rig defaults = ParseRig(kExample);
  EXPECT_EQ(defaults.motor_stream.stamp, StampSource::kAuto);
  EXPECT_EQ(defaults.lidar.livox_time_base, LivoxTimeBase::kHeader);
  EXPECT_TRUE(defaults.lidar.topic.empty());
  const std::string motor = WithMotor("{units: rad, sign: 1}");
  std::string m =
      ParseError(WithMotor("{units: rad, sign: 1, stamp: bag}"), ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("motor.stamp"), std::string::npos) << m;
  EXPECT_NE(m.find("auto, header or receive"), std::string::npos) << m;
  m = ParseError(motor + "lidar: {time_unit: sec}\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("lidar.time_unit"), std::string::npos) << m;
  m = ParseError(motor + "lidar: {livox_time_base: 1}\n", ErrorCode::kInvalidInput);
  EXPECT_NE(m.find("header or timebase"), std::string::npos) << m;
  m = ParseError(motor + "lidar: [1]\n", ErrorCode::kParse);
  EXPECT_TRUE(Has(m, "wrong type for 'lidar' at line 3: expected a map")) << m;
  m = ParseError(motor + "lidar: {topic: [a, b]}\n", ErrorCode::kParse);
  EXPECT_TRUE(Has(m, "wrong type for 'lidar.topic' at line 3: expected a string, got a list")) << m;
}

TEST(RigYaml, RejectsWrongTypes) {
  std::string m = ParseError(Example("  pitch_deg: -60.0", "  pitch_deg: abc"), ErrorCode::kParse);
  EXPECT_TRUE(
      Has(m, "wrong type for 'extrinsic.pitch_deg' at line 3: expected a number, got 'abc'"))
      << m;
  m = ParseError(Example("  x_m: 0.0", "  x_m: [1]"), ErrorCode::kParse);
  EXPECT_TRUE(Has(m, "wrong type for 'extrinsic.x_m' at line 5: expected a number, got a list"))
      << m;
  m = ParseError(Example("  roll_deg: 0.0", "  roll_deg:"), ErrorCode::kParse);
  EXPECT_TRUE(Has(m, "'extrinsic.roll_deg' at line 2: expected a number, got nothing")) << m;
  m = ParseError(Example("  sign: 1 ", "  sign: plus "), ErrorCode::kParse);
  EXPECT_TRUE(Has(m, "wrong type for 'motor.sign' at line 9")) << m;
  m = ParseError(Example("  time_offset_s: 0.0", "  time_offset_s: {a: 1}"), ErrorCode::kParse);
  EXPECT_TRUE(
      Has(m, "wrong type for 'motor.time_offset_s' at line 11: expected a number, got a map"))
      << m;
  m = ParseError(Example("  units: rad", "  units: [rad]"), ErrorCode::kParse);
  EXPECT_TRUE(Has(m, "wrong type for 'motor.units' at line 12")) << m;
  m = ParseError(Example("  counts_per_rev: 0", "  counts_per_rev: 4096.5"), ErrorCode::kParse);
  EXPECT_TRUE(Has(m, "wrong type for 'motor.counts_per_rev' at line 13: expected an integer")) << m;
  m = ParseError(kExtrinsicLine + "motor: [1, 2]\n", ErrorCode::kParse);
  EXPECT_TRUE(Has(m, "wrong type for 'motor' at line 2: expected a map, got a list")) << m;
  m = ParseError("extrinsic: 1\n", ErrorCode::kParse);
  EXPECT_TRUE(Has(m, "wrong type for 'extrinsic' at line 1")) << m;
  ParseError("extrinsic: {x_m: 1\n", ErrorCode::kParse);
  ParseError("- extrinsic\n", ErrorCode::kParse);
}

TEST(RigYaml, MissingExtrinsicAndMissingFile) {
  std::string m = ParseError("motor: {sign: 1, units: rad}\n", ErrorCode::kInvalidInput);
  EXPECT_EQ(m.rfind("rig.yaml: 'extrinsic' is missing: write ", 0), 0u) << m;
  EXPECT_TRUE(Has(m, "roll_deg")) << m;
  m = ParseError("", ErrorCode::kInvalidInput);
  EXPECT_TRUE(Has(m, "'extrinsic' is missing")) << m;
  m = ErrorOf([] { ReadRig("/nonexistent/limo/rig.yaml"); }, ErrorCode::kIo);
  EXPECT_NE(m.find("/nonexistent/limo/rig.yaml"), std::string::npos) << m;
  ErrorOf([] { WriteRig("/nonexistent/limo/rig.yaml", Rig{}); }, ErrorCode::kIo);
  ErrorOf([] { WriteResult("/nonexistent/limo/result.yaml", {}, {}); }, ErrorCode::kIo);
}

// A result whose rig part is incomplete is refused like a rig; its other sections are not rig
// sections (calibration.initial and the pass estimates carry only some keys).
TEST(ResultYaml, TheRigPartFollowsTheRigRules) {
  const std::string path = TempPath("partial_result.yaml");
  const CalibrationResult result = SampleResult();
  WriteResult(path, result, MakeVanillaConfig());
  const CalibrationResult back = ReadResult(path);
  ExpectSameRig(back.rig, result.rig);
  ASSERT_EQ(back.passes.size(), 2u);
  EXPECT_DOUBLE_EQ(back.passes[0].estimate.pitch_rad, result.passes[0].estimate.pitch_rad);
  EXPECT_DOUBLE_EQ(back.initial.extrinsic.pitch_rad, result.initial.extrinsic.pitch_rad);
  std::ofstream(path) << "extrinsic: {roll_deg: 1, x_m: 0.5}\nmotor: {sign: 1, units: rad}\n"
                         "calibration: {converged: true}\n";
  const std::string m = ErrorOf([&] { ReadResult(path); }, ErrorCode::kInvalidInput);
  EXPECT_EQ(m.rfind(path + ": 'extrinsic.pitch_deg', 'extrinsic.yaw_deg', 'extrinsic.y_m' and", 0),
            0u)
      << m;
  std::remove(path.c_str());
}

std::string FileText(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// The writer and ReadResult walk the same tables: what is read back writes the same file again
// (the covariance is not written, normals come back at their bins' centres and the starts' runs
// rounded to 1e-9 deg and m).
TEST(ResultYaml, WhatIsReadBackWritesTheSameFile) {
  CalibrationResult r = SampleResult();
  r.rig.motor.offset_rad = kPi / 4.0;  // 0.3 rad has no degrees that read back exactly
  r.initial.motor.time_offset_s = -0.002;
  r.dropped_crop = 7;
  r.kernels = 300;
  r.runtime_s = 2.5;
  r.verdict = Verdict::kWeak;
  r.hints = {"add a wall facing x", "a \"quoted\" hint"};
  r.uncertainty.sensitivity = {0.5, 0.25, 1e-3, 2e-3, 7.0};
  r.starts.total = 2;
  r.starts.agreed = 1;
  r.starts.chosen = 1;
  r.starts.begin = {r.initial.extrinsic, r.rig.extrinsic};
  r.starts.end = {r.rig.extrinsic, r.initial.extrinsic};
  r.starts.cost = {0.125, std::nan("")};
  r.passes[1].iteration_costs = {3.0, 2.0, 1.5};
  r.passes[1].points = 5000;
  r.diagnostics.kernels = 12;
  r.diagnostics.normals_before = {{0.0f, 0.0f, 1.0f}, {0.6f, 0.0f, 0.8f}, {0.0f, -1.0f, 0.0f}};
  r.diagnostics.normals_after = {{0.6f, 0.0f, 0.8f}};
  const CalibrationConfig config = MakeVanillaConfig();
  const std::string a = TempPath("again_a.yaml"), b = TempPath("again_b.yaml");
  WriteResult(a, r, config);
  const CalibrationResult back = ReadResult(a);
  WriteResult(b, back, config);
  EXPECT_EQ(FileText(b), FileText(a));

  EXPECT_EQ(back.initial.motor.time_offset_s, -0.002);
  EXPECT_EQ(back.dropped_crop, 7u);
  EXPECT_EQ(back.runtime_s, 2.5);
  EXPECT_EQ(back.verdict, Verdict::kWeak);
  EXPECT_EQ(back.hints, r.hints);
  EXPECT_EQ(back.time_offset_note, r.time_offset_note);
  ASSERT_EQ(back.timings.size(), 2u);
  EXPECT_EQ(back.timings[1].name, "solve");
  EXPECT_EQ(back.timings[1].seconds, 1.25);
  EXPECT_EQ(back.uncertainty.parameters, r.uncertainty.parameters);
  EXPECT_EQ(back.uncertainty.verdict, r.uncertainty.verdict);
  EXPECT_EQ(back.uncertainty.sensitivity, r.uncertainty.sensitivity);
  EXPECT_EQ(back.uncertainty.information_eigenvalues, r.uncertainty.information_eigenvalues);
  EXPECT_EQ(back.uncertainty.condition_number, 1e9);
  ASSERT_EQ(back.starts.cost.size(), 2u);
  EXPECT_EQ(back.starts.cost[0], 0.125);
  EXPECT_TRUE(std::isnan(back.starts.cost[1]));
  EXPECT_NEAR(back.starts.begin[1].pitch_rad, r.rig.extrinsic.pitch_rad, 1e-9);
  EXPECT_NEAR(back.starts.end[0].translation.y(), -1e-7, 1e-9);
  EXPECT_EQ(back.passes[1].iteration_costs, r.passes[1].iteration_costs);
  EXPECT_EQ(back.passes[1].points, 5000u);
  EXPECT_EQ(back.passes[1].time_offset_s, 0.004);
  EXPECT_EQ(back.diagnostics.kernels, 12u);
  EXPECT_EQ(back.diagnostics.normals_before.size(), 3u);
  EXPECT_EQ(back.warnings, r.warnings);
  std::remove(a.c_str());
  std::remove(b.c_str());
}

// Names are read back into enums: an unknown one is a parse error naming the key and the line,
// and so is a section or list of the wrong kind.
TEST(ResultYaml, UnknownNamesAndWrongKindsNameTheKey) {
  const std::string path = TempPath("names.yaml");
  const auto error = [&](const std::string& calibration) {
    std::ofstream(path) << WithMotor("{sign: 1, units: rad}") << "calibration:\n" << calibration;
    return ErrorOf([&] { ReadResult(path); }, ErrorCode::kParse);
  };
  std::string m = error("  verdict: fine\n");
  EXPECT_TRUE(Has(m, "calibration.verdict: unknown value 'fine' at line 4")) << m;
  m = error("  uncertainty:\n    stddev: {roll_deg: 0.1, yaw_deg: 0.2}\n");
  EXPECT_TRUE(Has(m, "calibration.uncertainty.stddev key: unknown value 'yaw_deg' at line 5")) << m;
  m = error("  uncertainty:\n    verdict: {roll_deg: so-so}\n");
  EXPECT_TRUE(Has(m, "calibration.uncertainty.verdict: unknown value 'so-so' at line 5")) << m;
  m = error("  starts: 3\n");
  EXPECT_TRUE(Has(m, "wrong type for 'calibration.starts' at line 4: expected a map, got '3'"))
      << m;
  m = error("  passes: {level: 1}\n");
  EXPECT_TRUE(Has(m, "wrong type for 'calibration.passes' at line 4: expected a list, got a map"))
      << m;
  m = error("  passes: [7]\n");
  EXPECT_TRUE(Has(m, "wrong type for 'calibration.passes[0]' at line 4: expected a map")) << m;
  m = error("  starts:\n    runs: [{begin: [1, 2, 3]}]\n");
  EXPECT_TRUE(Has(m, "'calibration.starts.runs[0].begin': expected [roll_deg, pitch_deg, x_m"))
      << m;
  std::remove(path.c_str());
}

#ifdef LIMO_CLI
// The CLI: `limo simulate` writes complete rigs, and `limo calibrate` with a rig that lacks
// motor.units stops with exit code 6 (invalid input data) and names the key and the file.
TEST(RigYamlCli, CalibrateWithoutMotorUnitsNamesTheKey) {
  namespace fs = std::filesystem;
  const fs::path dir = fs::path(testing::TempDir()) / "limo_rig_io_cli";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string limo = LIMO_CLI, out = (dir / "sim").string();
  test::CliResult r =
      test::RunShell(limo + " simulate -q --points 20000 --out " + out, dir.string());
  ASSERT_EQ(r.code, 0) << r.err;
  // Both rigs the simulator writes read back: every required key is written.
  EXPECT_NO_THROW(ReadRig(out + "/truth.yaml"));
  EXPECT_NO_THROW(ReadRig(out + "/initial.yaml"));
  std::string text = test::Slurp(out + "/initial.yaml");
  const std::size_t at = text.find("  units:");
  ASSERT_NE(at, std::string::npos) << text;
  text.erase(at, text.find('\n', at) + 1 - at);
  const std::string rig = (dir / "rig.yaml").string();
  std::ofstream(rig) << text;
  r = test::RunShell(limo + " calibrate --points " + out + "/scan.pcd --encoder " + out +
                         "/encoder.csv --rig " + rig,
                     dir.string());
  EXPECT_EQ(r.code, 6) << r.err;  // README "Exit codes": unusable data (ErrorCode::kInvalidInput)
  EXPECT_TRUE(Has(r.err, rig + ": 'motor.units' is missing: write rad, deg or counts")) << r.err;
  fs::remove_all(dir);
}
#endif

}  // namespace
}  // namespace limo
