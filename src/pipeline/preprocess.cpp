// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/preprocess.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <utility>

#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "pipeline/drop_counts.hpp"

namespace limo {

namespace {

enum class Verdict : std::uint8_t { kKeep, kNonFinite, kRange, kNoEncoder, kCrop, kSpeed };

/// Where Preprocess counts each reason (kKeep: kept).
constexpr detail::DropCounter<Verdict, PreprocessStats> kDropCounters[] = {
    {Verdict::kNonFinite, &PreprocessStats::nonfinite},
    {Verdict::kRange, &PreprocessStats::range},
    {Verdict::kNoEncoder, &PreprocessStats::no_encoder},
    {Verdict::kCrop, &PreprocessStats::cropped},
    {Verdict::kSpeed, &PreprocessStats::speed},
};

/// Everything a point's verdict depends on besides the point.
struct Filter {
  const MotorTrajectory& motor;
  double offset;  ///< [s] time offset of the angle lookup
  double margin;  ///< [s] distance kept from either end of the encoder span
  const PreprocessConfig& config;
  Eigen::Matrix3d R_motor_lidar;  ///< initial guess, for the base-frame crop boxes
  Eigen::Vector3d t_motor_lidar;
};

bool Inside(const CropBox& b, const Eigen::Vector3d& p) {
  for (int a = 0; a < 3; ++a)
    if (!(p[a] >= b.min_m[a] && p[a] <= b.max_m[a])) return false;
  return true;
}

/// Inside any crop box: `lidar` boxes at p_L, `base` boxes at p_B under the initial guess.
bool Cropped(const Filter& f, const Eigen::Vector3d& p_lidar, double theta) {
  bool have_base = false;
  Eigen::Vector3d p_base;
  for (const CropBox& b : f.config.crop_boxes) {
    if (b.frame == CropFrame::kLidar) {
      if (Inside(b, p_lidar)) return true;
      continue;
    }
    if (!have_base) {
      p_base = RotZ(theta) * (f.R_motor_lidar * p_lidar + f.t_motor_lidar);
      have_base = true;
    }
    if (Inside(b, p_base)) return true;
  }
  return false;
}

Verdict Classify(const Filter& f,
                 const Eigen::Vector3d& p,
                 double t,
                 double* theta,
                 double* omega,
                 std::size_t* hint) {
  const PreprocessConfig& c = f.config;
  if (!p.allFinite() || !std::isfinite(t)) return Verdict::kNonFinite;
  const double r = p.norm();
  if (r < c.min_range_m || r > c.max_range_m) return Verdict::kRange;
  const double te = t + f.offset;
  if (te - f.margin < f.motor.start_time() || te + f.margin > f.motor.end_time())
    return Verdict::kNoEncoder;
  if (!f.motor.Interpolate(te, c.max_encoder_gap_s, theta, omega, hint)) return Verdict::kNoEncoder;
  if (!c.crop_boxes.empty() && Cropped(f, p, *theta)) return Verdict::kCrop;
  if (c.max_motor_speed_rad_s > 0.0 && std::abs(*omega) > c.max_motor_speed_rad_s)
    return Verdict::kSpeed;
  return Verdict::kKeep;
}

// cos/sin of every theta, and the mean speed.
void RefreshDerived(PreparedScan* scan) {
  const std::size_t n = scan->size();
  scan->cos_theta.resize(n);
  scan->sin_theta.resize(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 8192), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      scan->cos_theta[i] = std::cos(scan->theta[i]);
      scan->sin_theta[i] = std::sin(scan->theta[i]);
    }
  });
  double sum = 0.0;
  for (double w : scan->omega) sum += w;
  scan->mean_omega = n ? sum / static_cast<double>(n) : 0.0;
}

}  // namespace

Scan SelectWindow(const Scan& scan, const InputConfig& config, double origin_s) {
  const std::size_t n = scan.size();
  if (scan.times.size() != n)
    throw Error(ErrorCode::kInvalidInput, "scan: points and times differ in length");
  double t0 = origin_s;
  if (std::isnan(t0)) {
    t0 = std::numeric_limits<double>::infinity();
    for (double t : scan.times)
      if (std::isfinite(t)) t0 = std::min(t0, t);
  }
  const double begin = t0 + config.start_s;
  const double end =
      config.duration_s > 0.0 ? begin + config.duration_s : std::numeric_limits<double>::infinity();
  const bool all = config.start_s <= 0.0 && config.duration_s <= 0.0 &&
                   (config.max_points == 0 || config.max_points >= n);
  if (all) return scan;
  const bool with_intensity = scan.intensity.size() == n;
  Scan out;
  const std::size_t cap = config.max_points ? std::min(config.max_points, n) : n;
  out.points.reserve(cap);
  out.times.reserve(cap);
  if (with_intensity) out.intensity.reserve(cap);
  for (std::size_t i = 0; i < n && out.size() < cap; ++i) {
    const double t = scan.times[i];
    if (std::isfinite(t) && (t < begin || t >= end)) continue;
    out.points.push_back(scan.points[i]);
    out.times.push_back(t);
    if (with_intensity) out.intensity.push_back(scan.intensity[i]);
  }
  return out;
}

Coverage MeasureCoverage(const Scan& scan, const MotorTrajectory& motor, double time_offset_s) {
  Coverage c;
  c.point_start = std::numeric_limits<double>::infinity();
  c.point_end = -std::numeric_limits<double>::infinity();
  for (double t : scan.times) {
    if (!std::isfinite(t)) continue;
    ++c.points;
    c.point_start = std::min(c.point_start, t);
    c.point_end = std::max(c.point_end, t);
    const double te = t + time_offset_s;
    if (te < motor.start_time()) ++c.before;
    if (te > motor.end_time()) ++c.after;
  }
  if (c.points == 0) c.point_start = c.point_end = 0.0;
  return c;
}

void CheckCoverage(const Scan& scan,
                   const MotorTrajectory& motor,
                   double time_offset_s,
                   double max_uncovered_fraction) {
  const Coverage c = MeasureCoverage(scan, motor, time_offset_s);
  if (c.uncovered_fraction() <= max_uncovered_fraction) return;
  throw Error(ErrorCode::kInvalidInput,
              Format("the encoder does not cover the LiDAR's time span: points %.6f..%.6f s "
                     "(%.3f s), encoder samples %.6f..%.6f s (%.3f s, time offset %.4f s); %zu of "
                     "%zu points (%.1f %%) have no motor angle (%zu before the first sample, %zu "
                     "after the last). %s",
                     c.point_start,
                     c.point_end,
                     c.point_end - c.point_start,
                     motor.start_time(),
                     motor.end_time(),
                     motor.end_time() - motor.start_time(),
                     time_offset_s,
                     c.before + c.after,
                     c.points,
                     100.0 * c.uncovered_fraction(),
                     c.before,
                     c.after,
                     c.point_end < motor.start_time() || c.point_start > motor.end_time()
                         ? "The spans do not overlap: the two streams are probably stamped by "
                           "different clocks or in different units."
                         : "Select a window the encoder covers (--start / --duration, "
                           "input.start_s / input.duration_s) or raise "
                           "input.max_uncovered_fraction."));
}

void CheckPlausibility(const Scan& scan,
                       const MotorTrajectory& motor,
                       const MotorModel& model,
                       const PreprocessConfig& preprocess,
                       const InputConfig& input) {
  const std::vector<double>& t = motor.times();
  const double span = t.back() - t.front();
  const double travel = std::abs(motor.thetas().back() - motor.thetas().front());
  const double speed = span > 0.0 ? travel / span : 0.0;
  if (speed > preprocess.max_plausible_speed_rad_s) {
    const char* cause = model.units == AngleUnits::kRad
                            ? "are the angles degrees declared as radians (motor.units: deg)?"
                        : model.units == AngleUnits::kCounts
                            ? "is motor.counts_per_rev right?"
                            : "are the angles in the units motor.units says?";
    throw Error(ErrorCode::kInvalidInput,
                Format("implausible encoder: a mean speed of %.1f rad/s (%.0f rpm) over %.3f s; %s "
                       "(limit preprocess.max_plausible_speed_rad_s = %.0f rad/s)",
                       speed,
                       speed * 60.0 / kTwoPi,
                       span,
                       cause,
                       preprocess.max_plausible_speed_rad_s));
  }
  // Time units: spans that differ by a power of 1000 with no overlap are a unit mix-up.
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (double v : scan.times) {
    if (!std::isfinite(v)) continue;
    lo = std::min(lo, v);
    hi = std::max(hi, v);
  }
  if (std::isfinite(lo) && hi > lo && span > 0.0) {
    const double mid_p = 0.5 * (lo + hi), mid_e = 0.5 * (t.front() + t.back());
    const bool disjoint = hi < t.front() || lo > t.back();
    for (const auto& [factor, unit] : {std::pair<double, const char*>{1e3, "milliseconds"},
                                       {1e6, "microseconds"},
                                       {1e9, "nanoseconds"}}) {
      for (const bool encoder_bigger : {true, false}) {
        const double ratio = encoder_bigger ? mid_e / mid_p : mid_p / mid_e;
        if (!disjoint || !(ratio > 0.5 * factor && ratio < 2.0 * factor)) continue;
        throw Error(
            ErrorCode::kInvalidInput,
            Format("the %s times look like %s read as seconds: points %.6g..%.6g, encoder "
                   "%.6g..%.6g (a factor of about %.0e); %s",
                   encoder_bigger ? "encoder" : "point",
                   unit,
                   lo,
                   hi,
                   t.front(),
                   t.back(),
                   factor,
                   encoder_bigger ? "the encoder CSV's time column must be seconds"
                                  : "set the point time unit (--time-unit, lidar.time_unit)"));
      }
    }
  }
  // Encoder gaps: points in gaps longer than max_encoder_gap_s have no trustworthy angle.
  std::size_t in_gap = 0, finite = 0, hint = 0;
  double theta = 0.0, omega = 0.0, worst_gap = 0.0, worst_at = 0.0;
  for (std::size_t k = 1; k < t.size(); ++k) {
    if (t[k] - t[k - 1] > worst_gap) {
      worst_gap = t[k] - t[k - 1];
      worst_at = t[k - 1];
    }
  }
  if (worst_gap <= preprocess.max_encoder_gap_s) return;
  for (double v : scan.times) {
    if (!std::isfinite(v)) continue;
    const double te = v + model.time_offset_s;
    if (te < t.front() || te > t.back()) continue;
    ++finite;
    if (!motor.Interpolate(te, preprocess.max_encoder_gap_s, &theta, &omega, &hint)) ++in_gap;
  }
  if (finite > 0 &&
      static_cast<double>(in_gap) > input.max_uncovered_fraction * static_cast<double>(finite)) {
    throw Error(
        ErrorCode::kInvalidInput,
        Format("the encoder has gaps: %zu of %zu points (%.1f %%) fall in gaps longer than "
               "preprocess.max_encoder_gap_s = %.3f s (the longest: %.3f s at %.3f s); check "
               "the encoder's connection and rate, or select a window without gaps",
               in_gap,
               finite,
               100.0 * static_cast<double>(in_gap) / static_cast<double>(finite),
               preprocess.max_encoder_gap_s,
               worst_gap,
               worst_at));
  }
}

PreparedScan Preprocess(const Scan& scan,
                        const MotorTrajectory& motor,
                        double time_offset_s,
                        double time_margin_s,
                        const PreprocessConfig& config,
                        const Extrinsic& T_motor_lidar,
                        PreprocessStats* stats) {
  const std::size_t n = scan.size();
  if (scan.times.size() != n)
    throw Error(ErrorCode::kInvalidInput, "scan: points and times differ in length");
  const Filter filter{motor,
                      time_offset_s,
                      time_margin_s,
                      config,
                      T_motor_lidar.Rotation(),
                      T_motor_lidar.translation};
  std::vector<Verdict> verdict(n);
  std::vector<double> theta(n), omega(n);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& r) {
    std::size_t hint = 0;
    for (std::size_t i = r.begin(); i != r.end(); ++i)
      verdict[i] = Classify(filter, scan.points[i], scan.times[i], &theta[i], &omega[i], &hint);
  });
  PreprocessStats s;
  s.input = n;
  PreparedScan out;
  out.time_offset_s = time_offset_s;
  const auto kept =
      static_cast<std::size_t>(std::count(verdict.begin(), verdict.end(), Verdict::kKeep));
  out.p_lidar.reserve(kept);
  out.time.reserve(kept);
  out.theta.reserve(kept);
  out.omega.reserve(kept);
  out.source.reserve(kept);
  for (std::size_t i = 0; i < n; ++i) {
    if (detail::CountDropped(kDropCounters, verdict[i], &s)) continue;
    out.p_lidar.push_back(scan.points[i]);
    out.time.push_back(scan.times[i]);
    out.theta.push_back(theta[i]);
    out.omega.push_back(omega[i]);
    out.source.push_back(static_cast<std::uint32_t>(i));
  }
  s.kept = out.size();
  RefreshDerived(&out);
  if (stats) *stats = s;
  return out;
}

void UpdateMotorAngles(const MotorTrajectory& motor, double time_offset_s, PreparedScan* scan) {
  const std::size_t n = scan->size();
  const double huge_gap = std::numeric_limits<double>::infinity();
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 4096), [&](const auto& r) {
    std::size_t hint = 0;
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      // Preprocess kept a margin, so the shifted time stays inside the span.
      motor.Interpolate(
          scan->time[i] + time_offset_s, huge_gap, &scan->theta[i], &scan->omega[i], &hint);
    }
  });
  scan->time_offset_s = time_offset_s;
  RefreshDerived(scan);
}

SpeedProfile MeasureSpeed(const PreparedScan& scan) {
  SpeedProfile p;
  const std::size_t n = scan.size();
  if (n == 0) return p;
  double sum = 0.0, sum2 = 0.0, lo = scan.omega[0], hi = scan.omega[0];
  for (double w : scan.omega) {
    sum += w;
    sum2 += w * w;
    lo = std::min(lo, w);
    hi = std::max(hi, w);
  }
  p.mean = sum / static_cast<double>(n);
  p.stddev = std::sqrt(std::max(0.0, sum2 / static_cast<double>(n) - p.mean * p.mean));
  p.variation = std::abs(p.mean) > 1e-9 ? p.stddev / std::abs(p.mean) : 0.0;
  p.both_directions = lo < -1e-3 && hi > 1e-3;
  return p;
}

}  // namespace limo
