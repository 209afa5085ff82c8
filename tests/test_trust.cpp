// SPDX-License-Identifier: Apache-2.0
// Can a user trust the answer? Scenes made to be degenerate must say so (and never give a
// confident wrong answer), a rough initial guess must still converge, and the same input must
// give the same result bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "limo/calibrate.hpp"
#include "limo/config.hpp"
#include "limo/error.hpp"
#include "limo/simulate.hpp"

namespace limo {
namespace {

constexpr double kDeg = M_PI / 180.0;

Simulation Sim(SceneKind scene, double speed_rpm = 24.0, std::uint64_t seed = 2) {
  SimulationConfig sc;
  sc.scene = scene;
  sc.seed = seed;
  sc.motor_speed_rad_s = speed_rpm * 2.0 * M_PI / 60.0;
  return Simulate(sc);
}

/// |estimate - truth| within k sigma for every parameter that is not held.
void ExpectHonest(const CalibrationResult& r, const Rig& truth, double k) {
  const Extrinsic& e = r.rig.extrinsic;
  const Extrinsic& t = truth.extrinsic;
  const double err[4] = {(e.roll_rad - t.roll_rad) / kDeg,
                         (e.pitch_rad - t.pitch_rad) / kDeg,
                         e.translation.x() - t.translation.x(),
                         e.translation.y() - t.translation.y()};
  ASSERT_GE(r.uncertainty.stddev.size(), 4u);
  for (int i = 0; i < 4; ++i) {
    if (r.uncertainty.verdict[i] == "unconstrained") continue;  // held, not estimated
    EXPECT_LE(std::abs(err[i]), k * r.uncertainty.stddev[i] + (i < 2 ? 2e-3 : 2e-4))
        << r.uncertainty.names[i] << " error " << err[i] << " vs 1-sigma "
        << r.uncertainty.stddev[i] << " (" << r.uncertainty.verdict[i] << ")";
  }
}

bool HasHint(const CalibrationResult& r, const std::string& text) {
  for (const std::string& h : r.hints)
    if (h.find(text) != std::string::npos) return true;
  return false;
}

TEST(Degenerate, GroundPlaneOnlyHoldsXYAndSaysSo) {
  const Simulation s = Sim(SceneKind::kFloor);
  const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
  EXPECT_EQ(r.verdict, "degenerate");
  EXPECT_EQ(r.uncertainty.verdict[2], "unconstrained");
  EXPECT_EQ(r.uncertainty.verdict[3], "unconstrained");
  EXPECT_LT(r.uncertainty.sensitivity[2], 1e-3);
  // not estimated: x and y keep the initial guess instead of a number made of noise
  EXPECT_EQ(r.rig.extrinsic.translation.x(), s.initial.extrinsic.translation.x());
  EXPECT_EQ(r.rig.extrinsic.translation.y(), s.initial.extrinsic.translation.y());
  EXPECT_TRUE(HasHint(r, "face up or down")) << r.hints.front();
  EXPECT_TRUE(HasHint(r, "kept at their initial values"));
  // a floor still gives roll and pitch
  EXPECT_EQ(r.uncertainty.verdict[0], "ok");
  EXPECT_EQ(r.uncertainty.verdict[1], "ok");
  ExpectHonest(r, s.truth, 4.0);
}

TEST(Degenerate, LongNarrowCorridorIsHonest) {
  const Simulation s = Sim(SceneKind::kCorridor);
  const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
  EXPECT_FALSE(r.verdict.empty());
  ExpectHonest(r, s.truth, 4.0);
}

TEST(Degenerate, LessThanAQuarterTurnIsWeakAndSaysWhy) {
  const Simulation s = Sim(SceneKind::kRoom, 5.0);  // 2.5 s at 5 rpm: 75 degrees
  const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
  EXPECT_NE(r.verdict, "ok");
  EXPECT_TRUE(HasHint(r, "the motor turned 75 deg")) << (r.hints.empty() ? "" : r.hints.back());
  ExpectHonest(r, s.truth, 4.0);
}

TEST(Degenerate, AMotorThatDoesNotMoveIsAClearError) {
  const Simulation s = Sim(SceneKind::kRoom, 0.0);
  try {
    Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kDegenerate);
    EXPECT_NE(std::string(e.what()).find("the motor turned only 0.0 deg"), std::string::npos)
        << e.what();
  }
}

TEST(Degenerate, AWellConstrainedSceneIsOk) {
  for (const SceneKind k : {SceneKind::kRoom, SceneKind::kPipes}) {
    const Simulation s = Sim(k);
    const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
    EXPECT_EQ(r.verdict, "ok") << ToString(k);
    EXPECT_TRUE(r.hints.empty()) << ToString(k) << ": " << r.hints.front();
    ExpectHonest(r, s.truth, 4.0);
  }
}

// Wide basin: initial guesses 10 degrees and 10 cm off in each direction converge to the same
// answer as the nominal start.
TEST(Basin, TenDegreesAndTenCentimetresOffConverge) {
  const Simulation s = Sim(SceneKind::kRoom);
  const CalibrationResult ref = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
  for (const double sign : {-1.0, 1.0}) {
    Rig start = s.truth;
    start.extrinsic.roll_rad += sign * 10.0 * kDeg;
    start.extrinsic.pitch_rad -= sign * 10.0 * kDeg;
    start.extrinsic.translation.x() += sign * 0.10;
    start.extrinsic.translation.y() -= sign * 0.10;
    const CalibrationResult r = Calibrate(s.scan, s.encoder, start, CalibrationConfig{});
    EXPECT_NEAR(r.rig.extrinsic.roll_rad, ref.rig.extrinsic.roll_rad, 0.005 * kDeg);
    EXPECT_NEAR(r.rig.extrinsic.pitch_rad, ref.rig.extrinsic.pitch_rad, 0.005 * kDeg);
    EXPECT_NEAR(r.rig.extrinsic.translation.x(), ref.rig.extrinsic.translation.x(), 5e-4);
    EXPECT_NEAR(r.rig.extrinsic.translation.y(), ref.rig.extrinsic.translation.y(), 5e-4);
    EXPECT_EQ(r.verdict, "ok");
  }
}

TEST(Determinism, SameInputSameSeedSameResultBitForBit) {
  const Simulation s = Sim(SceneKind::kPipes);
  CalibrationConfig c;
  c.seed = 11;
  const CalibrationResult a = Calibrate(s.scan, s.encoder, s.initial, c);
  const CalibrationResult b = Calibrate(s.scan, s.encoder, s.initial, c);
  EXPECT_EQ(a.rig.extrinsic.roll_rad, b.rig.extrinsic.roll_rad);
  EXPECT_EQ(a.rig.extrinsic.pitch_rad, b.rig.extrinsic.pitch_rad);
  EXPECT_EQ(a.rig.extrinsic.translation, b.rig.extrinsic.translation);
  EXPECT_EQ(a.final_cost, b.final_cost);
  EXPECT_EQ(a.uncertainty.stddev, b.uncertainty.stddev);
  ASSERT_EQ(a.passes.size(), b.passes.size());
  for (std::size_t i = 0; i < a.passes.size(); ++i)
    EXPECT_EQ(a.passes[i].iteration_costs, b.passes[i].iteration_costs);
}

}  // namespace
}  // namespace limo
