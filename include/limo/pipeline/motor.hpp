// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Motor angle theta(t) from encoder samples: unit conversion, sign and offset, wrap-aware
/// unwrapping and linear interpolation.

#include <vector>

#include "limo/core/types.hpp"

namespace limo {

/// @brief Continuous (unwrapped) motor angle over the encoder's time span.
///
/// Raw samples are converted to radians, unwrapped with the shortest-arc rule (each step between
/// samples is taken in [-pi, pi), so encoders that wrap at one turn and encoders that accumulate
/// over many turns both work; the encoder must sample faster than two samples per half turn),
/// then mapped with theta = sign * angle + offset.
class MotorTrajectory {
 public:
  /// @throws limo::Error(kInvalidInput) on fewer than 2 samples, non-finite values, times not
  /// strictly increasing, sizes that differ, or a bad motor model (sign, counts_per_rev).
  MotorTrajectory(const EncoderSamples& samples, const MotorModel& model);

  /// @brief theta [rad] and omega [rad/s] at encoder-clock time t.
  /// @return false if t is outside the samples' span or the bracketing samples are more than
  /// max_gap_s apart.
  bool Interpolate(double t, double max_gap_s, double* theta, double* omega) const;

  /// @brief Same as Interpolate, starting the bracket search at *hint (updated); for sorted
  /// queries this is O(1) amortised.
  bool Interpolate(
      double t, double max_gap_s, double* theta, double* omega, std::size_t* hint) const;

  double start_time() const { return times_.front(); }
  double end_time() const { return times_.back(); }
  const std::vector<double>& times() const { return times_; }
  const std::vector<double>& thetas() const { return thetas_; }  ///< [rad] unwrapped
  const std::vector<double>& omegas() const { return omegas_; }  ///< [rad/s] smoothed

 private:
  std::size_t Bracket(double t, std::size_t hint) const;
  std::vector<double> times_;
  std::vector<double> thetas_;
  std::vector<double> omegas_;
};

/// @brief Wraps an angle into [-pi, pi).
double WrapPi(double angle);

}  // namespace limo
