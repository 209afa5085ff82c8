// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stage 0: select the usable points and attach the motor angle to each one.

#include <cstdint>
#include <limits>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/core/types.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo {

/// @brief The part of a scan that InputConfig selects: the points with a time in
/// [t0 + start_s, t0 + start_s + duration_s) (duration 0: no end), in input order, at most
/// max_points of them. t0 = origin_s, or the earliest finite point time when origin_s is NaN.
/// Points with a non-finite time are kept (Preprocess counts them).
Scan SelectWindow(const Scan& scan,
                  const InputConfig& config,
                  double origin_s = std::numeric_limits<double>::quiet_NaN());

/// @brief How much of the scan the encoder covers.
struct Coverage {
  std::size_t points = 0;    ///< points with a finite time
  std::size_t before = 0;    ///< before the encoder's first sample (after the time offset)
  std::size_t after = 0;     ///< after its last sample
  double point_start = 0.0;  ///< [s] earliest point time
  double point_end = 0.0;    ///< [s] latest point time
  double uncovered_fraction() const {
    return points ? static_cast<double>(before + after) / static_cast<double>(points) : 0.0;
  }
};
Coverage MeasureCoverage(const Scan& scan, const MotorTrajectory& motor, double time_offset_s);

/// @brief Throws limo::Error(kInvalidInput) naming both time spans when more than
/// max_uncovered_fraction of the points lie outside the encoder's span.
void CheckCoverage(const Scan& scan,
                   const MotorTrajectory& motor,
                   double time_offset_s,
                   double max_uncovered_fraction);

/// @brief Catches input that is well-formed but implausible, before any work: an encoder whose
/// speed is far beyond any LiDAR motor (degrees declared as radians, wrong counts per turn),
/// point and encoder times that differ by a factor of about 1e3, 1e6 or 1e9 (milli-, micro-,
/// nanoseconds read as seconds), and encoder gaps longer than max_encoder_gap_s under more than
/// max_uncovered_fraction of the points. Throws limo::Error(kInvalidInput) naming the likely
/// cause and the setting to change.
void CheckPlausibility(const Scan& scan,
                       const MotorTrajectory& motor,
                       const MotorModel& model,
                       const PreprocessConfig& preprocess,
                       const InputConfig& input);

/// @brief The points that enter the calibration, with their motor angles.
struct PreparedScan {
  std::vector<Eigen::Vector3d> p_lidar;  ///< [m] point in L
  std::vector<double> time;              ///< [s] LiDAR-clock point time (no offset applied)
  std::vector<double> theta;             ///< [rad] motor angle at time + time_offset
  std::vector<double> omega;             ///< [rad/s] motor speed at time + time_offset
  std::vector<double> cos_theta;         ///< cos(theta), cached for assembly
  std::vector<double> sin_theta;         ///< sin(theta)
  std::vector<std::uint32_t> source;     ///< index of the point in the input Scan
  double time_offset_s = 0.0;            ///< the offset theta/omega were looked up with
  double mean_omega = 0.0;               ///< [rad/s] mean of omega over the points
  std::size_t size() const { return p_lidar.size(); }
};

/// @brief Why points were dropped.
struct PreprocessStats {
  std::size_t input = 0;
  std::size_t nonfinite = 0;   ///< NaN/Inf coordinates or time
  std::size_t range = 0;       ///< outside [min_range_m, max_range_m]
  std::size_t no_encoder = 0;  ///< outside the encoder span (with margin) or in an encoder gap
  std::size_t speed = 0;       ///< |omega| above max_motor_speed_rad_s
  std::size_t cropped = 0;     ///< inside one of config.crop_boxes
  std::size_t kept = 0;
};

/// @brief Filters the scan and looks up theta(t + time_offset_s) for every kept point.
///
/// A point is dropped for the first reason that applies, in this order (and counted under it):
/// non-finite, outside [min_range_m, max_range_m], no encoder angle, inside a crop box, too fast.
/// @param time_margin_s points closer than this to either end of the encoder span are dropped,
/// so that a later change of the time offset by up to this much never leaves the span.
/// @param T_motor_lidar the initial rig guess: `base` crop boxes are tested at
/// p_B = Rz(theta) (R p_L + t) with it and theta(t + time_offset_s); `lidar` boxes at p_L.
PreparedScan Preprocess(const Scan& scan,
                        const MotorTrajectory& motor,
                        double time_offset_s,
                        double time_margin_s,
                        const PreprocessConfig& config,
                        const Extrinsic& T_motor_lidar,
                        PreprocessStats* stats);

/// @brief Re-looks-up theta and omega of every prepared point with a new time offset.
void UpdateMotorAngles(const MotorTrajectory& motor, double time_offset_s, PreparedScan* scan);

/// @brief Statistics of the motor speed over the prepared points.
struct SpeedProfile {
  double mean = 0.0;       ///< [rad/s] mean omega
  double stddev = 0.0;     ///< [rad/s]
  double variation = 0.0;  ///< stddev / |mean| (0 when the motor stands still)
  bool both_directions = false;
};
SpeedProfile MeasureSpeed(const PreparedScan& scan);

}  // namespace limo
