// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// What limo_assemble_node does with each LiDAR frame: hold it until the encoder covers its
// points, then assemble it into the base frame as the PointCloud2 `limo assemble --out-bag`
// writes (bag::AssembleFrame). Needs the ROS message types, not a ROS master: it is tested
// without one.

#include <sensor_msgs/PointCloud2.h>

#include <cstddef>
#include <deque>
#include <functional>
#include <string>

#include "limo/bag/assemble_frame.hpp"
#include "limo/bag/bag.hpp"
#include "limo/core/types.hpp"

namespace limo::ros_nodes {

/// @brief Assembles live LiDAR frames with the motor angle interpolated per point.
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
    sensor_msgs::PointCloud2 cloud;
    double received_s = 0.0;  ///< [s] wall time the frame was received
    double decode_s = 0.0;    ///< [s] decoding it (wall; as given to AddLidar)
    double assemble_s = 0.0;  ///< [s] assembling and encoding it (wall)
    std::size_t input_points = 0;
  };

  /// @param stamp how motor samples are stamped (kHeader or kReceive)
  LiveAssembler(const Settings& settings, const Rig& rig, StampSource stamp);

  /// The calibration to use from now on (extrinsic and motor model; the stream settings stay).
  void SetRig(const Rig& rig);
  const Rig& rig() const { return rig_; }

  /// How motor samples are stamped, once the motor topic's type is known (kHeader or kReceive).
  void SetMotorStamp(StampSource stamp) { stamp_ = stamp; }

  void AddMotor(const MotorMessage& message);
  /// Queues a decoded frame received at wall time received_s and decoded in decode_s.
  void AddLidar(LidarFrame&& frame, double received_s, double decode_s = 0.0);

  /// Assembles every queued frame the encoder covers, in order, calling `emit` for each; drops
  /// the frames that cannot be or were not covered in time, with a line each for `warn`.
  void Flush(double now_s,
             const std::function<void(Output&)>& emit,
             const std::function<void(const std::string&)>& warn);

  const Stats& stats() const { return stats_; }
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
  bag::FrameAssemblyScratch scratch_;
  bag::PointCloud2 cloud_;  ///< the frame being assembled
};

}  // namespace limo::ros_nodes
