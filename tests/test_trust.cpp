// SPDX-License-Identifier: Apache-2.0
// Can a user trust the answer? Scenes made to be degenerate must say so (and never give a
// confident wrong answer), a rough initial guess must still converge, and the same input must
// give the same result bit for bit.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "limo/core/config.hpp"
#include "limo/core/error.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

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
    if (r.uncertainty.verdict[i] == ParameterVerdict::kUnconstrained)
      continue;  // held, not estimated
    EXPECT_LE(std::abs(err[i]), k * r.uncertainty.stddev[i] + (i < 2 ? 2e-3 : 2e-4))
        << ToString(r.uncertainty.parameters[i]) << " error " << err[i] << " vs 1-sigma "
        << r.uncertainty.stddev[i] << " (" << ToString(r.uncertainty.verdict[i]) << ")";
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
  EXPECT_EQ(r.verdict, Verdict::kDegenerate);
  EXPECT_EQ(r.uncertainty.verdict[2], ParameterVerdict::kUnconstrained);
  EXPECT_EQ(r.uncertainty.verdict[3], ParameterVerdict::kUnconstrained);
  EXPECT_LT(r.uncertainty.sensitivity[2], 1e-3);
  // not estimated: x and y keep the initial guess instead of a number made of noise
  EXPECT_EQ(r.rig.extrinsic.translation.x(), s.initial.extrinsic.translation.x());
  EXPECT_EQ(r.rig.extrinsic.translation.y(), s.initial.extrinsic.translation.y());
  EXPECT_TRUE(HasHint(r, "face up or down")) << r.hints.front();
  EXPECT_TRUE(HasHint(r, "kept at their initial values"));
  // a floor still gives roll and pitch
  EXPECT_EQ(r.uncertainty.verdict[0], ParameterVerdict::kOk);
  EXPECT_EQ(r.uncertainty.verdict[1], ParameterVerdict::kOk);
  ExpectHonest(r, s.truth, 4.0);
}

TEST(Degenerate, LongNarrowCorridorIsHonest) {
  const Simulation s = Sim(SceneKind::kCorridor);
  const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
  EXPECT_NE(r.verdict, Verdict::kUnknown);
  ExpectHonest(r, s.truth, 4.0);
}

TEST(Degenerate, LessThanAQuarterTurnIsWeakAndSaysWhy) {
  const Simulation s = Sim(SceneKind::kRoom, 5.0);  // 2.5 s at 5 rpm: 75 degrees
  const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
  EXPECT_NE(r.verdict, Verdict::kOk);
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
    EXPECT_EQ(r.verdict, Verdict::kOk) << ToString(k);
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
    EXPECT_EQ(r.verdict, Verdict::kOk);
  }
}

// Several starts: from a good guess every start agrees, and the extra starts change nothing
// (the initial guess goes on exactly as it would alone).
TEST(Starts, AllAgreeFromAGoodGuessAndChangeNothing) {
  const Simulation s = Sim(SceneKind::kRoom);
  CalibrationConfig one;
  one.starts.count = 1;
  const CalibrationResult a = Calibrate(s.scan, s.encoder, s.initial, one);
  const CalibrationResult b = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
  EXPECT_EQ(a.starts.total, 1);
  ASSERT_EQ(b.starts.total, 3);
  EXPECT_EQ(b.starts.agreed, 3);
  ASSERT_EQ(b.starts.end.size(), 3u);
  ASSERT_EQ(b.starts.begin.size(), 3u);
  // the extra starts really began elsewhere: spread_deg in roll/pitch, spread_m in x/y
  for (int i = 1; i < 3; ++i) {
    const Extrinsic& e = b.starts.begin[i];
    const Extrinsic& e0 = s.initial.extrinsic;
    EXPECT_NEAR(std::hypot(e.roll_rad - e0.roll_rad, e.pitch_rad - e0.pitch_rad), 5.0 * kDeg, 1e-9);
    EXPECT_NEAR((e.translation - e0.translation).head<2>().norm(), 0.05, 1e-12);
  }
  if (b.starts.chosen == 0) {
    EXPECT_EQ(a.rig.extrinsic.roll_rad, b.rig.extrinsic.roll_rad);
    EXPECT_EQ(a.rig.extrinsic.pitch_rad, b.rig.extrinsic.pitch_rad);
    EXPECT_EQ(a.rig.extrinsic.translation, b.rig.extrinsic.translation);
    EXPECT_EQ(a.final_cost, b.final_cost);
  } else {
    EXPECT_NEAR(a.rig.extrinsic.roll_rad, b.rig.extrinsic.roll_rad, 0.005 * kDeg);
    EXPECT_NEAR(a.rig.extrinsic.pitch_rad, b.rig.extrinsic.pitch_rad, 0.005 * kDeg);
    EXPECT_NEAR(a.rig.extrinsic.translation.x(), b.rig.extrinsic.translation.x(), 5e-4);
    EXPECT_NEAR(a.rig.extrinsic.translation.y(), b.rig.extrinsic.translation.y(), 5e-4);
  }
  for (const std::string& w : b.warnings) EXPECT_EQ(w.find("starts"), std::string::npos) << w;
}

// A guess far outside the displaced starts' reach: they end the coarse level apart, run the
// finer levels too and reach the one answer there (StartsConfig::confirm_sigmas), so nothing is
// reported as a disagreement; the result converges to the truth.
TEST(Starts, AFarGuessAgreesOnceTheFinerLevelsRan) {
  const Simulation s = Sim(SceneKind::kRoom);
  Rig start = s.truth;
  start.extrinsic.roll_rad += 20.0 * kDeg;
  start.extrinsic.translation.x() += 0.15;
  const CalibrationResult r = Calibrate(s.scan, s.encoder, start, CalibrationConfig{});
  EXPECT_EQ(r.starts.total, 3);
  EXPECT_EQ(r.starts.agreed, 3);
  EXPECT_GE(r.starts.confirmed, 1);
  for (const std::string& w : r.warnings) EXPECT_EQ(w.find("starts agreed"), w.npos) << w;
  EXPECT_NEAR(r.rig.extrinsic.roll_rad, s.truth.extrinsic.roll_rad, 0.01 * kDeg);
  EXPECT_NEAR(r.rig.extrinsic.translation.x(), s.truth.extrinsic.translation.x(), 1e-3);
  // Fed back in, the result is a good guess: every start agrees at the first level.
  const CalibrationResult again = Calibrate(s.scan, s.encoder, r.rig, CalibrationConfig{});
  EXPECT_EQ(again.starts.agreed, 3);
  EXPECT_EQ(again.starts.confirmed, 0);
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
