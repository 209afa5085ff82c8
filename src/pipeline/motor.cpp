// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/motor.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "limo/core/error.hpp"
#include "limo/core/units.hpp"

namespace limo {

namespace {

// omega is the slope over a window of at least this span, so that encoder quantisation does not
// turn into speed noise (one count of a 4096-count encoder at 0.4 rev/s is ~10 % of a 2 ms step).
constexpr double kSpeedWindowS = 0.02;

void CheckModel(const MotorModel& m) {
  if (m.sign != 1 && m.sign != -1)
    throw Error(ErrorCode::kInvalidInput,
                "motor.sign must be 1 or -1, got " + std::to_string(m.sign));
  if (m.units == AngleUnits::kCounts && m.counts_per_rev <= 0)
    throw Error(ErrorCode::kInvalidInput, "motor.units is counts but motor.counts_per_rev <= 0");
  if (!std::isfinite(m.offset_rad) || !std::isfinite(m.time_offset_s))
    throw Error(ErrorCode::kInvalidInput, "motor.offset_deg / time_offset_s must be finite");
}

void CheckSamples(const EncoderSamples& s) {
  if (s.times.size() != s.angles.size())
    throw Error(ErrorCode::kInvalidInput, "encoder: times and angles differ in length");
  if (s.times.size() < 2)
    throw Error(ErrorCode::kInvalidInput,
                "encoder: need at least 2 samples, got " + std::to_string(s.times.size()));
  for (std::size_t i = 0; i < s.times.size(); ++i) {
    if (!std::isfinite(s.times[i]) || !std::isfinite(s.angles[i]))
      throw Error(ErrorCode::kInvalidInput,
                  "encoder: non-finite value in sample " + std::to_string(i));
    if (i > 0 && !(s.times[i] > s.times[i - 1]))
      throw Error(ErrorCode::kInvalidInput,
                  "encoder: times not strictly increasing at sample " + std::to_string(i));
  }
}

}  // namespace

double WrapPi(double a) {
  a = std::fmod(a + kPi, kTwoPi);
  if (a < 0.0) a += kTwoPi;
  return a - kPi;
}

MotorTrajectory::MotorTrajectory(const EncoderSamples& s, const MotorModel& m) {
  CheckModel(m);
  CheckSamples(s);
  const std::size_t n = s.times.size();
  times_ = s.times;
  thetas_.resize(n);
  // Unwrap in raw radians (shortest arc between consecutive samples), then sign and offset.
  double unwrapped = m.ToRadians(s.angles[0]);
  double previous = unwrapped;
  thetas_[0] = m.sign * unwrapped + m.offset_rad;
  for (std::size_t i = 1; i < n; ++i) {
    const double raw = m.ToRadians(s.angles[i]);
    unwrapped += WrapPi(raw - previous);
    previous = raw;
    thetas_[i] = m.sign * unwrapped + m.offset_rad;
  }
  // Smoothed speed at each sample: slope across a window spanning >= kSpeedWindowS.
  omegas_.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    std::size_t lo = i, hi = i;
    while ((times_[hi] - times_[lo]) < kSpeedWindowS && (lo > 0 || hi + 1 < n)) {
      if (lo > 0) --lo;
      if (hi + 1 < n) ++hi;
    }
    omegas_[i] = (thetas_[hi] - thetas_[lo]) / (times_[hi] - times_[lo]);
  }
}

std::size_t MotorTrajectory::Bracket(double t, std::size_t hint) const {
  const std::size_t n = times_.size();
  if (hint + 1 < n && times_[hint] <= t) {
    // Short forward walk first: sorted queries rarely move more than a few samples.
    for (int step = 0; step < 8 && hint + 1 < n; ++step) {
      if (t <= times_[hint + 1]) return hint;
      ++hint;
    }
  }
  const auto it = std::upper_bound(times_.begin(), times_.end(), t);
  const std::size_t idx = static_cast<std::size_t>(it - times_.begin());
  return idx == 0 ? 0 : std::min(idx - 1, n - 2);
}

bool MotorTrajectory::Interpolate(
    double t, double max_gap_s, double* theta, double* omega, std::size_t* hint) const {
  if (!(t >= times_.front() && t <= times_.back())) return false;  // also rejects NaN
  const std::size_t k = Bracket(t, *hint);
  *hint = k;
  const double t0 = times_[k], t1 = times_[k + 1];
  if (t1 - t0 > max_gap_s) return false;
  const double u = (t - t0) / (t1 - t0);  // inclusive bracket: u in [0, 1]
  *theta = thetas_[k] + u * (thetas_[k + 1] - thetas_[k]);
  *omega = omegas_[k] + u * (omegas_[k + 1] - omegas_[k]);
  return true;
}

bool MotorTrajectory::Interpolate(double t, double max_gap_s, double* theta, double* omega) const {
  std::size_t hint = 0;
  return Interpolate(t, max_gap_s, theta, omega, &hint);
}

}  // namespace limo
