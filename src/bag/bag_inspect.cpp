// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// `limo inspect`: one pass over both streams of a bag, and the warnings a user should act on
// before calibrating (motor stopped, encoder gaps, too little rotation, clocks that disagree).
#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "limo/bag/bag.hpp"
#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo {
namespace {

double Median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  const auto mid = v.begin() + static_cast<std::ptrdiff_t>(v.size() / 2);
  std::nth_element(v.begin(), mid, v.end());
  return *mid;
}

/// The motor model used for speeds: the rig's, or the type's usual units when no rig is given.
MotorModel ModelFor(const BagStreams& s, const Rig& rig, bool rig_given, std::string* units) {
  if (rig_given) {
    *units = std::string("the rig's (") +
             (rig.motor.units == AngleUnits::kDeg   ? "deg"
              : rig.motor.units == AngleUnits::kRad ? "rad"
                                                    : "counts") +
             ", sign " + std::to_string(rig.motor.sign) + ")";
    return rig.motor;
  }
  MotorModel m;
  switch (s.motor_type) {
    case MotorMessageType::kString:
      m.units = AngleUnits::kDeg;
      *units = "deg (usual for String positions; give --rig to use yours)";
      break;
    case MotorMessageType::kStampedInt:
      m.units = AngleUnits::kCounts;
      m.counts_per_rev = 65536;
      *units = "counts, 65536 per turn (assumed; give --rig to use yours)";
      break;
    default:
      *units = "rad (usual for this type; give --rig to use yours)";
      break;
  }
  return m;
}

void InspectMotor(const std::vector<MotorMessage>& msgs,
                  const BagStreams& s,
                  const Rig& rig,
                  bool rig_given,
                  BagInspection* out) {
  std::vector<double> latency;
  for (const MotorMessage& m : msgs)
    if (std::isfinite(m.header_s)) latency.push_back(m.receive_s - m.header_s);
  out->motor_latency_s = Median(latency);
  std::size_t duplicates = 0, reordered = 0;
  const EncoderSamples enc = ToEncoderSamples(msgs, s.motor_stamp, &duplicates, &reordered);
  if (duplicates) {
    out->warnings.push_back(std::to_string(duplicates) +
                            " motor messages repeat the previous stamp (dropped when reading)");
  }
  if (reordered) {
    out->warnings.push_back(std::to_string(reordered) +
                            " motor stamps go backwards (sorted when reading)");
  }
  if (enc.size() < 2) {
    out->warnings.push_back("the motor topic has fewer than 2 usable messages");
    return;
  }
  const double span = enc.times.back() - enc.times.front();
  out->motor_rate_hz = span > 0.0 ? static_cast<double>(enc.size() - 1) / span : 0.0;
  double gap = 0.0, gap_at = 0.0;
  for (std::size_t k = 1; k < enc.size(); ++k) {
    if (enc.times[k] - enc.times[k - 1] > gap) {
      gap = enc.times[k] - enc.times[k - 1];
      gap_at = enc.times[k - 1];
    }
  }
  out->motor_max_gap_s = gap;
  const MotorModel model = ModelFor(s, rig, rig_given, &out->motor_units_assumed);
  const MotorTrajectory traj(enc, model);
  const std::vector<double>& w = traj.omegas();
  double sum = 0.0;
  out->motor_speed_min = w.front();
  out->motor_speed_max = w.front();
  for (double v : w) {
    sum += v;
    out->motor_speed_min = std::min(out->motor_speed_min, v);
    out->motor_speed_max = std::max(out->motor_speed_max, v);
  }
  out->motor_speed_mean = sum / static_cast<double>(w.size());
  out->motor_rotation_rad = std::abs(traj.thetas().back() - traj.thetas().front());
  constexpr double kStill = 0.05;  // [rad/s] about 0.5 rpm
  const double lo = out->motor_speed_min, hi = out->motor_speed_max;
  if (std::max(std::abs(lo), std::abs(hi)) < kStill) {
    out->motor_direction = "stopped";
  } else if (lo < -kStill && hi > kStill) {
    out->motor_direction = "both";
  } else {
    out->motor_direction = out->motor_speed_mean > 0.0 ? "counter-clockwise" : "clockwise";
  }

  if (out->motor_direction == "stopped") {
    out->warnings.push_back(
        "the motor does not turn (|speed| < 0.05 rad/s throughout): a calibration needs the "
        "motor spinning");
  } else {
    // Stalls: stretches where the speed drops below a fifth of the typical speed.
    const double typical = std::abs(out->motor_speed_mean);
    double stalled = 0.0, longest = 0.0, run = 0.0;
    for (std::size_t k = 1; k < w.size(); ++k) {
      const double dt = enc.times[k] - enc.times[k - 1];
      if (std::abs(w[k]) < 0.2 * typical) {
        run += dt;
        stalled += dt;
        longest = std::max(longest, run);
      } else {
        run = 0.0;
      }
    }
    if (longest > 0.2) {
      out->warnings.push_back(
          Format("the motor stalls or stops: %.2f s in all below a fifth of "
                 "its mean speed, the longest stretch %.2f s",
                 stalled,
                 longest));
    }
    if (out->motor_direction == "both") {
      out->warnings.push_back("the motor turns both ways in this bag");
    }
  }
  if (gap > 0.1) {
    out->warnings.push_back(
        Format("encoder gap of %.3f s at stamp %.3f s (points in gaps longer than "
               "preprocess.max_encoder_gap_s = 0.1 s are dropped)",
               gap,
               gap_at));
  }
  if (std::abs(out->motor_speed_mean) > 100.0) {
    out->warnings.push_back(
        Format("implausible motor speed %.1f rad/s (%.0f rpm): check "
               "motor.units (degrees read as radians? counts per turn?)",
               out->motor_speed_mean,
               out->motor_speed_mean * 60.0 / kTwoPi));
  }
  if (out->motor_rotation_rad < 0.95 * 2.0 * kPi && out->motor_direction != "stopped") {
    out->warnings.push_back(
        Format("the motor turns only %.0f deg in the whole bag: less than a "
               "full panorama (x and y may be weakly constrained)",
               RadToDeg(out->motor_rotation_rad)));
  }
}

}  // namespace

BagInspection InspectBag(const std::string& path,
                         const Rig& rig,
                         bool rig_given,
                         const ProgressCallback& progress) {
  const BagReader reader(path);
  BagInspection out;
  out.summary = reader.summary();
  try {
    out.streams = reader.Resolve(rig.lidar, rig.motor_stream);
  } catch (const Error& e) {
    if (e.code() != ErrorCode::kInvalidInput) throw;
    out.streams_error = e.what();
    return out;
  }
  const BagStreams& s = *out.streams;

  // LiDAR: rates, points, how times read, and the time span of the default window.
  std::vector<double> latency;
  std::size_t messages = 0;
  double first_t = HUGE_VAL, last_t = -HUGE_VAL;
  constexpr std::size_t kDefaultWindow = InputConfig{}.max_points;
  double window_end_t = NAN;
  reader.ForEachLidarFrame(
      s,
      rig.lidar,
      -HUGE_VAL,
      HUGE_VAL,
      [&](LidarFrame& f) {
        ++messages;
        out.dropped_zero += f.dropped_zero;
        if (f.scan.size() == 0) return true;
        const auto [lo, hi] = std::minmax_element(f.scan.times.begin(), f.scan.times.end());
        first_t = std::min(first_t, *lo);
        last_t = std::max(last_t, *hi);
        latency.push_back(f.receive_s - *hi);
        const std::size_t before = out.lidar_points;
        out.lidar_points += f.scan.size();
        if (before < kDefaultWindow && out.lidar_points >= kDefaultWindow)
          window_end_t = f.scan.times[kDefaultWindow - before - 1];
        return true;
      },
      &out.time,
      progress);
  const BagTopic* lt = nullptr;
  for (const BagTopic& t : out.summary.topics)
    if (t.name == s.lidar_topic) lt = &t;
  if (lt && lt->last_s > lt->first_s)
    out.lidar_rate_hz = static_cast<double>(lt->messages - 1) / (lt->last_s - lt->first_s);
  out.points_per_message =
      messages ? static_cast<double>(out.lidar_points) / static_cast<double>(messages) : 0.0;
  out.lidar_latency_s = Median(latency);
  if (out.lidar_points > 0) out.lidar_point_span_s = last_t - first_t;
  if (out.lidar_points == 0) out.warnings.push_back("the LiDAR topic holds no valid point");
  if (out.dropped_zero > 0) {
    out.warnings.push_back(std::to_string(out.dropped_zero) +
                           " no-return (0, 0, 0) points (dropped when reading)");
  }

  const std::vector<MotorMessage> motor =
      reader.ReadMotor(s, rig.motor_stream, -HUGE_VAL, HUGE_VAL);
  if (motor.empty()) {
    out.warnings.push_back("the motor topic " + s.motor_topic + " has no message");
    return out;
  }
  InspectMotor(motor, s, rig, rig_given, &out);

  // Clocks: LiDAR point times and motor stamps against the bag's receive times.
  const double motor_stamp_minus_receive = -out.motor_latency_s;
  out.stamp_offset_s = -out.lidar_latency_s - motor_stamp_minus_receive;
  if (std::abs(out.lidar_latency_s) > 1.0) {
    out.warnings.push_back(Format(
        "LiDAR point times are %.3f s away from the bag's receive times: the LiDAR clock is "
        "not the ROS clock (not time-synchronised, counting from power-on?) or the time unit "
        "is wrong (lidar.time_unit)",
        -out.lidar_latency_s));
  }
  if (std::abs(out.stamp_offset_s) > 0.5) {
    out.warnings.push_back(
        Format("LiDAR and motor stamps are %.3f s apart: the two streams are on different clocks; "
               "calibration needs one clock (try lidar.livox_time_base: header, or motor.stamp: "
               "receive)",
               out.stamp_offset_s));
  } else if (std::abs(out.stamp_offset_s) > 0.005) {
    out.warnings.push_back(
        Format("LiDAR-to-encoder stamp offset of %.1f ms: estimate it with "
               "--time-offset on (the motor speed must vary) or set "
               "motor.time_offset_s",
               out.stamp_offset_s * 1e3));
  }
  // Does the default window (the first 500k points) see a full turn?
  if (std::isfinite(window_end_t) && out.motor_rate_hz > 0.0) {
    std::string units;
    const EncoderSamples enc = ToEncoderSamples(motor, s.motor_stamp);
    if (enc.size() >= 2) {
      const MotorTrajectory traj(enc, ModelFor(s, rig, rig_given, &units));
      double a = 0, b = 0, w = 0;
      const double t0 = first_t + rig.motor.time_offset_s,
                   t1 = window_end_t + rig.motor.time_offset_s;
      if (traj.Interpolate(t0, HUGE_VAL, &a, &w) && traj.Interpolate(t1, HUGE_VAL, &b, &w) &&
          std::abs(b - a) < 0.95 * 2.0 * kPi) {
        out.warnings.push_back(
            Format("the default window (the first %.0f points, %.2f s) covers %.0f deg of motor "
                   "rotation, less than a full panorama: raise input.max_points or use --duration",
                   static_cast<double>(kDefaultWindow),
                   t1 - t0,
                   RadToDeg(std::abs(b - a))));
      }
    }
  }
  return out;
}

}  // namespace limo
