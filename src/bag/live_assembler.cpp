// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// LiveAssembler (include/limo/bag/live.hpp): live LiDAR frames held until the encoder covers
// them, then assembled by AssembleFrame into the PointCloud2 `limo assemble --out-bag` writes.
#include "limo/bag/live.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "limo/pipeline/motor.hpp"

namespace limo::bag {
namespace {

/// [s] encoder samples taken either side of a frame's points for its trajectory: the bracketing
/// samples and the speed window (motor.cpp) are well inside.
constexpr double kTrajectoryMargin = 1.0;

double Seconds(std::chrono::steady_clock::duration d) {
  return std::chrono::duration<double>(d).count();
}

}  // namespace

LiveAssembler::LiveAssembler(const Settings& settings, const Rig& rig, StampSource stamp)
    : settings_(settings), rig_(rig), stamp_(stamp) {}

void LiveAssembler::SetRig(const Rig& rig) {
  rig_.extrinsic = rig.extrinsic;
  rig_.motor = rig.motor;
}

double LiveAssembler::StampOf(const MotorMessage& m) const {
  return stamp_ == StampSource::kHeader ? m.header_s : m.receive_s;
}

void LiveAssembler::AddMotor(const MotorMessage& message) {
  if (!std::isfinite(StampOf(message)) || !std::isfinite(message.raw)) return;
  motor_.push_back(message);
  const double keep_from = StampOf(message) - settings_.motor_history_s;
  while (motor_.size() > 2 && StampOf(motor_.front()) < keep_from) motor_.pop_front();
}

void LiveAssembler::AddLidar(LidarFrame&& frame, double received_s, double decode_s) {
  if (frame.scan.size() == 0) {
    ++stats_.dropped_empty;
    return;
  }
  Pending p;
  const auto [lo, hi] = std::minmax_element(frame.scan.times.begin(), frame.scan.times.end());
  p.first_s = *lo;
  p.last_s = *hi;
  p.received_s = received_s;
  p.decode_s = decode_s;
  p.frame = std::move(frame);
  queue_.push_back(std::move(p));
}

bool LiveAssembler::Assemble(const Pending& p, Output* out) {
  const auto start = std::chrono::steady_clock::now();
  // The encoder samples around the frame's lookup times.
  const double dt = rig_.motor.time_offset_s;
  const double margin = std::max(kTrajectoryMargin, 2.0 * settings_.cloud.max_encoder_gap_s);
  std::vector<MotorMessage> around;
  for (const MotorMessage& m : motor_) {
    const double t = StampOf(m);
    if (t >= p.first_s + dt - margin && t <= p.last_s + dt + margin) around.push_back(m);
  }
  const EncoderSamples samples = ToEncoderSamples(around, stamp_);
  if (samples.size() < 2) return false;
  const MotorTrajectory motor(samples, rig_.motor);
  // Eq. 1 per point and the PointCloud2 of `limo assemble --out-bag`.
  if (!AssembleFrame(p.frame,
                     motor,
                     rig_,
                     settings_.cloud,
                     static_cast<std::uint32_t>(stats_.frames),
                     &out->cloud,
                     &stats_.points_dropped,
                     &scratch_)) {
    return false;
  }
  out->received_s = p.received_s;
  out->decode_s = p.decode_s;
  out->input_points = p.frame.scan.size();
  out->assemble_s = Seconds(std::chrono::steady_clock::now() - start);
  return true;
}

void LiveAssembler::Flush(double now_s,
                          const std::function<void(Output&)>& emit,
                          const std::function<void(const std::string&)>& warn) {
  const double dt = rig_.motor.time_offset_s;
  while (!queue_.empty()) {
    const Pending& p = queue_.front();
    const double needed = p.last_s + dt;  // the last point's encoder lookup time
    const bool have_motor = !motor_.empty();
    if (have_motor && needed < StampOf(motor_.front())) {
      ++stats_.dropped_old;
      warn("dropped a LiDAR frame older than the encoder history (points up to " +
           std::to_string(p.last_s) + " s, encoder from " +
           std::to_string(StampOf(motor_.front())) + " s): are the two streams on one clock?");
      queue_.pop_front();
      continue;
    }
    if (have_motor && StampOf(motor_.back()) >= needed) {
      Output out;
      if (Assemble(p, &out)) {
        ++stats_.frames;
        stats_.points += out.cloud.width;
        emit(out);
      } else {
        ++stats_.dropped_empty;
      }
      queue_.pop_front();
      continue;
    }
    if (now_s - p.received_s > settings_.max_wait_s) {
      ++stats_.dropped_waiting;
      warn("dropped a LiDAR frame the encoder did not reach within " +
           std::to_string(settings_.max_wait_s) + " s (points up to " + std::to_string(p.last_s) +
           " s, latest encoder stamp " +
           (have_motor ? std::to_string(StampOf(motor_.back())) + " s" : std::string("none")) +
           "): is the motor topic publishing, on the LiDAR's clock?");
      queue_.pop_front();
      continue;
    }
    break;  // wait for the encoder
  }
}

}  // namespace limo::bag
