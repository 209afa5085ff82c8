// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// CalibrationWindow (include/limo/bag/live.hpp): one calibration's points and encoder samples
// gathered from live streams, cut as ReadBag cuts a bag's.
#include "limo/bag/live.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "limo/core/units.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo::bag {
namespace {

/// Earliest and latest of times[begin, end).
void Span(
    const std::vector<double>& times, std::size_t begin, std::size_t end, double* lo, double* hi) {
  for (std::size_t i = begin; i < end; ++i) {
    *lo = std::min(*lo, times[i]);
    *hi = std::max(*hi, times[i]);
  }
}

}  // namespace

CalibrationWindow::CalibrationWindow(const Settings& settings,
                                     const MotorModel& motor,
                                     StampSource stamp)
    : settings_(settings), motor_(motor), stamp_(stamp) {}

void CalibrationWindow::Start() {
  active_ = true;
  scan_ = Scan{};
  progress_ = Progress{};
  if (!motor_messages_.empty()) progress_.encoder_end_s = StampOf(motor_messages_.back());
}

double CalibrationWindow::StampOf(const MotorMessage& m) const {
  return stamp_ == StampSource::kHeader ? m.header_s : m.receive_s;
}

void CalibrationWindow::AddLidar(const LidarFrame& frame) {
  if (!active_ || progress_.lidar_done || frame.scan.size() == 0) return;
  const Scan& in = frame.scan;
  const std::size_t before = scan_.size();
  double lo = before ? progress_.first_point_s : std::numeric_limits<double>::infinity();
  double hi = before ? progress_.last_point_s : -std::numeric_limits<double>::infinity();
  scan_.points.insert(scan_.points.end(), in.points.begin(), in.points.end());
  scan_.times.insert(scan_.times.end(), in.times.begin(), in.times.end());
  if (in.intensity.size() == in.size()) {
    scan_.intensity.insert(scan_.intensity.end(), in.intensity.begin(), in.intensity.end());
  } else {
    scan_.intensity.resize(scan_.size(), 0.0f);
  }
  const double dt = motor_.time_offset_s;
  const double min_rotation = settings_.min_rotation_deg / kRadToDeg;
  const std::size_t cap = settings_.max_points;
  // At max_points: the frame cut there, as ReadBag cuts it, when the motor turned far enough.
  if (cap && scan_.size() >= cap) {
    double cut_lo = lo, cut_hi = hi;
    Span(scan_.times, before, cap, &cut_lo, &cut_hi);
    const double rotation = Rotation(cut_lo + dt, cut_hi + dt);
    if (rotation >= min_rotation) {
      scan_.points.resize(cap);
      scan_.times.resize(cap);
      scan_.intensity.resize(cap);
      progress_ = Progress{cap, rotation * kRadToDeg, true, false, cut_lo, cut_hi, 0.0};
      UpdateCoverage();
      return;
    }
  }
  // Otherwise whole frames, until both the count and the rotation are reached.
  Span(scan_.times, before, scan_.size(), &lo, &hi);
  const double rotation = Rotation(lo + dt, hi + dt);
  progress_.points = scan_.size();
  progress_.rotation_deg = rotation * kRadToDeg;
  progress_.first_point_s = lo;
  progress_.last_point_s = hi;
  progress_.lidar_done = (!cap || scan_.size() >= cap) && rotation >= min_rotation;
  UpdateCoverage();
}

void CalibrationWindow::AddMotor(const MotorMessage& message) {
  if (!std::isfinite(StampOf(message)) || !std::isfinite(message.raw)) return;
  motor_messages_.push_back(message);
  Prune();
  UpdateCoverage();
}

void CalibrationWindow::Prune() {
  const double dt = motor_.time_offset_s;
  const double latest = StampOf(motor_messages_.back());
  const double keep_from = active_ && scan_.size() > 0
                               ? progress_.first_point_s + dt - settings_.motor_history_s
                               : latest - settings_.motor_history_s;
  while (motor_messages_.size() > 2 && StampOf(motor_messages_.front()) < keep_from)
    motor_messages_.pop_front();
}

double CalibrationWindow::Rotation(double t0, double t1) const {
  if (motor_messages_.size() < 2) return 0.0;
  const std::vector<MotorMessage> messages(motor_messages_.begin(), motor_messages_.end());
  const EncoderSamples samples = ToEncoderSamples(messages, stamp_);
  if (samples.size() < 2) return 0.0;
  const MotorTrajectory trajectory(samples, motor_);
  const double begin = std::clamp(t0, trajectory.start_time(), trajectory.end_time());
  const double end = std::clamp(t1, trajectory.start_time(), trajectory.end_time());
  double theta0 = 0.0, theta1 = 0.0, omega = 0.0;
  const double no_gap_limit = std::numeric_limits<double>::infinity();
  trajectory.Interpolate(begin, no_gap_limit, &theta0, &omega);
  trajectory.Interpolate(end, no_gap_limit, &theta1, &omega);
  // The angles the motor went through: a motor that turns back does not count twice.
  double lo = std::min(theta0, theta1), hi = std::max(theta0, theta1);
  const std::vector<double>& times = trajectory.times();
  const std::vector<double>& thetas = trajectory.thetas();
  for (std::size_t i = 0; i < times.size(); ++i) {
    if (times[i] < begin || times[i] > end) continue;
    lo = std::min(lo, thetas[i]);
    hi = std::max(hi, thetas[i]);
  }
  return hi - lo;
}

void CalibrationWindow::UpdateCoverage() {
  if (!motor_messages_.empty()) progress_.encoder_end_s = StampOf(motor_messages_.back());
  progress_.ready = progress_.lidar_done &&
                    progress_.encoder_end_s >=
                        progress_.last_point_s + motor_.time_offset_s + settings_.encoder_margin_s;
}

void CalibrationWindow::Take(Scan* scan, EncoderSamples* encoder) {
  const std::vector<MotorMessage> messages(motor_messages_.begin(), motor_messages_.end());
  *encoder = ToEncoderSamples(messages, stamp_);
  *scan = std::move(scan_);
  scan_ = Scan{};
  active_ = false;
}

}  // namespace limo::bag
