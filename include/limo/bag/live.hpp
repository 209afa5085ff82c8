// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The live logic of the nodes, whatever the middleware (the ROS 1 nodes in ros/, the
/// ROS 2 / DDS nodes in ros2/): CalibrationWindow gathers one calibration's input from the live
/// LiDAR and motor streams (what the calibrate node waits for), LiveAssembler assembles each live
/// LiDAR frame into the base frame once the encoder covers it (what the assemble node publishes).
/// No ROS header: decoded frames and motor messages in (bag::DecodeLivoxCustom, DecodeMotor, ...),
/// a Scan and EncoderSamples for Calibrate, or a bag::PointCloud2 per frame, out; the nodes
/// convert the cloud to their middleware's message.

#include <cstddef>
#include <deque>
#include <functional>
#include <string>

#include "limo/bag/assemble_frame.hpp"
#include "limo/bag/bag.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/core/types.hpp"

namespace limo::bag {

/// @brief Gathers one calibration's input from live streams (what a calibrate node waits for
/// before it calibrates: the same points and encoder samples ReadBag takes from a bag).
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
  /// Gathering (between Start() and Take()).
  bool active() const { return active_; }

  /// Appends a frame's points while active and not lidar_done; ignored otherwise.
  void AddLidar(const LidarFrame& frame);
  /// Keeps a motor sample (always: the history before the first point is needed too).
  void AddMotor(const MotorMessage& message);

  /// How motor samples are stamped, once the motor topic's type is known (kHeader or kReceive).
  void SetMotorStamp(StampSource stamp) { stamp_ = stamp; }

  /// What has been gathered since Start().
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

/// @brief Assembles live LiDAR frames with the motor angle interpolated per point, each into the
/// PointCloud2 `limo assemble --out-bag` writes for it (AssembleFrame).
///
/// Frames are queued in arrival order and assembled, in that order, once the latest encoder
/// stamp reaches the frame's last point time (plus the rig's time offset). A frame the encoder
/// has not reached within Settings::max_wait_s (wall time) is dropped, and so is a frame older
/// than the encoder history. The encoder samples within motor_history_s of the latest are kept.
class LiveAssembler {
 public:
  struct Settings {
    AssembleBagOptions cloud;       ///< frame id, encoder gap and range limits, as `limo assemble`
    double max_wait_s = 1.0;        ///< [s] a frame waits at most this long for the encoder
    double motor_history_s = 10.0;  ///< [s] encoder samples kept behind the latest one
  };

  /// Counts since the start.
  struct Stats {
    std::size_t frames = 0;            ///< clouds produced
    std::size_t points = 0;            ///< points in them
    std::size_t dropped_waiting = 0;   ///< frames the encoder did not reach in time
    std::size_t dropped_old = 0;       ///< frames before the encoder history
    std::size_t dropped_empty = 0;     ///< frames without a point that has a motor angle
    AssembleBagReport points_dropped;  ///< its dropped_range and dropped_no_motor
  };

  /// One assembled frame and how long it took.
  struct Output {
    PointCloud2 cloud;             ///< as `limo assemble --out-bag` writes it (AssembleFrame)
    double received_s = 0.0;       ///< [s] wall time the frame was received
    double decode_s = 0.0;         ///< [s] decoding it (wall; as given to AddLidar)
    double assemble_s = 0.0;       ///< [s] assembling it into the cloud's bytes (wall)
    std::size_t input_points = 0;  ///< points of the decoded frame
  };

  /// @param stamp how motor samples are stamped (kHeader or kReceive)
  LiveAssembler(const Settings& settings, const Rig& rig, StampSource stamp);

  /// The calibration to use from now on (extrinsic and motor model; the stream settings stay).
  void SetRig(const Rig& rig);
  const Rig& rig() const { return rig_; }

  /// How motor samples are stamped, once the motor topic's type is known (kHeader or kReceive).
  void SetMotorStamp(StampSource stamp) { stamp_ = stamp; }

  /// Keeps a motor sample (one with a non-finite stamp or value is ignored).
  void AddMotor(const MotorMessage& message);
  /// Queues a decoded frame received at wall time received_s and decoded in decode_s.
  void AddLidar(LidarFrame&& frame, double received_s, double decode_s = 0.0);

  /// Assembles every queued frame the encoder covers, in order, calling `emit` for each (which
  /// may move the cloud out, e.g. into the middleware's message); drops
  /// the frames that cannot be or were not covered in time, with a line each for `warn`.
  void Flush(double now_s,
             const std::function<void(Output&)>& emit,
             const std::function<void(const std::string&)>& warn);

  const Stats& stats() const { return stats_; }
  /// Frames waiting for the encoder.
  std::size_t queued() const { return queue_.size(); }

 private:
  struct Pending {
    LidarFrame frame;
    double first_s = 0.0, last_s = 0.0;  ///< [s] point time span
    double received_s = 0.0;             ///< [s] wall time
    double decode_s = 0.0;               ///< [s] wall time spent decoding it
  };
  double StampOf(const MotorMessage& m) const;
  /// Assembles one frame (false: no point with a motor angle).
  bool Assemble(const Pending& p, Output* out);

  Settings settings_;
  Rig rig_;
  StampSource stamp_;
  std::deque<MotorMessage> motor_;
  std::deque<Pending> queue_;
  Stats stats_;
  FrameAssemblyScratch scratch_;
};

}  // namespace limo::bag
