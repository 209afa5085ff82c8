// SPDX-License-Identifier: Apache-2.0
// Well-formed but wrong input: a clear error that names the problem, never a silent wrong
// answer (units mixed up, encoder gaps, broken points, unwritable output).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <functional>
#include <string>

#include "limo/core/error.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;

const Simulation& Sim() {
  static const Simulation s = [] {
    SimulationConfig sc;
    sc.num_points = 200000;
    sc.point_rate_hz = 80000;  // 2.5 s, one turn
    return Simulate(sc);
  }();
  return s;
}

std::string ErrorOf(const std::function<void()>& f, ErrorCode code) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no limo::Error";
  return "";
}

void ExpectMentions(const std::string& message, const std::string& text) {
  EXPECT_NE(message.find(text), std::string::npos) << message;
}

TEST(BadInput, DegreesDeclaredAsRadians) {
  const Simulation& s = Sim();
  EncoderSamples deg = s.encoder;
  for (double& a : deg.angles) a *= 180.0 / M_PI;  // recorded in degrees, rig says rad
  const std::string m = ErrorOf([&] { Calibrate(s.scan, deg, s.initial, CalibrationConfig{}); },
                                ErrorCode::kInvalidInput);
  ExpectMentions(m, "degrees declared as radians");
}

TEST(BadInput, NanosecondsReadAsSeconds) {
  const Simulation& s = Sim();
  EncoderSamples ns = s.encoder;
  for (double& t : ns.times) t *= 1e9;
  std::string m = ErrorOf([&] { Calibrate(s.scan, ns, s.initial, CalibrationConfig{}); },
                          ErrorCode::kInvalidInput);
  ExpectMentions(m, "encoder times look like nanoseconds");
  Scan ms = s.scan;
  for (double& t : ms.times) t *= 1e3;
  m = ErrorOf([&] { Calibrate(ms, s.encoder, s.initial, CalibrationConfig{}); },
              ErrorCode::kInvalidInput);
  ExpectMentions(m, "point times look like milliseconds");
}

TEST(BadInput, EncoderGapsLongerThanTheLimit) {
  const Simulation& s = Sim();
  EncoderSamples gappy;
  const double t0 = s.encoder.times.front();
  for (std::size_t k = 0; k < s.encoder.size(); ++k) {
    const double t = s.encoder.times[k] - t0;
    if (t > 1.0 && t < 1.4) continue;  // 0.4 s without samples
    gappy.times.push_back(s.encoder.times[k]);
    gappy.angles.push_back(s.encoder.angles[k]);
  }
  const std::string m = ErrorOf([&] { Calibrate(s.scan, gappy, s.initial, CalibrationConfig{}); },
                                ErrorCode::kInvalidInput);
  ExpectMentions(m, "the encoder has gaps");
  ExpectMentions(m, "max_encoder_gap_s");
  // a limit above the gap accepts it
  CalibrationConfig c;
  c.preprocess.max_encoder_gap_s = 0.5;
  EXPECT_NO_THROW(Calibrate(s.scan, gappy, s.initial, c));
}

TEST(BadInput, EncoderThatIsEmptyOrHasOneRowOrGoesBack) {
  const Simulation& s = Sim();
  EncoderSamples one;
  one.times = {s.encoder.times.front()};
  one.angles = {0.0};
  ErrorOf([&] { Calibrate(s.scan, one, s.initial, CalibrationConfig{}); },
          ErrorCode::kInvalidInput);
  ErrorOf([&] { Calibrate(s.scan, EncoderSamples{}, s.initial, CalibrationConfig{}); },
          ErrorCode::kInvalidInput);
  EncoderSamples back = s.encoder;
  std::swap(back.times[10], back.times[11]);
  ErrorOf([&] { Calibrate(s.scan, back, s.initial, CalibrationConfig{}); },
          ErrorCode::kInvalidInput);
  EncoderSamples dup = s.encoder;
  dup.times[11] = dup.times[10];
  ErrorOf([&] { Calibrate(s.scan, dup, s.initial, CalibrationConfig{}); },
          ErrorCode::kInvalidInput);
}

TEST(BadInput, MostlyNaNPointsAndAllZeroPoints) {
  const Simulation& s = Sim();
  const fs::path dir = fs::path(::testing::TempDir()) / "limo_bad_input";
  fs::create_directories(dir);
  Scan broken = s.scan;
  broken.points.resize(10000);
  broken.times.resize(10000);
  broken.intensity.resize(10000);
  for (std::size_t i = 0; i < 6000; ++i) broken.points[i].x() = std::nan("");
  const std::string path = (dir / "nan.pcd").string();
  WritePointCloud(path, broken, CloudFormat::kPcdBinary);
  const std::string m = ErrorOf([&] { ReadPointCloud(path); }, ErrorCode::kInvalidInput);
  ExpectMentions(m, "6000 of 10000 points");
  // a few NaN are dropped and counted, not fatal
  for (std::size_t i = 1000; i < 6000; ++i) broken.points[i].x() = 1.0;
  WritePointCloud(path, broken, CloudFormat::kPcdBinary);
  PointReadInfo info;
  EXPECT_EQ(ReadPointCloud(path, {}, &info).size(), 9000u);
  EXPECT_EQ(info.dropped_nonfinite, 1000u);
  // every point a no-return zero: no scan left
  Scan zeros = broken;
  for (auto& p : zeros.points) p.setZero();
  WritePointCloud(path, zeros, CloudFormat::kPcdBinary);
  const Scan empty = ReadPointCloud(path);
  EXPECT_EQ(empty.size(), 0u);
  ExpectMentions(ErrorOf([&] { Calibrate(empty, s.encoder, s.initial, CalibrationConfig{}); },
                         ErrorCode::kInvalidInput),
                 "no points");
}

TEST(BadInput, UnwritableOutputLeavesNothingBehind) {
  const Simulation& s = Sim();
  const fs::path dir = fs::path(::testing::TempDir()) / "limo_bad_input_out";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string missing_dir = (dir / "no" / "such" / "result.yaml").string();
  ErrorOf([&] { WriteRig(missing_dir, s.initial); }, ErrorCode::kIo);
  // a directory where the file should go
  fs::create_directories(dir / "taken.yaml");
  ErrorOf([&] { WriteRig((dir / "taken.yaml").string(), s.initial); }, ErrorCode::kIo);
  ErrorOf([&] { WritePointCloud((dir / "taken.yaml").string(), s.scan, CloudFormat::kPcdBinary); },
          ErrorCode::kIo);
  std::size_t entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    ++entries;
    EXPECT_EQ(e.path().filename(), "taken.yaml") << "left behind: " << e.path();
  }
  EXPECT_EQ(entries, 1u);
}

}  // namespace
}  // namespace limo
