// SPDX-License-Identifier: Apache-2.0
// Motor angle: units, sign, offset, wrap-aware interpolation and input validation.
#include <gtest/gtest.h>

#include <cmath>

#include "limo/core/error.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo {
namespace {

constexpr double kSpeed = 2.0;  // [rad/s]

EncoderSamples Samples(double rate, double seconds, bool wrap, double to_unit) {
  EncoderSamples s;
  for (int i = 0; i <= static_cast<int>(seconds * rate); ++i) {
    const double t = 100.0 + i / rate;
    double a = kSpeed * (t - 100.0) + 0.3;
    if (wrap) a = std::fmod(a, 2.0 * M_PI);
    s.times.push_back(t);
    s.angles.push_back(a * to_unit);
  }
  return s;
}

TEST(MotorTrajectory, UnwrapsAnEncoderThatWrapsAtOneTurn) {
  const MotorTrajectory m(Samples(200.0, 10.0, true, 1.0), MotorModel{});
  for (double t = 100.0; t <= 110.0; t += 0.0137) {
    double theta = 0, omega = 0;
    ASSERT_TRUE(m.Interpolate(t, 0.1, &theta, &omega));
    EXPECT_NEAR(theta, kSpeed * (t - 100.0) + 0.3, 1e-9) << t;
    EXPECT_NEAR(omega, kSpeed, 1e-9);
  }
}

TEST(MotorTrajectory, AcceptsAnEncoderThatAccumulatesTurns) {
  const MotorTrajectory m(Samples(100.0, 10.0, false, 1.0), MotorModel{});
  double theta = 0, omega = 0;
  ASSERT_TRUE(m.Interpolate(109.0, 0.1, &theta, &omega));
  EXPECT_NEAR(theta, kSpeed * 9.0 + 0.3, 1e-9);  // several turns, no wrap
}

TEST(MotorTrajectory, AppliesUnitsSignAndOffset) {
  MotorModel deg;
  deg.units = AngleUnits::kDeg;
  deg.sign = -1;
  deg.offset_rad = 0.5;
  const MotorTrajectory md(Samples(100.0, 2.0, true, 180.0 / M_PI), deg);
  MotorModel counts;
  counts.units = AngleUnits::kCounts;
  counts.counts_per_rev = 65536;
  const MotorTrajectory mc(Samples(100.0, 2.0, true, 65536.0 / (2.0 * M_PI)), counts);
  double td = 0, tc = 0, w = 0;
  ASSERT_TRUE(md.Interpolate(101.234, 0.1, &td, &w));
  EXPECT_NEAR(td, -(kSpeed * 1.234 + 0.3) + 0.5, 1e-9);
  EXPECT_NEAR(w, -kSpeed, 1e-9);
  ASSERT_TRUE(mc.Interpolate(101.234, 0.1, &tc, &w));
  EXPECT_NEAR(tc, kSpeed * 1.234 + 0.3, 1e-9);
}

TEST(MotorTrajectory, BracketIsInclusiveAndSpanIsEnforced) {
  const EncoderSamples s = Samples(10.0, 1.0, true, 1.0);
  const MotorTrajectory m(s, MotorModel{});
  double theta = 0, omega = 0;
  for (std::size_t i = 0; i < s.size(); ++i) {
    ASSERT_TRUE(m.Interpolate(s.times[i], 1.0, &theta, &omega)) << "sample " << i;
    EXPECT_NEAR(theta, kSpeed * (s.times[i] - 100.0) + 0.3, 1e-12);
  }
  EXPECT_FALSE(m.Interpolate(s.times.front() - 1e-6, 1.0, &theta, &omega));
  EXPECT_FALSE(m.Interpolate(s.times.back() + 1e-6, 1.0, &theta, &omega));
  EXPECT_FALSE(m.Interpolate(100.05, 0.05, &theta, &omega));  // gap 0.1 s > 0.05 s
  EXPECT_FALSE(m.Interpolate(std::nan(""), 1.0, &theta, &omega));
}

TEST(MotorTrajectory, HintedLookupEqualsPlainLookup) {
  const MotorTrajectory m(Samples(500.0, 3.0, true, 1.0), MotorModel{});
  std::size_t hint = 0;
  for (double t = 100.0; t < 103.0; t += 0.00037) {
    double a = 0, b = 0, w = 0;
    ASSERT_TRUE(m.Interpolate(t, 1.0, &a, &w, &hint));
    ASSERT_TRUE(m.Interpolate(t, 1.0, &b, &w));
    EXPECT_EQ(a, b);
  }
}

TEST(MotorTrajectory, RejectsBadInput) {
  EncoderSamples s = Samples(10.0, 1.0, true, 1.0);
  const auto expect_input_error = [](const EncoderSamples& e, const MotorModel& m) {
    try {
      MotorTrajectory t(e, m);
      FAIL() << "no error";
    } catch (const Error& err) {
      EXPECT_EQ(err.code(), ErrorCode::kInvalidInput);
    }
  };
  EncoderSamples back = s;
  back.times[5] = back.times[4];
  expect_input_error(back, MotorModel{});
  EncoderSamples nan = s;
  nan.angles[3] = std::nan("");
  expect_input_error(nan, MotorModel{});
  EncoderSamples one;
  one.times = {1.0};
  one.angles = {0.0};
  expect_input_error(one, MotorModel{});
  MotorModel counts;
  counts.units = AngleUnits::kCounts;
  expect_input_error(s, counts);
  MotorModel sign;
  sign.sign = 2;
  expect_input_error(s, sign);
}

TEST(WrapPi, MapsIntoHalfOpenInterval) {
  EXPECT_NEAR(WrapPi(3.0 * M_PI / 2.0), -M_PI / 2.0, 1e-12);
  EXPECT_NEAR(WrapPi(-3.0 * M_PI / 2.0), M_PI / 2.0, 1e-12);
  EXPECT_NEAR(WrapPi(10.0 * M_PI + 0.1), 0.1, 1e-9);
  EXPECT_GE(WrapPi(M_PI), -M_PI);
  EXPECT_LT(WrapPi(M_PI), M_PI);
}

}  // namespace
}  // namespace limo
