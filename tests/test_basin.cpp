// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Issue 15's basin (item 3) on one fixed-seed scene: the room under the `issue15` condition of
// bench/conditions.hpp (speed ripple 12 % at 0.7 Hz on 3 rad/s, 14-bit 200 Hz encoder, 0.05 deg
// beam noise, 0.02 deg / 0.3 mm vibration, a 30 x 20 x 8 m hall), cut to 150k points so that it
// stays fast. The calibration runs once from the truth (the reference run), then from four
// corners displaced by 10 deg in roll and pitch and 10 cm in x and y at once; each must end
// within 0.01 deg and 0.5 mm of the reference run, throw nothing and not be degenerate
// (limo_basin --grid measures the same over all 16 corners and every scene: docs/basin.md).

#include <gtest/gtest.h>

#include <cmath>
#include <memory>

#include "conditions.hpp"
#include "limo/core/error.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

namespace limo {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kRadToDeg = 180.0 / M_PI;
constexpr double kTolDeg = 0.01;  ///< issue 15: roll/pitch within this of the reference run
constexpr double kTolM = 0.0005;  ///< issue 15: x/y within this of the reference run

class BasinCorners : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    std::vector<limo::bench::Condition> one;
    ASSERT_TRUE(limo::bench::SelectConditions({"issue15"}, &one));
    SimulationConfig c = limo::bench::ConditionConfig(one.front(), "room", 201, "");
    c.num_points = 150000;
    sim_ = std::make_unique<Simulation>(Simulate(c));
    reference_ =
        std::make_unique<CalibrationResult>(Calibrate(sim_->scan, sim_->encoder, sim_->truth, {}));
  }
  static void TearDownTestSuite() {
    sim_.reset();
    reference_.reset();
  }

  /// Calibrates from the truth displaced by (roll, pitch) [deg] and (x, y) [m] and checks the
  /// result against the reference run.
  static void ExpectReferenceFrom(double roll_deg, double pitch_deg, double x_m, double y_m) {
    ASSERT_TRUE(sim_ && reference_);
    Rig start = sim_->truth;
    start.extrinsic.roll_rad += roll_deg * kDeg;
    start.extrinsic.pitch_rad += pitch_deg * kDeg;
    start.extrinsic.translation.x() += x_m;
    start.extrinsic.translation.y() += y_m;
    CalibrationResult r;
    ASSERT_NO_THROW(r = Calibrate(sim_->scan, sim_->encoder, start, {}));
    const Extrinsic& a = r.rig.extrinsic;
    const Extrinsic& ref = reference_->rig.extrinsic;
    EXPECT_NEAR(a.roll_rad * kRadToDeg, ref.roll_rad * kRadToDeg, kTolDeg);
    EXPECT_NEAR(a.pitch_rad * kRadToDeg, ref.pitch_rad * kRadToDeg, kTolDeg);
    EXPECT_NEAR(a.translation.x(), ref.translation.x(), kTolM);
    EXPECT_NEAR(a.translation.y(), ref.translation.y(), kTolM);
    EXPECT_NE(r.verdict, Verdict::kDegenerate);
  }

  static std::unique_ptr<Simulation> sim_;
  static std::unique_ptr<CalibrationResult> reference_;
};

std::unique_ptr<Simulation> BasinCorners::sim_;
std::unique_ptr<CalibrationResult> BasinCorners::reference_;

// The reference run itself is near the truth and usable: the corners are judged against it.
TEST_F(BasinCorners, ReferenceRunFromTheTruthIsNearTheTruth) {
  ASSERT_TRUE(sim_ && reference_);
  const Extrinsic& a = reference_->rig.extrinsic;
  const Extrinsic& t = sim_->truth.extrinsic;
  EXPECT_NEAR(a.roll_rad * kRadToDeg, t.roll_rad * kRadToDeg, 0.02);
  EXPECT_NEAR(a.pitch_rad * kRadToDeg, t.pitch_rad * kRadToDeg, 0.02);
  EXPECT_NEAR(a.translation.x(), t.translation.x(), 0.002);
  EXPECT_NEAR(a.translation.y(), t.translation.y(), 0.002);
  EXPECT_NE(reference_->verdict, Verdict::kDegenerate);
}

TEST_F(BasinCorners, PlusRollPlusPitchPlusXPlusY) { ExpectReferenceFrom(10, 10, 0.1, 0.1); }
TEST_F(BasinCorners, MinusRollPlusPitchMinusXPlusY) { ExpectReferenceFrom(-10, 10, -0.1, 0.1); }
TEST_F(BasinCorners, PlusRollMinusPitchPlusXMinusY) { ExpectReferenceFrom(10, -10, 0.1, -0.1); }
TEST_F(BasinCorners, MinusRollMinusPitchMinusXMinusY) { ExpectReferenceFrom(-10, -10, -0.1, -0.1); }

}  // namespace
}  // namespace limo
