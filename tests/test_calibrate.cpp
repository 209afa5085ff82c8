// SPDX-License-Identifier: Apache-2.0
// End-to-end calibration on simulated scenes with known ground truth (fixed seeds), plus the
// library's behaviour on degenerate and invalid input.
#include <gtest/gtest.h>

#include <cmath>

#include "limo/core/error.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

namespace limo {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

Simulation Room(std::uint64_t seed, std::size_t points) {
  SimulationConfig c;
  c.scene = SceneKind::kRoom;
  c.seed = seed;
  c.num_points = points;
  return Simulate(c);
}

void ExpectNearTruth(const CalibrationResult& r, const Rig& truth, double max_deg, double max_m) {
  const Extrinsic& e = r.rig.extrinsic;
  EXPECT_NEAR(e.roll_rad * kRadToDeg, truth.extrinsic.roll_rad * kRadToDeg, max_deg);
  EXPECT_NEAR(e.pitch_rad * kRadToDeg, truth.extrinsic.pitch_rad * kRadToDeg, max_deg);
  EXPECT_NEAR(e.translation.x(), truth.extrinsic.translation.x(), max_m);
  EXPECT_NEAR(e.translation.y(), truth.extrinsic.translation.y(), max_m);
  // Gauges keep their initial values.
  EXPECT_EQ(e.yaw_rad, r.initial.extrinsic.yaw_rad);
  EXPECT_EQ(e.translation.z(), r.initial.extrinsic.translation.z());
}

TEST(Calibrate, RecoversTheTrueMountOfASimulatedRoom) {
  const Simulation sim = Room(21, 300000);
  // The truth is several degrees and centimetres from the nominal start.
  ASSERT_GT(std::abs(sim.truth.extrinsic.pitch_rad - sim.initial.extrinsic.pitch_rad) +
                std::abs(sim.truth.extrinsic.roll_rad - sim.initial.extrinsic.roll_rad),
            0.5 / kRadToDeg);
  const CalibrationResult r = Calibrate(sim.scan, sim.encoder, sim.initial, CalibrationConfig{});
  ExpectNearTruth(r, sim.truth, 0.01, 0.001);
  EXPECT_TRUE(r.converged);
  EXPECT_FALSE(r.time_offset_estimated);  // constant speed: a yaw gauge
  EXPECT_LT(r.final_cost, r.initial_cost);
  EXPECT_GT(r.selected, 100u);
  ASSERT_EQ(r.uncertainty.verdict.size(), 4u);
  for (const auto& v : r.uncertainty.verdict) EXPECT_EQ(v, ParameterVerdict::kOk);
  EXPECT_FALSE(r.timings.empty());
}

TEST(Calibrate, VanillaBaselineRunsOnTheSameData) {
  const Simulation sim = Room(22, 200000);
  const CalibrationResult r = Calibrate(sim.scan, sim.encoder, sim.initial, MakeVanillaConfig());
  // The baseline gets close but is not held to the LiMo-Calib bar.
  ExpectNearTruth(r, sim.truth, 0.2, 0.02);
}

TEST(Calibrate, IsDeterministic) {
  const Simulation sim = Room(23, 120000);
  CalibrationConfig c;
  c.solver.threads = 2;
  const CalibrationResult a = Calibrate(sim.scan, sim.encoder, sim.initial, c);
  const CalibrationResult b = Calibrate(sim.scan, sim.encoder, sim.initial, c);
  EXPECT_EQ(a.rig.extrinsic.roll_rad, b.rig.extrinsic.roll_rad);
  EXPECT_EQ(a.rig.extrinsic.pitch_rad, b.rig.extrinsic.pitch_rad);
  EXPECT_EQ(a.rig.extrinsic.translation, b.rig.extrinsic.translation);
  EXPECT_EQ(a.final_cost, b.final_cost);
}

TEST(Calibrate, EstimatesTheEncoderTimeOffsetWhenTheSpeedVaries) {
  SimulationConfig c;
  c.seed = 24;
  c.num_points = 300000;
  c.speed_ripple = 0.4;
  c.encoder_time_offset_s = 0.015;
  const Simulation sim = Simulate(c);
  const CalibrationResult r = Calibrate(sim.scan, sim.encoder, sim.initial, CalibrationConfig{});
  EXPECT_TRUE(r.time_offset_estimated) << r.time_offset_note;
  EXPECT_NEAR(r.rig.motor.time_offset_s, 0.015, 0.002);
  ExpectNearTruth(r, sim.truth, 0.02, 0.002);
}

TEST(Calibrate, ReportsAFloorOnlySceneAsUnconstrainedInTranslation) {
  // Keep only the floor: its normal is the spin axis, so x and y cannot be observed.
  const Simulation sim = Room(25, 200000);
  Scan floor;
  const Eigen::Matrix3d R = sim.truth.extrinsic.Rotation();
  for (std::size_t i = 0; i < sim.scan.size(); ++i) {
    const Eigen::Vector3d p_motor = R * sim.scan.points[i] + sim.truth.extrinsic.translation;
    if (p_motor.z() < -0.3) {  // below the sensor: the floor (about 0.6 m down)
      floor.points.push_back(sim.scan.points[i]);
      floor.times.push_back(sim.scan.times[i]);
    }
  }
  ASSERT_GT(floor.size(), 20000u);
  try {
    const CalibrationResult r = Calibrate(floor, sim.encoder, sim.initial, CalibrationConfig{});
    ASSERT_EQ(r.uncertainty.verdict.size(), 4u);
    EXPECT_NE(r.uncertainty.verdict[2], ParameterVerdict::kOk);
    EXPECT_NE(r.uncertainty.verdict[3], ParameterVerdict::kOk);
    EXPECT_FALSE(r.warnings.empty());
  } catch (const Error& e) {
    EXPECT_TRUE(e.code() == ErrorCode::kDegenerate || e.code() == ErrorCode::kNotConverged)
        << e.what();
  }
}

TEST(Calibrate, RejectsStreamsOnDifferentClocks) {
  Simulation sim = Room(26, 50000);
  for (double& t : sim.encoder.times) t += 1000.0;  // encoder clock far from the LiDAR's
  try {
    Calibrate(sim.scan, sim.encoder, sim.initial, CalibrationConfig{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
    EXPECT_NE(std::string(e.what()).find("clock"), std::string::npos) << e.what();
  }
}

TEST(Calibrate, RejectsEmptyAndMismatchedScans) {
  const Simulation sim = Room(27, 20000);
  Scan empty;
  EXPECT_THROW(Calibrate(empty, sim.encoder, sim.initial, CalibrationConfig{}), Error);
  Scan mismatched = sim.scan;
  mismatched.times.pop_back();
  try {
    Calibrate(mismatched, sim.encoder, sim.initial, CalibrationConfig{});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
  }
  CalibrationConfig bad;
  bad.neighbors.k_min = 1;
  try {
    Calibrate(sim.scan, sim.encoder, sim.initial, bad);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidConfig);
  }
}

TEST(Calibrate, DropsNonFinitePointsInsteadOfFailing) {
  Simulation sim = Room(28, 150000);
  for (std::size_t i = 0; i < sim.scan.size(); i += 97) sim.scan.points[i].x() = std::nan("");
  const CalibrationResult r = Calibrate(sim.scan, sim.encoder, sim.initial, CalibrationConfig{});
  EXPECT_GT(r.dropped_range, sim.scan.size() / 100);
  ExpectNearTruth(r, sim.truth, 0.03, 0.003);
}

}  // namespace
}  // namespace limo
