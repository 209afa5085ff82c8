// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// What limo_calibrate_node gathers before it calibrates: LiDAR frames until there are enough
// points and the motor has turned far enough under them, and the encoder samples around them.
// ROS-free (decoded frames and motor messages in, a Scan and EncoderSamples for Calibrate out),
// so it is tested without a ROS master.

#include <cstddef>
#include <deque>

#include "limo/bag/bag.hpp"
#include "limo/core/types.hpp"

namespace limo::ros_nodes {

/// @brief Gathers one calibration's input from live streams.
///
/// Points: whole frames are appended, as ReadBag does from a bag, until there are
/// Settings::max_points of them (the last frame cut there, exactly as ReadBag cuts it) and the
/// motor angle has moved by min_rotation_deg between the first and the last kept point; when the
/// rotation is short at max_points, whole frames are added until it is reached. Encoder: the
/// samples from motor_history_s before the first point on; the input is ready when the encoder
/// has reached encoder_margin_s beyond the last point.
class CalibrationWindow {
 public:
  struct Settings {
    std::size_t max_points = 0;       ///< points to gather (InputConfig::max_points); 0: no count
    double min_rotation_deg = 360.0;  ///< [deg] motor travel under the points, at least
    double encoder_margin_s = 0.25;   ///< [s] encoder needed beyond the last point's time
    double motor_history_s = 2.0;  ///< [s] encoder kept before the first point (ReadBag's margin)
  };

  /// What has been gathered so far.
  struct Progress {
    std::size_t points = 0;
    double rotation_deg = 0.0;  ///< motor travel between the first and the last kept point
    bool lidar_done = false;    ///< enough points and rotation: no more frames are taken
    bool ready = false;         ///< lidar_done and the encoder covers the points with margin
    double first_point_s = 0.0, last_point_s = 0.0;  ///< [s] point time span (LiDAR clock)
    double encoder_end_s = 0.0;                      ///< [s] latest encoder stamp
  };

  /// @param motor the rig's motor model (rotation and time offset); `stamp`: kHeader or kReceive
  CalibrationWindow(const Settings& settings, const MotorModel& motor, StampSource stamp);

  /// Starts gathering anew (drops the points gathered so far; keeps the encoder history).
  void Start();
  bool active() const { return active_; }

  /// Appends a frame's points while active and not lidar_done; ignored otherwise.
  void AddLidar(const LidarFrame& frame);
  /// Keeps a motor sample (always: the history before the first point is needed too).
  void AddMotor(const MotorMessage& message);

  /// How motor samples are stamped, once the motor topic's type is known (kHeader or kReceive).
  void SetMotorStamp(StampSource stamp) { stamp_ = stamp; }

  const Progress& progress() const { return progress_; }

  /// Moves out the scan and the encoder samples around it and stops gathering.
  void Take(Scan* scan, EncoderSamples* encoder);

 private:
  double StampOf(const MotorMessage& m) const;
  /// Drops motor messages older than the history needs.
  void Prune();
  /// Motor travel [rad] between the lookup times t0 and t1 (clamped into the encoder's span).
  double Rotation(double t0, double t1) const;
  void UpdateCoverage();

  Settings settings_;
  MotorModel motor_;
  StampSource stamp_;
  bool active_ = false;
  Scan scan_;
  std::deque<MotorMessage> motor_messages_;
  Progress progress_;
};

}  // namespace limo::ros_nodes
