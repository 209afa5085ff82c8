// SPDX-License-Identifier: Apache-2.0
// Robust to a real site: crop boxes and range limits drop what is not the scene (the robot's
// body, the mount), and dust, multipath returns and people walking through the scan do not move
// the result. Fixed seeds and known ground truth throughout.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <string>
#include <unordered_map>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/core/error.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/pipeline/preprocess.hpp"
#include "limo/sim/simulate.hpp"

namespace limo {
namespace {

constexpr double kDeg = M_PI / 180.0;

/// A box around the simulated quadruped (SimulationConfig::robot_body: body |x| <= 0.45,
/// |y| <= 0.2, z in [-0.45, -0.15], legs at |y| = 0.25 +- 0.045) with a margin for the initial
/// guess being up to 3 deg and 30 mm off.
const CropBox kBodyBox{CropFrame::kBase, {-0.55, -0.35, -1.0}, {0.55, 0.35, -0.1}};

// ---------------------------------------------------------------------------------------------
// Crop boxes in Preprocess.
// ---------------------------------------------------------------------------------------------

TEST(CropBox, DropsExactlyThePointsInsideInTheLidarAndTheBaseFrame) {
  // theta(t) = 3 (t - 10) rad, exactly linear, so a point's base-frame position is known.
  EncoderSamples enc;
  for (int i = 0; i <= 100; ++i) {
    enc.times.push_back(10.0 + i * 0.01);
    enc.angles.push_back(i * 0.03);
  }
  const MotorTrajectory motor(enc, MotorModel{});
  Extrinsic guess;
  guess.roll_rad = 5.0 * kDeg;
  guess.pitch_rad = -60.0 * kDeg;
  guess.yaw_rad = 10.0 * kDeg;
  guess.translation = {0.02, -0.01, 0.05};
  const Eigen::Matrix3d R = guess.Rotation();
  Scan scan;
  std::vector<bool> expect_kept;
  // A point that is at p_base at time t under the guess.
  const auto add_base = [&](const Eigen::Vector3d& p_base, double t, bool kept) {
    const double theta = 3.0 * (t - 10.0);
    scan.points.push_back(R.transpose() * (RotZ(-theta) * p_base - guess.translation));
    scan.times.push_back(t);
    expect_kept.push_back(kept);
  };
  const auto add_lidar = [&](const Eigen::Vector3d& p_lidar, double t, bool kept) {
    scan.points.push_back(p_lidar);
    scan.times.push_back(t);
    expect_kept.push_back(kept);
  };
  add_base({0.2, 0.1, -0.3}, 10.3, false);       // inside the base box
  add_base({-0.45, -0.25, -0.55}, 10.7, false);  // inside, near a corner
  add_base({0.2, 0.1, -0.05}, 10.3, true);       // above its top
  add_base({0.6, 0.0, -0.3}, 10.5, true);        // beyond its x face
  add_base({3.0, 1.0, -0.3}, 10.4, true);        // the scene
  add_lidar({0.4, 0.0, 0.0}, 10.5, false);       // inside the LiDAR box
  add_lidar({0.4, 0.15, 0.0}, 10.5, true);       // beside it
  add_lidar({5.0, 0.0, 0.0}, 10.5, true);        // the scene
  PreprocessConfig config;
  config.min_range_m = 0.05;
  config.crop_boxes = {{CropFrame::kBase, {-0.5, -0.3, -0.6}, {0.5, 0.3, -0.1}},
                       {CropFrame::kLidar, {0.0, -0.1, -0.1}, {0.6, 0.1, 0.1}}};
  // Inside the LiDAR box but closer than min_range_m: counted under range, the first reason.
  add_lidar({0.03, 0.0, 0.0}, 10.5, false);

  PreprocessStats s;
  const PreparedScan p = Preprocess(scan, motor, 0.0, 0.01, config, guess, &s);
  EXPECT_EQ(s.input, scan.size());
  EXPECT_EQ(s.cropped, 3u);
  EXPECT_EQ(s.range, 1u);
  EXPECT_EQ(s.kept, 5u);
  std::vector<bool> kept(scan.size(), false);
  for (const std::uint32_t i : p.source) kept[i] = true;
  for (std::size_t i = 0; i < scan.size(); ++i) EXPECT_EQ(kept[i], expect_kept[i]) << "point " << i;

  // Base boxes are placed with the guess: with the LiDAR 1 m higher every point is above the
  // base box; the LiDAR box does not depend on the guess.
  Extrinsic other = guess;
  other.translation.z() += 1.0;
  PreprocessStats s_other;
  Preprocess(scan, motor, 0.0, 0.01, config, other, &s_other);
  EXPECT_EQ(s_other.cropped, 1u);
  // No boxes: nothing cropped.
  config.crop_boxes.clear();
  PreprocessStats s_none;
  Preprocess(scan, motor, 0.0, 0.01, config, guess, &s_none);
  EXPECT_EQ(s_none.cropped, 0u);
  EXPECT_EQ(s_none.kept, 8u);
}

// ---------------------------------------------------------------------------------------------
// Crop boxes in the YAML config.
// ---------------------------------------------------------------------------------------------

std::string ConfigError(const std::string& yaml) {
  try {
    ParseConfig(yaml);
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidConfig) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "accepted: " << yaml;
  return "";
}

TEST(CropBox, YamlRoundTripAndValidation) {
  const CalibrationConfig c = ParseConfig(
      "preprocess:\n"
      "  min_range_m: 0.3\n"
      "  crop_boxes:\n"
      "    - {frame: base, min_m: [-0.55, -0.35, -1.0], max_m: [0.55, 0.35, -0.1]}\n"
      "    - frame: lidar\n"
      "      min_m: [0.1, -0.05, -0.2]\n"
      "      max_m: [0.4, 0.05, 0.0]\n");
  ASSERT_EQ(c.preprocess.crop_boxes.size(), 2u);
  const CropBox& b = c.preprocess.crop_boxes[0];
  EXPECT_EQ(b.frame, CropFrame::kBase);
  EXPECT_EQ(b.min_m[1], -0.35);
  EXPECT_EQ(b.max_m[2], -0.1);
  EXPECT_EQ(c.preprocess.crop_boxes[1].frame, CropFrame::kLidar);
  EXPECT_EQ(c.preprocess.crop_boxes[1].min_m[0], 0.1);
  // Dumped on one line, read back the same.
  const std::string dump = DumpConfig(c);
  EXPECT_NE(dump.find("  crop_boxes: [{frame: base, min_m: [-0.55, -0.35, -1.0], max_m: [0.55, "
                      "0.35, -0.1]}, {frame: lidar, "),
            std::string::npos)
      << dump;
  EXPECT_EQ(DumpConfig(ParseConfig(dump)), dump);
  // The default is none; a list replaces the base list.
  EXPECT_TRUE(CalibrationConfig{}.preprocess.crop_boxes.empty());
  EXPECT_NE(DumpConfig(CalibrationConfig{}).find("  crop_boxes: []\n"), std::string::npos);
  CalibrationConfig base = c;
  EXPECT_TRUE(ParseConfig("preprocess: {crop_boxes: []}", base).preprocess.crop_boxes.empty());
  EXPECT_EQ(ParseConfig("preprocess: {min_range_m: 0.5}", base).preprocess.crop_boxes.size(), 2u);

  std::string m = ConfigError(
      "preprocess: {crop_boxes: [{min_m: [0, 0, 0], max_m: [1, 1, 1]}, "
      "{min_m: [0, 0, 0], max_m: [1, -1, 1]}]}");
  EXPECT_NE(m.find("preprocess.crop_boxes[1]: min_m must be below max_m"), std::string::npos) << m;
  m = ConfigError("preprocess: {crop_boxes: [{min_m: [0, 0, .nan], max_m: [1, 1, 1]}]}");
  EXPECT_NE(m.find("preprocess.crop_boxes[0]: min_m and max_m must be finite"), std::string::npos)
      << m;
  m = ConfigError("preprocess: {crop_boxes: [{min_m: [0, 0, 0], max_m: [1, 1, .inf]}]}");
  EXPECT_NE(m.find("must be finite"), std::string::npos) << m;
  // An entry starts from CropBox{} (min_m = max_m = 0): a corner left out is an error.
  m = ConfigError("preprocess: {crop_boxes: [{min_m: [0.1, 0.1, 0.1]}]}");
  EXPECT_NE(m.find("must be below max_m"), std::string::npos) << m;
  m = ConfigError("preprocess: {crop_boxes: [{min_m: [0, 0], max_m: [1, 1, 1]}]}");
  EXPECT_NE(m.find("'preprocess.crop_boxes[0].min_m'"), std::string::npos) << m;
  EXPECT_NE(m.find("expected a list of 3 numbers, got 2"), std::string::npos) << m;
  m = ConfigError("preprocess: {crop_boxes: [{min_m: 0, max_m: [1, 1, 1]}]}");
  EXPECT_NE(m.find("expected a list of 3 numbers"), std::string::npos) << m;
  m = ConfigError("preprocess: {crop_boxes: [{min_m: [0, 0, x], max_m: [1, 1, 1]}]}");
  EXPECT_NE(m.find("'preprocess.crop_boxes[0].min_m[2]'"), std::string::npos) << m;
  m = ConfigError("preprocess: {crop_boxes: [{frame: body, min_m: [0, 0, 0], max_m: [1, 1, 1]}]}");
  EXPECT_NE(m.find("unknown crop box frame 'body' (expected one of: base, lidar)"),
            std::string::npos)
      << m;
  m = ConfigError("preprocess: {crop_boxes: [{min: [0, 0, 0], max_m: [1, 1, 1]}]}");
  EXPECT_NE(m.find("unknown key 'preprocess.crop_boxes[0].min'"), std::string::npos) << m;
  m = ConfigError("preprocess: {crop_boxes: {frame: base}}");
  EXPECT_NE(m.find("'preprocess.crop_boxes'"), std::string::npos) << m;
}

// ---------------------------------------------------------------------------------------------
// The simulator's disturbances: each changes only its own returns.
// ---------------------------------------------------------------------------------------------

SimulationConfig Small(std::size_t num_points = 100000) {
  SimulationConfig sc;
  sc.seed = 3;
  sc.num_points = num_points;
  return sc;
}

TEST(SimulatedDisturbances, DustAndMultipathChangeOnlyTheirShareOfReturns) {
  const Simulation clean = Simulate(Small());
  SimulationConfig dusty = Small(), bouncy = Small();
  dusty.dust_fraction = 0.02;
  bouncy.multipath_fraction = 0.03;
  const Simulation dust = Simulate(dusty), multipath = Simulate(bouncy);
  // Both replace returns one for one: the same firings, in the same order.
  ASSERT_EQ(dust.scan.size(), clean.scan.size());
  ASSERT_EQ(multipath.scan.size(), clean.scan.size());
  std::size_t dust_changed = 0, multipath_changed = 0;
  for (std::size_t i = 0; i < clean.scan.size(); ++i) {
    ASSERT_EQ(dust.scan.times[i], clean.scan.times[i]);
    const double r = clean.scan.points[i].norm();
    if (dust.scan.points[i] != clean.scan.points[i]) {
      ++dust_changed;
      const double rd = dust.scan.points[i].norm();
      EXPECT_GE(rd, 0.3 - 1e-9);
      EXPECT_LE(rd, 4.0 + 1e-9);
      EXPECT_LT(rd, r + 0.1);  // never behind the surface (0.1: the clean return's noise)
    }
    if (multipath.scan.points[i] != clean.scan.points[i]) {
      ++multipath_changed;
      const double extra = multipath.scan.points[i].norm() - r;
      EXPECT_GE(extra, 0.2 - 1e-9);
      EXPECT_LE(extra, 3.0 + 1e-9);
    }
  }
  const double n = static_cast<double>(clean.scan.size());
  EXPECT_NEAR(static_cast<double>(dust_changed) / n, 0.02, 0.003);
  EXPECT_NEAR(static_cast<double>(multipath_changed) / n, 0.03, 0.003);
  EXPECT_EQ(dust.encoder.angles, clean.encoder.angles);

  SimulationConfig bad = Small();
  bad.dust_fraction = 0.6;
  bad.multipath_fraction = 0.5;
  EXPECT_THROW(Simulate(bad), Error);
  bad = Small();
  bad.people = -1;
  EXPECT_THROW(Simulate(bad), Error);
}

/// Points of `scan` by firing time (one return per firing).
std::unordered_map<double, Eigen::Vector3d> ByTime(const Scan& scan) {
  std::unordered_map<double, Eigen::Vector3d> m;
  for (std::size_t i = 0; i < scan.size(); ++i) m.emplace(scan.times[i], scan.points[i]);
  return m;
}

TEST(SimulatedDisturbances, PeopleAndTheBodyOnlyOccludeOrAdd) {
  // 250k points (1.25 s): people walk 1.5 m while the motor turns half a turn.
  const Simulation clean = Simulate(Small(250000));
  SimulationConfig crowd = Small(250000), robot = Small(250000);
  crowd.people = 4;
  robot.robot_body = true;
  const auto clean_at = ByTime(clean.scan);
  for (const SimulationConfig& config : {crowd, robot}) {
    const Simulation s = Simulate(config);
    std::size_t nearer = 0, added = 0, same = 0, beyond_1m = 0;
    for (std::size_t i = 0; i < s.scan.size(); ++i) {
      const auto it = clean_at.find(s.scan.times[i]);
      const Eigen::Vector3d& p = s.scan.points[i];
      bool changed = true;
      if (it == clean_at.end()) {
        ++added;  // a firing that hit nothing without the disturbance
      } else if (it->second == p) {
        ++same;
        changed = false;
      } else {
        ++nearer;
        EXPECT_LT(p.norm(), it->second.norm() + 0.1) << "a return moved away at " << i;
      }
      if (changed && p.norm() > 1.0) ++beyond_1m;
    }
    if (config.people > 0) {
      // Measured (seeds 1-4, 250k points): 1.8-2.8 % of the returns hit someone.
      EXPECT_GT(nearer + added, s.scan.size() / 100);
      EXPECT_LT(nearer + added, s.scan.size() / 10);
    } else {
      // The body hides about a fifth of the view; all of it within 1 m of the sensor, so the
      // default min_range_m removes it.
      EXPECT_GT(nearer + added, s.scan.size() / 8);
      EXPECT_EQ(beyond_1m, 0u);
    }
    EXPECT_GT(same, s.scan.size() / 2);
  }
}

// ---------------------------------------------------------------------------------------------
// Calibration on a disturbed site.
// ---------------------------------------------------------------------------------------------

struct Errors {
  double roll_deg, pitch_deg, x_m, y_m;
};

Errors ErrorsOf(const CalibrationResult& r, const Rig& truth) {
  const Extrinsic& e = r.rig.extrinsic;
  const Extrinsic& t = truth.extrinsic;
  return {(e.roll_rad - t.roll_rad) / kDeg,
          (e.pitch_rad - t.pitch_rad) / kDeg,
          e.translation.x() - t.translation.x(),
          e.translation.y() - t.translation.y()};
}

/// Within 0.01 deg and 0.5 mm of the truth, verdict ok. Measured on the room, seeds 1-6, 500k
/// points: the clean run within 0.0027 deg and 0.25 mm, the disturbed one (2 % dust, 3 %
/// multipath, 4 people, the body, min_range_m 0.3) within 0.0029 deg and 0.24 mm, with or
/// without the crop box; 1-sigma about 0.001 deg and 0.1 mm.
void ExpectAccurate(const CalibrationResult& r, const Rig& truth, const char* what) {
  const Errors e = ErrorsOf(r, truth);
  EXPECT_EQ(r.verdict, Verdict::kOk) << what;
  EXPECT_LT(std::abs(e.roll_deg), 0.01) << what;
  EXPECT_LT(std::abs(e.pitch_deg), 0.01) << what;
  EXPECT_LT(std::abs(e.x_m), 5e-4) << what;
  EXPECT_LT(std::abs(e.y_m), 5e-4) << what;
}

TEST(DisturbedSite, DustMultipathPeopleAndTheBodyDoNotMoveTheResult) {
  SimulationConfig sc;
  sc.seed = 1;
  const Simulation clean = Simulate(sc);
  sc.dust_fraction = 0.02;
  sc.multipath_fraction = 0.03;
  sc.people = 4;
  sc.robot_body = true;
  const Simulation site = Simulate(sc);

  const CalibrationResult reference =
      Calibrate(clean.scan, clean.encoder, clean.initial, CalibrationConfig{});
  ExpectAccurate(reference, clean.truth, "clean");

  // Close points kept (dust from 0.3 m on), the body cropped with a box placed by the guess.
  CalibrationConfig cropped;
  cropped.preprocess.min_range_m = 0.3;
  cropped.preprocess.crop_boxes = {kBodyBox};
  const CalibrationResult r = Calibrate(site.scan, site.encoder, site.initial, cropped);
  ExpectAccurate(r, site.truth, "disturbed, cropped");
  // About 22k of the ~95k body returns lie between 0.3 and 1 m (seeds 1-6: 21.6k-24.6k).
  EXPECT_GT(r.dropped_crop, 15000u);
  EXPECT_LT(r.dropped_crop, 35000u);
  const Errors e = ErrorsOf(r, site.truth), e0 = ErrorsOf(reference, clean.truth);
  EXPECT_LT(std::abs(e.roll_deg - e0.roll_deg), 0.005);
  EXPECT_LT(std::abs(e.pitch_deg - e0.pitch_deg), 0.005);
  EXPECT_LT(std::abs(e.x_m - e0.x_m), 3e-4);
  EXPECT_LT(std::abs(e.y_m - e0.y_m), 3e-4);

  // Negative control: without the box the body's returns beyond 0.3 m enter the calibration.
  // In the simulator they do no harm (the body is fixed in B, so it obeys the model, and its
  // planes are few); the box is for what the simulator leaves out (a real sensor's near-range
  // errors, moving legs) and for the point budget (input.max_points) they take.
  CalibrationConfig open = cropped;
  open.preprocess.crop_boxes.clear();
  const CalibrationResult u = Calibrate(site.scan, site.encoder, site.initial, open);
  EXPECT_EQ(u.dropped_crop, 0u);
  EXPECT_EQ(u.used_points, r.used_points + r.dropped_crop);
  ExpectAccurate(u, site.truth, "disturbed, body kept");

  // The default 1 m minimum range removes the body without any box: of ~95k body returns, fewer
  // than 10 (dust, noise) are beyond 1 m and inside the box (seeds 1-6: 5-9).
  const MotorTrajectory motor(site.encoder, site.initial.motor);
  PreprocessConfig defaults;
  defaults.crop_boxes = {kBodyBox};
  PreprocessStats s;
  Preprocess(site.scan, motor, 0.0, 0.05, defaults, site.initial.extrinsic, &s);
  EXPECT_LT(s.cropped, 30u);
}

}  // namespace
}  // namespace limo
