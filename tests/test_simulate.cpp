// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Tests of the ground-truth simulator: the beam table, determinism, timing, the encoder stream,
// and that the simulated points obey the library's model exactly (zero noise: every point mapped
// with the true rig lies on a scene surface).

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <numeric>
#include <string>
#include <tuple>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/sim/simulate.hpp"
#include "sim/internal.hpp"

namespace limo {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;
/// [m] noise-free points mapped with the truth lie this close to a surface (what remains is
/// the 2^24-count encoder quantisation and float rounding, ~1e-6 m).
constexpr double kOnSurfaceM = 1e-4;
const std::string kDataDir = LIMO_DATA_DIR;
const std::string kBeamTable = kDataDir + "/livox/mid360_first10000.csv";
const std::string kRealScan = kDataDir + "/real/pjlab_factory_room_pandar64_1.pcd";

/// @brief A noise-free config: no range/angle noise, outliers or vibration; fine encoder.
SimulationConfig CleanConfig(SceneKind scene, std::size_t n) {
  SimulationConfig c;
  c.scene = scene;
  c.num_points = n;
  c.range_noise_m = 0.0;
  c.angular_noise_deg = 0.0;
  c.outlier_fraction = 0.0;
  c.vibration_deg = 0.0;
  c.vibration_m = 0.0;
  c.encoder_counts_per_rev = std::int64_t{1} << 24;
  c.encoder_rate_hz = 2000.0;
  c.real_scan_path = kRealScan;
  return c;
}

/// @brief theta(t) from raw encoder samples exactly as the library specifies: raw -> radians,
/// unwrapped, sign and offset applied, linear interpolation in time.
class EncoderLookup {
 public:
  EncoderLookup(const EncoderSamples& e, const MotorModel& m) : times_(e.times) {
    double prev = 0.0, turns = 0.0;
    for (std::size_t k = 0; k < e.size(); ++k) {
      const double rad = m.ToRadians(e.angles[k]);
      if (k > 0 && rad - prev > kPi) turns -= 2.0 * kPi;
      if (k > 0 && rad - prev < -kPi) turns += 2.0 * kPi;
      prev = rad;
      theta_.push_back(m.sign * (rad + turns) + m.offset_rad);
    }
  }
  bool Covers(double t) const { return t >= times_.front() && t <= times_.back(); }
  double Theta(double t) const {
    const auto it = std::upper_bound(times_.begin(), times_.end(), t);
    const std::size_t k = std::clamp<std::size_t>(it - times_.begin(), 1, times_.size() - 1);
    const double w = (t - times_[k - 1]) / (times_[k] - times_[k - 1]);
    return theta_[k - 1] + w * (theta_[k] - theta_[k - 1]);
  }

 private:
  std::vector<double> times_, theta_;
};

/// @brief p_B of point i with a rig, looking the encoder up at t + rig.motor.time_offset_s.
Eigen::Vector3d MapPoint(const Simulation& s,
                         const Rig& rig,
                         const EncoderLookup& enc,
                         std::size_t i) {
  const double theta = enc.Theta(s.scan.times[i] + rig.motor.time_offset_s);
  return RotZ(theta) * (rig.extrinsic.Rotation() * s.scan.points[i] + rig.extrinsic.translation);
}

/// @brief Distances to the scene surfaces of every `stride`-th point mapped with `rig`.
std::vector<double> SurfaceDistances(const Simulation& s,
                                     const detail::Scene& scene,
                                     const Rig& rig,
                                     std::size_t stride) {
  const EncoderLookup enc(s.encoder, s.truth.motor);
  std::vector<double> d;
  for (std::size_t i = 0; i < s.scan.size(); i += stride)
    d.push_back(scene.Distance(MapPoint(s, rig, enc, i)));
  return d;
}

double Mean(const std::vector<double>& v) {
  return std::accumulate(v.begin(), v.end(), 0.0) / static_cast<double>(v.size());
}

double Quantile(std::vector<double> v, double q) {
  std::sort(v.begin(), v.end());
  return v[static_cast<std::size_t>(q * static_cast<double>(v.size() - 1))];
}

void ExpectSameSimulation(const Simulation& a, const Simulation& b) {
  ASSERT_EQ(a.scan.size(), b.scan.size());
  EXPECT_TRUE(a.scan.points == b.scan.points);
  EXPECT_TRUE(a.scan.times == b.scan.times);
  EXPECT_TRUE(a.scan.intensity == b.scan.intensity);
  EXPECT_TRUE(a.encoder.times == b.encoder.times);
  EXPECT_TRUE(a.encoder.angles == b.encoder.angles);
  EXPECT_EQ(a.truth.extrinsic.roll_rad, b.truth.extrinsic.roll_rad);
  EXPECT_EQ(a.truth.extrinsic.pitch_rad, b.truth.extrinsic.pitch_rad);
  EXPECT_TRUE(a.truth.extrinsic.translation == b.truth.extrinsic.translation);
}

std::string WriteTempFile(const std::string& name, const std::string& text) {
  const std::string path = ::testing::TempDir() + name;
  std::ofstream(path) << text;
  return path;
}

ErrorCode CodeOf(const SimulationConfig& c) {
  try {
    Simulate(c);
  } catch (const Error& e) {
    return e.code();
  }
  return static_cast<ErrorCode>(0);
}

// ----- Beam table and firing pattern -----

TEST(BeamTable, LoadsTheDocumentedRows) {
  const std::vector<detail::BeamRow> rows = detail::ReadBeamTable(kBeamTable);
  ASSERT_EQ(rows.size(), 10000u);
  EXPECT_EQ(rows.front().index, 1);
  EXPECT_DOUBLE_EQ(rows.front().azimuth_deg, 268.99);
  EXPECT_DOUBLE_EQ(rows.front().zenith_deg, 37.838);
  EXPECT_EQ(rows.back().index, 10000);
  EXPECT_DOUBLE_EQ(rows.back().azimuth_deg, 225.98);
  EXPECT_DOUBLE_EQ(rows.back().zenith_deg, 96.3749);
}

TEST(BeamTable, MissingFileIsIoError) {
  try {
    detail::ReadBeamTable(kDataDir + "/livox/no_such_table.csv");
    FAIL() << "expected limo::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kIo);
  }
}

TEST(BeamTable, GarbledFilesAreParseErrors) {
  const std::string header = "Time/s,Azimuth/deg,Zenith/deg\n";
  for (const std::string& text : {header,
                                  header + "1,10.0,45.0\n2,abc,45.0\n",
                                  header + "1,10.0,45.0\n3,11.0,45.0\n",
                                  header + "1,10.0\n",
                                  header + "1,10.0,200.0\n",
                                  std::string("")}) {
    const std::string path = WriteTempFile("garbled_beams.csv", text);
    try {
      detail::ReadBeamTable(path);
      ADD_FAILURE() << "no error for:\n" << text;
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kParse) << text;
    }
  }
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 100);
  c.beam_table_path = WriteTempFile("garbled_beams.csv", header + "1,x,y\n");
  EXPECT_EQ(CodeOf(c), ErrorCode::kParse);
  c.beam_table_path = kDataDir + "/livox/no_such_table.csv";
  EXPECT_EQ(CodeOf(c), ErrorCode::kIo);
}

TEST(FiringPattern, ReplaysTurnAboutTheLidarZAxis) {
  const auto rows = detail::ReadBeamTable(kBeamTable);
  constexpr double kStepDeg = 137.50776;
  const detail::FiringPattern pattern(rows, 200000.0, kStepDeg);
  const double az0 = rows[0].azimuth_deg * kDeg, zen0 = rows[0].zenith_deg * kDeg;
  const Eigen::Vector3d d0 = pattern.Direction(0);
  EXPECT_NEAR(d0.x(), std::sin(zen0) * std::cos(az0), 1e-12);
  EXPECT_NEAR(d0.y(), std::sin(zen0) * std::sin(az0), 1e-12);
  EXPECT_NEAR(d0.z(), std::cos(zen0), 1e-12);
  for (const std::uint64_t i : {0ull, 17ull, 9999ull}) {
    for (const std::uint64_t k : {1ull, 2ull, 7ull}) {
      const Eigen::Vector3d expected = RotZ(k * kStepDeg * kDeg) * pattern.Direction(i);
      EXPECT_LT((pattern.Direction(i + k * 10000) - expected).norm(), 1e-9);
    }
  }
  EXPECT_DOUBLE_EQ(pattern.Time(200000), 1.0);
  EXPECT_GT((pattern.Direction(10000) - pattern.Direction(0)).norm(), 0.1);  // not repeating
}

// ----- Determinism and sizes -----

TEST(Simulate, IsDeterministicPerSeed) {
  SimulationConfig c;  // default noise, vibration, outliers
  c.num_points = 60000;
  const Simulation a = Simulate(c), b = Simulate(c);
  ExpectSameSimulation(a, b);
  c.seed = 2;
  const Simulation d = Simulate(c);
  ASSERT_EQ(d.scan.size(), a.scan.size());
  EXPECT_FALSE(d.scan.points == a.scan.points);
  EXPECT_NE(d.truth.extrinsic.pitch_rad, a.truth.extrinsic.pitch_rad);
}

TEST(Simulate, DoesNotDependOnTheThreadCount) {
  SimulationConfig c;
  c.scene = SceneKind::kTrees;  // volumetric crowns use per-ray random draws too
  c.num_points = 60000;
  const Simulation parallel = Simulate(c);
  const tbb::global_control one_thread(tbb::global_control::max_allowed_parallelism, 1);
  ExpectSameSimulation(parallel, Simulate(c));
}

TEST(Simulate, ProducesExactlyNumPointsInFiringOrder) {
  for (const SceneKind k : {SceneKind::kRoom, SceneKind::kTrees}) {
    SimulationConfig c = CleanConfig(k, 50001);
    const Simulation s = Simulate(c);
    ASSERT_EQ(s.scan.size(), c.num_points);
    ASSERT_EQ(s.scan.times.size(), c.num_points);
    ASSERT_EQ(s.scan.intensity.size(), c.num_points);
    EXPECT_GE(s.scan.times.front(), c.start_time_s);
    for (std::size_t i = 1; i < s.scan.size(); ++i) ASSERT_GT(s.scan.times[i], s.scan.times[i - 1]);
    const double span = s.scan.times.back() - s.scan.times.front();
    const double minimum = static_cast<double>(c.num_points - 1) / c.point_rate_hz;
    EXPECT_GE(span, minimum * (1.0 - 1e-6));
    EXPECT_LT(span, minimum * 3.0) << ToString(k);
    if (k == SceneKind::kTrees) {
      EXPECT_GT(span, minimum * 1.1);  // sky: firings without a return
    }
    for (std::size_t i = 0; i < s.scan.size(); i += 997) {
      const double firing = (s.scan.times[i] - c.start_time_s) * c.point_rate_hz;
      EXPECT_NEAR(firing, std::round(firing), 0.1);  // on the 5 us firing grid
      const double zenith = std::acos(s.scan.points[i].normalized().z()) / kDeg;
      EXPECT_GE(zenith, 37.8);  // the Mid-360 field of view (noise-free)
      EXPECT_LE(zenith, 97.2);
      EXPECT_GE(s.scan.intensity[i], 0.0f);
      EXPECT_LE(s.scan.intensity[i], 255.0f);
    }
  }
}

// ----- Truth -----

TEST(Simulate, TruthIsDrawnAroundNominalAndInitialIsNominal) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 1000);
  c.encoder_time_offset_s = 0.013;
  c.nominal.yaw_rad = 0.2;
  c.nominal.translation = {0.01, -0.02, 0.07};
  const Simulation s = Simulate(c);
  const Extrinsic& t = s.truth.extrinsic;
  EXPECT_LE(std::abs(t.roll_rad - c.nominal.roll_rad), c.max_angle_offset_deg * kDeg);
  EXPECT_LE(std::abs(t.pitch_rad - c.nominal.pitch_rad), c.max_angle_offset_deg * kDeg);
  EXPECT_NE(t.pitch_rad, c.nominal.pitch_rad);
  EXPECT_LE(std::abs(t.translation.x() - 0.01), c.max_translation_offset_m);
  EXPECT_LE(std::abs(t.translation.y() + 0.02), c.max_translation_offset_m);
  EXPECT_EQ(t.yaw_rad, c.nominal.yaw_rad);  // gauges stay nominal
  EXPECT_EQ(t.translation.z(), c.nominal.translation.z());
  EXPECT_EQ(s.truth.motor.time_offset_s, 0.013);
  EXPECT_EQ(s.initial.extrinsic.pitch_rad, c.nominal.pitch_rad);
  EXPECT_TRUE(s.initial.extrinsic.translation == c.nominal.translation);
  EXPECT_EQ(s.initial.motor.time_offset_s, 0.0);
  EXPECT_EQ(s.initial.motor.sign, s.truth.motor.sign);
}

// ----- Encoder -----

TEST(Encoder, CoversTheScanWithMargin) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 20000);
  c.encoder_time_offset_s = -0.03;
  const Simulation s = Simulate(c);
  const auto& e = s.encoder;
  ASSERT_EQ(e.times.size(), e.angles.size());
  ASSERT_GT(e.size(), 2u);
  for (std::size_t k = 1; k < e.size(); ++k) ASSERT_GT(e.times[k], e.times[k - 1]);
  const double offset = c.encoder_time_offset_s;
  EXPECT_LT(e.times.front(), s.scan.times.front() + offset - 0.05);
  EXPECT_GT(e.times.back(), s.scan.times.back() + offset + 0.05);
  EXPECT_LT(e.times.front(), s.scan.times.front());  // also without the offset
  EXPECT_GT(e.times.back(), s.scan.times.back());
  const double mean_period = (e.times.back() - e.times.front()) / static_cast<double>(e.size() - 1);
  EXPECT_NEAR(mean_period, 1.0 / c.encoder_rate_hz, 1e-6);
}

TEST(Encoder, RawValuesAreQuantisedAndWrap) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 50000);
  c.motor_speed_rad_s = 20.0;  // several turns in 0.25 s
  c.encoder_counts_per_rev = 4096;
  const double step = 2.0 * kPi / 4096.0;
  const Simulation s = Simulate(c);
  int wraps = 0;
  for (std::size_t k = 0; k < s.encoder.size(); ++k) {
    const double a = s.encoder.angles[k];
    ASSERT_GE(a, 0.0);
    ASSERT_LT(a, 2.0 * kPi);
    EXPECT_NEAR(a / step, std::round(a / step), 1e-6);
    if (k > 0 && a < s.encoder.angles[k - 1] - kPi) ++wraps;
  }
  EXPECT_GE(wraps, 2);

  c.motor.units = AngleUnits::kCounts;  // counts_per_rev 0: defaults to the quantisation
  const Simulation counts = Simulate(c);
  EXPECT_EQ(counts.truth.motor.counts_per_rev, 4096);
  for (const double a : counts.encoder.angles) {
    ASSERT_EQ(a, std::round(a));
    ASSERT_GE(a, 0.0);
    ASSERT_LT(a, 4096.0);
  }

  c.motor = MotorModel{};
  c.encoder_wraps = false;  // accumulating: no jumps
  const Simulation acc = Simulate(c);
  for (std::size_t k = 1; k < acc.encoder.size(); ++k)
    ASSERT_LT(std::abs(acc.encoder.angles[k] - acc.encoder.angles[k - 1]), 0.1);
  EXPECT_GT(acc.encoder.angles.back() - acc.encoder.angles.front(), 2.0 * 2.0 * kPi);
}

// ----- The model holds exactly: points lie on scene surfaces -----

TEST(Consistency, RoomPointsLieOnSurfacesOnlyWithTheTrueRig) {
  const SimulationConfig c = CleanConfig(SceneKind::kRoom, 100000);
  const Simulation s = Simulate(c);
  const detail::Scene scene = detail::BuildScene(c);
  const double p99 = Quantile(SurfaceDistances(s, scene, s.truth, 37), 0.99);
  EXPECT_LT(p99, kOnSurfaceM);
  Rig wrong = s.truth;
  wrong.extrinsic.pitch_rad += 1.0 * kDeg;
  const double wrong_median = Quantile(SurfaceDistances(s, scene, wrong, 37), 0.5);
  EXPECT_GT(wrong_median, 0.01);
  EXPECT_GT(wrong_median, 100.0 * p99);
}

TEST(Consistency, HoldsForEveryMotorModel) {
  struct Case {
    AngleUnits units;
    int sign;
    double offset_rad;
    bool wraps;
  };
  for (const Case& m : {Case{AngleUnits::kDeg, -1, 0.7, false},
                        Case{AngleUnits::kCounts, 1, -1.2, true},
                        Case{AngleUnits::kRad, -1, 2.5, true}}) {
    SimulationConfig c = CleanConfig(SceneKind::kRoom, 40000);
    c.motor.units = m.units;
    c.motor.sign = m.sign;
    c.motor.offset_rad = m.offset_rad;
    c.encoder_wraps = m.wraps;
    c.speed_ripple = 0.2;  // and a speed ripple
    c.motor_speed_rad_s = 6.0;
    const Simulation s = Simulate(c);
    const double p99 = Quantile(SurfaceDistances(s, detail::BuildScene(c), s.truth, 19), 0.99);
    EXPECT_LT(p99, kOnSurfaceM) << "units " << static_cast<int>(m.units) << " sign " << m.sign;
  }
}

TEST(Consistency, TimeOffsetIsAddedToPointTimesBeforeTheLookup) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 60000);
  c.encoder_time_offset_s = 0.02;
  const Simulation s = Simulate(c);
  ASSERT_DOUBLE_EQ(s.truth.motor.time_offset_s, 0.02);
  const detail::Scene scene = detail::BuildScene(c);
  const EncoderLookup enc(s.encoder, s.truth.motor);
  ASSERT_TRUE(enc.Covers(s.scan.times.front() + 0.02));
  ASSERT_TRUE(enc.Covers(s.scan.times.back() + 0.02));
  EXPECT_LT(Quantile(SurfaceDistances(s, scene, s.truth, 23), 0.99), kOnSurfaceM);
  Rig no_offset = s.truth;
  no_offset.motor.time_offset_s = 0.0;
  // A motor-angle error turns points about z: floor and ceiling points stay on their planes,
  // wall points leave theirs, so look at the upper quantiles.
  EXPECT_GT(Quantile(SurfaceDistances(s, scene, no_offset, 23), 0.9), 0.02);
}

TEST(Consistency, TreesAndPipesPointsLieOnSurfaces) {
  for (const SceneKind k : {SceneKind::kTrees, SceneKind::kPipes}) {
    const SimulationConfig c = CleanConfig(k, 60000);
    const Simulation s = Simulate(c);
    const double p99 = Quantile(SurfaceDistances(s, detail::BuildScene(c), s.truth, 29), 0.99);
    EXPECT_LT(p99, kOnSurfaceM) << ToString(k);
  }
}

// kReal needs limo::ReadPointCloud (binary_compressed PCD).
TEST(Consistency, RealScanSurfelPointsLieOnSurfaces) {
  const SimulationConfig c = CleanConfig(SceneKind::kReal, 40000);
  const Simulation s = Simulate(c);
  ASSERT_EQ(s.scan.size(), c.num_points);
  const detail::Scene scene = detail::BuildScene(c);
  EXPECT_GT(scene.primitives().size(), 1000u);
  EXPECT_LT(Quantile(SurfaceDistances(s, scene, s.truth, 97), 0.99), kOnSurfaceM);
}

// ----- Noise -----

/// @brief Measured minus true range of every `stride`-th point (true range by re-casting the
/// reported ray from the true pose; valid without angular noise and vibration).
std::vector<double> RangeResiduals(const Simulation& s,
                                   const detail::Scene& scene,
                                   std::size_t stride) {
  const EncoderLookup enc(s.encoder, s.truth.motor);
  const Eigen::Matrix3d R = s.truth.extrinsic.Rotation();
  std::vector<double> res;
  for (std::size_t i = 0; i < s.scan.size(); i += stride) {
    const Eigen::Matrix3d Rz = RotZ(enc.Theta(s.scan.times[i] + s.truth.motor.time_offset_s));
    const Eigen::Vector3d& p = s.scan.points[i];
    detail::Hit hit;
    if (!scene.Cast(
            Rz * s.truth.extrinsic.translation, Rz * R * p.normalized(), 0.1, 40.0, 0, &hit))
      continue;
    res.push_back(p.norm() - hit.range);
  }
  return res;
}

TEST(Noise, RangeNoiseAndOutliersMatchTheConfig) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 100000);
  c.range_noise_m = 0.02;
  c.outlier_fraction = 0.05;
  const Simulation s = Simulate(c);
  const std::vector<double> res = RangeResiduals(s, detail::BuildScene(c), 7);
  ASSERT_GT(res.size(), 10000u);
  std::vector<double> inliers, abs_dev;
  std::size_t far = 0;
  for (const double r : res) {
    if (std::abs(r) > 0.2)
      ++far;
    else
      inliers.push_back(r);
  }
  const double share = static_cast<double>(far) / static_cast<double>(res.size());
  EXPECT_GT(share, 0.035);  // most uniform outliers land far from the surface
  EXPECT_LT(share, 0.055);
  const double mean = std::accumulate(inliers.begin(), inliers.end(), 0.0) / inliers.size();
  double var = 0.0;
  for (const double r : inliers) var += (r - mean) * (r - mean);
  const double sigma = std::sqrt(var / static_cast<double>(inliers.size()));
  EXPECT_NEAR(mean, 0.0, 0.002);
  EXPECT_NEAR(sigma, 0.02, 0.002);
}

TEST(Noise, VibrationAndAngularNoiseSpreadThePoints) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 40000);
  const detail::Scene scene = detail::BuildScene(c);
  const Simulation clean = Simulate(c);
  const double clean_mean = Mean(SurfaceDistances(clean, scene, clean.truth, 13));
  EXPECT_LT(clean_mean, 0.001);
  c.vibration_deg = 0.1;  // ~ 7 mm at 4 m
  const Simulation vib = Simulate(c);
  EXPECT_GT(Mean(SurfaceDistances(vib, scene, vib.truth, 13)), clean_mean + 0.002);
  c.vibration_deg = 0.0;
  c.angular_noise_deg = 0.1;
  const Simulation ang = Simulate(c);
  EXPECT_GT(Mean(SurfaceDistances(ang, scene, ang.truth, 13)), clean_mean + 0.002);
}

// ----- Scenes -----

TEST(Scenes, DifferBetweenSeedsAndKeepTheSensorClear) {
  for (const SceneKind k : {SceneKind::kRoom, SceneKind::kTrees, SceneKind::kPipes}) {
    SimulationConfig c = CleanConfig(k, 1);
    const detail::Scene a = detail::BuildScene(c);
    c.seed = 99;
    const detail::Scene b = detail::BuildScene(c);
    EXPECT_FALSE(a.primitives().size() == b.primitives().size() &&
                 a.primitives()[0].center == b.primitives()[0].center)
        << ToString(k);
    for (const detail::Scene* s : {&a, &b}) {
      EXPECT_GT(s->Distance(Eigen::Vector3d::Zero()), 0.4) << ToString(k);  // floor ~0.6 m below
      detail::Hit down;
      ASSERT_TRUE(s->Cast(Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitZ(), 0.1, 40.0, 0, &down));
      EXPECT_GT(down.range, 0.45);
      EXPECT_LT(down.range, 0.85);
    }
  }
}

TEST(Scenes, VolumetricCrownsReturnInsideOrPassThrough) {
  detail::Scene s;
  detail::Primitive crown;
  crown.shape = detail::Shape::kVolume;
  crown.center = {10.0, 0.0, 0.0};
  crown.half = {2.0, 2.0, 2.0};
  crown.mean_free_path_m = 0.5f;
  crown.pass_probability = 0.2f;
  s.Add(crown);
  s.Build();
  int hits = 0;
  double depth = 0.0;
  constexpr int kRays = 20000;
  detail::Rng rng(7);
  for (int i = 0; i < kRays; ++i) {
    detail::Hit h;
    if (!s.Cast(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 0.1, 40.0, rng.Next(), &h))
      continue;
    ++hits;
    EXPECT_GE(h.range, 8.0);
    EXPECT_LE(h.range, 12.0);
    depth += h.range - 8.0;
  }
  // P(hit) = 0.8 * (1 - exp(-4 / 0.5)); mean depth ~ mean free path (truncated at 4 m).
  EXPECT_NEAR(hits / static_cast<double>(kRays), 0.8 * (1.0 - std::exp(-8.0)), 0.02);
  EXPECT_NEAR(depth / hits, 0.5, 0.03);
}

// ----- Room size, rough surfaces, least truth offsets -----

TEST(Scenes, RoomHasTheRequestedSize) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 1);
  // Default ranges: the floor (primitive 0, 5 m beyond the walls) and ceiling (primitive 1).
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    c.seed = seed;
    const detail::Scene s = detail::BuildScene(c);
    const detail::Primitive& floor = s.primitives()[0];
    EXPECT_GE(2.0 * (floor.half.x() - 5.0), 12.0);
    EXPECT_LE(2.0 * (floor.half.x() - 5.0), 25.0);
    EXPECT_GE(2.0 * (floor.half.y() - 5.0), 8.0);
    EXPECT_LE(2.0 * (floor.half.y() - 5.0), 15.0);
  }
  // A 30 x 20 x 8 m hall with the sensor at its centre: walls 10 and 15 m away.
  c.room_length_min_m = c.room_length_max_m = 30.0;
  c.room_width_min_m = c.room_width_max_m = 20.0;
  c.room_height_min_m = c.room_height_max_m = 8.0;
  c.room_sensor_offset_fraction = 0.0;
  const detail::Scene s = detail::BuildScene(c);
  const auto& prims = s.primitives();
  EXPECT_NEAR(prims[0].half.x(), 15.0 + 5.0, 1e-9);
  EXPECT_NEAR(prims[0].half.y(), 10.0 + 5.0, 1e-9);
  EXPECT_NEAR(prims[1].center.z() - prims[0].center.z(), 8.0, 1e-9);
  detail::Hit up, down;
  ASSERT_TRUE(s.Cast({0.0, 0.0, 0.0}, Eigen::Vector3d::UnitZ(), 0.1, 40.0, 0, &up));
  ASSERT_TRUE(s.Cast({0.0, 0.0, 0.0}, -Eigen::Vector3d::UnitZ(), 0.1, 40.0, 0, &down));
  EXPECT_NEAR(up.range + down.range, 8.0, 1e-9);
  // Wall distances: every full-height vertical rectangle (walls, door pieces, the corridor wall
  // behind the door) is at least 10 m away, the nearest exactly 10 m, and 15 m occurs.
  double nearest = 1e9;
  int at15 = 0;
  for (std::size_t k = 2; k < prims.size(); ++k) {
    const detail::Primitive& p = prims[k];
    if (p.shape != detail::Shape::kRect || std::abs(p.axes(2, 1)) < 0.5) continue;  // vertical
    if (std::abs(p.half.y() - 4.0) > 1e-9) continue;                                // full height
    const double d = std::abs(p.axes.col(2).dot(p.center));
    nearest = std::min(nearest, d);
    if (std::abs(d - 15.0) < 1e-9) ++at15;
  }
  EXPECT_NEAR(nearest, 10.0, 1e-9);
  EXPECT_GE(at15, 1);
  // And a simulation sees walls that far.
  c.num_points = 20000;
  const Simulation sim = Simulate(c);
  double farthest = 0.0;
  for (const auto& p : sim.scan.points) farthest = std::max(farthest, p.norm());
  EXPECT_GT(farthest, 15.0);
}

/// @brief Per point of a clean simulation (no noise, vibration or outliers): where the beam hit
/// the ideal surface (in B) and the rough surface's displacement along its normal there (from
/// the measured minus the ideal range; only where |cos(incidence)| > 0.3, below the floor).
struct RoughSample {
  Eigen::Vector3d at;
  double h = 0.0;
};
std::vector<RoughSample> RoughSamples(const Simulation& s, const detail::Scene& scene) {
  const EncoderLookup enc(s.encoder, s.truth.motor);
  const Eigen::Matrix3d R = s.truth.extrinsic.Rotation();
  std::vector<RoughSample> out;
  for (std::size_t i = 0; i < s.scan.size(); ++i) {
    const Eigen::Matrix3d Rz = RotZ(enc.Theta(s.scan.times[i] + s.truth.motor.time_offset_s));
    const Eigen::Vector3d& p = s.scan.points[i];
    const Eigen::Vector3d o = Rz * s.truth.extrinsic.translation, d = Rz * R * p.normalized();
    detail::Hit hit;
    if (!scene.Cast(o, d, 0.1, 40.0, 0, &hit)) continue;
    const double cos_inc = std::abs(hit.normal.dot(d));
    if (cos_inc < 0.3) continue;
    out.push_back({o + hit.range * d, -(p.norm() - hit.range) * cos_inc});
  }
  return out;
}

double Correlation(const std::vector<std::pair<double, double>>& pairs) {
  double ma = 0, mb = 0;
  for (const auto& [a, b] : pairs) ma += a, mb += b;
  ma /= pairs.size(), mb /= pairs.size();
  double sab = 0, saa = 0, sbb = 0;
  for (const auto& [a, b] : pairs) {
    sab += (a - ma) * (b - mb), saa += (a - ma) * (a - ma), sbb += (b - mb) * (b - mb);
  }
  return sab / std::sqrt(saa * sbb);
}

/// @brief Pairs of samples closer than `d` (neighbours in a hash of voxels of size d).
std::vector<std::pair<double, double>> NearPairs(const std::vector<RoughSample>& v, double d) {
  const auto key = [&](std::size_t i) {
    const Eigen::Vector3d q = (v[i].at / d).array().floor();
    return std::make_tuple(q.x(), q.y(), q.z());
  };
  std::vector<std::size_t> order(v.size());
  std::iota(order.begin(), order.end(), 0);
  std::sort(
      order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return key(a) < key(b); });
  std::vector<std::pair<double, double>> pairs;
  for (std::size_t k = 1; k < order.size(); ++k) {
    const RoughSample &a = v[order[k - 1]], &b = v[order[k]];
    if (key(order[k - 1]) == key(order[k]) && (a.at - b.at).norm() < d) pairs.push_back({a.h, b.h});
  }
  return pairs;
}

TEST(Roughness, IsCorrelatedOverItsLengthAndHasTheRequestedSigma) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 100000);
  c.surface_roughness_m = 0.01;
  c.surface_roughness_length_m = 0.1;
  const Simulation s = Simulate(c);
  const std::vector<RoughSample> v = RoughSamples(s, detail::BuildScene(c));
  ASSERT_GT(v.size(), 50000u);
  double sum2 = 0.0;
  for (const RoughSample& r : v) sum2 += r.h * r.h;
  EXPECT_NEAR(std::sqrt(sum2 / v.size()), 0.01, 0.0015);
  // Nearby returns (< 2 cm apart) agree; returns > 1 m apart do not.
  const std::vector<std::pair<double, double>> near = NearPairs(v, 0.02);
  std::vector<std::pair<double, double>> far;
  for (std::size_t i = 0; i + v.size() / 2 < v.size(); i += 3) {
    const RoughSample &a = v[i], &b = v[i + v.size() / 2];
    if ((a.at - b.at).norm() > 1.0) far.push_back({a.h, b.h});
  }
  ASSERT_GT(near.size(), 200u);
  ASSERT_GT(far.size(), 5000u);
  const double rms = std::sqrt(sum2 / v.size()), c_near = Correlation(near),
               c_far = Correlation(far);
  EXPECT_GT(c_near, 0.95);
  EXPECT_LT(std::abs(c_far), 0.2);
  // The measured values, in the XML report (--gtest_output=xml).
  RecordProperty("rms_mm", std::to_string(rms * 1e3));
  RecordProperty("near_pairs", std::to_string(near.size()));
  RecordProperty("near_correlation", std::to_string(c_near));
  RecordProperty("far_correlation", std::to_string(c_far));
  // Per-return noise would not correlate at all: the same scan with range noise instead.
  c.surface_roughness_m = 0.0;
  c.range_noise_m = 0.01;
  const Simulation n = Simulate(c);
  const std::vector<RoughSample> w = RoughSamples(n, detail::BuildScene(c));
  const std::vector<std::pair<double, double>> near_noise = NearPairs(w, 0.02);
  ASSERT_GT(near_noise.size(), 200u);
  EXPECT_LT(std::abs(Correlation(near_noise)), 0.3);
  RecordProperty("noise_near_correlation", std::to_string(Correlation(near_noise)));
}

TEST(Roughness, ChangesOnlyTheRanges) {
  SimulationConfig c;  // default noise, vibration, outliers
  c.num_points = 40000;
  const Simulation a = Simulate(c);
  c.surface_roughness_m = 0.005;
  const Simulation b = Simulate(c);
  ASSERT_EQ(a.scan.size(), b.scan.size());
  EXPECT_TRUE(a.scan.times == b.scan.times);
  EXPECT_TRUE(a.encoder.angles == b.encoder.angles);
  EXPECT_EQ(a.truth.extrinsic.roll_rad, b.truth.extrinsic.roll_rad);
  std::size_t moved = 0;
  for (std::size_t i = 0; i < a.scan.size(); ++i) {
    ASSERT_LT((a.scan.points[i].normalized() - b.scan.points[i].normalized()).norm(), 1e-9);
    if (a.scan.points[i] != b.scan.points[i]) ++moved;
  }
  EXPECT_GT(moved, a.scan.size() * 9 / 10);
  // The room-size fields at their defaults change nothing.
  c.surface_roughness_m = 0.0;
  c.room_length_min_m = 12.0, c.room_length_max_m = 25.0;
  c.room_sensor_offset_fraction = 0.7;
  ExpectSameSimulation(a, Simulate(c));
}

TEST(Simulate, LeastTruthOffsetsGiveMagnitudesInRangeWithBothSigns) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 1000);
  c.min_angle_offset_deg = 0.5, c.max_angle_offset_deg = 3.0;
  c.min_translation_offset_m = 0.005, c.max_translation_offset_m = 0.03;
  int negative = 0, positive = 0;
  for (std::uint64_t seed = 1; seed <= 12; ++seed) {
    c.seed = seed;
    const Extrinsic t = Simulate(c).truth.extrinsic;
    for (const double d : {t.roll_rad - c.nominal.roll_rad, t.pitch_rad - c.nominal.pitch_rad}) {
      EXPECT_GE(std::abs(d), 0.5 * kDeg - 1e-12);
      EXPECT_LE(std::abs(d), 3.0 * kDeg + 1e-12);
      (d < 0 ? negative : positive)++;
    }
    for (const double d : {t.translation.x(), t.translation.y()}) {
      EXPECT_GE(std::abs(d), 0.005 - 1e-12);
      EXPECT_LE(std::abs(d), 0.03 + 1e-12);
      (d < 0 ? negative : positive)++;
    }
  }
  EXPECT_GT(negative, 10);
  EXPECT_GT(positive, 10);
  // Exact corners: min = max.
  c.min_angle_offset_deg = c.max_angle_offset_deg = 10.0;
  c.min_translation_offset_m = c.max_translation_offset_m = 0.1;
  const Extrinsic t = Simulate(c).truth.extrinsic;
  EXPECT_NEAR(std::abs(t.roll_rad - c.nominal.roll_rad), 10.0 * kDeg, 1e-12);
  EXPECT_NEAR(std::abs(t.translation.y()), 0.1, 1e-12);
}

// ----- Configuration -----

TEST(Config, InvalidValuesThrowInvalidConfigListingEveryProblem) {
  const auto bad = [](auto mutate) {
    SimulationConfig c = CleanConfig(SceneKind::kRoom, 100);
    mutate(c);
    return CodeOf(c);
  };
  EXPECT_EQ(bad([](SimulationConfig& c) { c.num_points = 0; }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.point_rate_hz = -1.0; }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.outlier_fraction = 1.5; }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.surface_roughness_m = -0.01; }),
            ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.surface_roughness_length_m = 0.0; }),
            ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.room_length_min_m = 30.0; }),  // above the max
            ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.room_width_min_m = c.room_width_max_m = 4.0; }),
            ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.room_sensor_offset_fraction = 1.5; }),
            ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.min_angle_offset_deg = 5.0; }),  // above the max
            ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.max_range_m = 0.05; }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.encoder_rate_hz = 0.0; }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.speed_ripple = 1.0; }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.motor.sign = 0; }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) { c.range_noise_m = NAN; }), ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) {
              c.motor.units = AngleUnits::kCounts;
              c.encoder_counts_per_rev = 0;
            }),
            ErrorCode::kInvalidConfig);
  EXPECT_EQ(bad([](SimulationConfig& c) {
              c.scene = SceneKind::kReal;
              c.real_scan_path.clear();
            }),
            ErrorCode::kInvalidConfig);
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 100);
  c.point_rate_hz = 0.0;
  c.vibration_m = -1.0;
  try {
    Simulate(c);
    FAIL() << "expected limo::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidConfig);
    EXPECT_NE(std::string(e.what()).find("point_rate_hz"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("vibration_m"), std::string::npos);
  }
}

TEST(Config, SceneKindNamesRoundTrip) {
  for (const SceneKind k :
       {SceneKind::kRoom, SceneKind::kTrees, SceneKind::kPipes, SceneKind::kReal})
    EXPECT_EQ(SceneKindFromString(ToString(k)), k);
  try {
    SceneKindFromString("forest");
    FAIL() << "expected limo::Error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidConfig);
  }
}

TEST(Config, ASceneWithoutReturnsIsDegenerate) {
  SimulationConfig c = CleanConfig(SceneKind::kRoom, 1000);
  c.max_range_m = 0.3;  // the floor is 0.5-0.8 m away: nothing is ever hit
  EXPECT_EQ(CodeOf(c), ErrorCode::kDegenerate);
}

TEST(Config, UnreadableRealScanIsIoError) {
  SimulationConfig c = CleanConfig(SceneKind::kReal, 100);
  c.real_scan_path = kDataDir + "/real/no_such_scan.pcd";
  EXPECT_EQ(CodeOf(c), ErrorCode::kIo);
}

}  // namespace
}  // namespace limo
