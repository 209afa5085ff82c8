// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "input.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include "limo/bag/bag.hpp"
#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/pipeline/preprocess.hpp"

namespace limo::cli {

bool StderrIsTerminal() { return isatty(STDERR_FILENO) != 0; }

ProgressBar::ProgressBar(std::string label, bool enabled)
    : label_(std::move(label)), enabled_(enabled) {}

ProgressBar::~ProgressBar() { Clear(); }

void ProgressBar::Update(double fraction) {
  if (!enabled_) return;
  const int percent = static_cast<int>(std::floor(100.0 * std::clamp(fraction, 0.0, 1.0)));
  if (percent == last_percent_) return;
  last_percent_ = percent;
  constexpr int kWidth = 30;
  const int filled = percent * kWidth / 100;
  std::fprintf(stderr,
               "\r%s [%s%s] %3d%%",
               label_.c_str(),
               std::string(static_cast<std::size_t>(filled), '#').c_str(),
               std::string(static_cast<std::size_t>(kWidth - filled), ' ').c_str(),
               percent);
  std::fflush(stderr);
  drawn_ = true;
}

std::function<void(double)> ProgressBar::Callback() {
  if (!enabled_) return {};
  return [this](double f) { Update(f); };
}

void ProgressBar::Clear() {
  if (!drawn_) return;
  std::fprintf(stderr, "\r%s\r", std::string(label_.size() + 40, ' ').c_str());
  std::fflush(stderr);
  drawn_ = false;
  last_percent_ = -1;
}

Rig WithOverrides(Rig rig, const InputOptions& o) {
  if (!o.lidar_topic.empty()) rig.lidar.topic = o.lidar_topic;
  if (!o.motor_topic.empty()) rig.motor_stream.topic = o.motor_topic;
  if (!o.time_field.empty()) rig.lidar.time_field = o.time_field;
  if (!o.time_unit.empty() && !FromString(o.time_unit, &rig.lidar.time_unit))
    throw Error(ErrorCode::kInvalidConfig, "--time-unit must be auto, s, ms, us or ns");
  return rig;
}

InputConfig WithOverrides(InputConfig c, const InputOptions& o) {
  if (o.start >= 0.0) c.start_s = o.start;
  if (o.duration >= 0.0) c.duration_s = o.duration;
  if (o.max_points >= 0) c.max_points = static_cast<std::size_t>(o.max_points);
  return c;
}

void CheckSources(const InputOptions& o) {
  const bool files = !o.points.empty() || !o.encoder.empty();
  if (!o.bag.empty() && files)
    throw Error(ErrorCode::kInvalidConfig,
                "give either --bag or --points with --encoder, not both");
  if (o.bag.empty() && (o.points.empty() || o.encoder.empty()))
    throw Error(ErrorCode::kInvalidConfig, "give --bag, or --points with --encoder");
}

LoadedInput LoadInput(const InputOptions& o,
                      const Rig& rig,
                      const InputConfig& input,
                      bool show_progress) {
  CheckSources(o);
  LoadedInput in;
  std::ostringstream d;
  if (!o.bag.empty()) {
    in.source = o.bag;
    ProgressBar bar("reading " + o.bag, show_progress);
    BagData data = ReadBag(o.bag, rig, input, bar.Callback());
    bar.Clear();
    const BagReadInfo& i = data.info;
    for (const std::string& w : i.warnings) std::fprintf(stderr, "warning: %s\n", w.c_str());
    d << "read " << i.points << " points from " << i.lidar_messages << " " << i.streams.lidar_topic
      << " messages (" << i.streams.lidar_datatype << ", time " << i.time.field << " "
      << i.time.datatype << " in " << i.time.unit << ", " << i.time.reference << "; "
      << i.dropped_zero << " no-return and " << i.dropped_nonfinite << " non-finite points dropped"
      << (i.stopped_at_max_points ? "; stopped at input.max_points" : "") << ") and "
      << data.encoder.size() << " samples of " << i.streams.motor_topic << " ("
      << i.streams.motor_datatype << ", " << ToString(i.streams.motor_stamp) << " stamps"
      << (i.motor_duplicates
              ? ", " + std::to_string(i.motor_duplicates) + " repeated stamps dropped"
              : "")
      << ")";
    in.scan = std::move(data.scan);
    in.encoder = std::move(data.encoder);
    in.details = d.str();
    return in;
  }
  in.source = o.points;
  PointReadOptions ro;
  ro.time_field = rig.lidar.time_field;
  ro.time_unit = rig.lidar.time_unit;
  PointReadInfo info;
  in.scan = SelectWindow(ReadPointCloud(o.points, ro, &info), input);
  in.encoder = ReadEncoderCsv(o.encoder);
  d << "read " << info.points_in_file << " points (" << info.format << ", time field '"
    << info.time_field << "' in " << info.time_unit << ", " << info.dropped_zero
    << " no-return zeros dropped), kept " << in.scan.size() << " in the input window, and "
    << in.encoder.size() << " encoder samples";
  in.details = d.str();
  return in;
}

void InputOptions::Add(CLI::App* c) {
  c->add_option("--points", points, "scan: PCD (ascii/binary/binary_compressed) or PLY");
  c->add_option("--encoder", encoder, "encoder CSV with header time,angle");
  c->add_option("--bag",
                bag,
                "bag with the LiDAR and motor topics (instead of files): a ROS 1 .bag, a rosbag2 "
                "directory, or an .mcap or .db3 file");
  c->add_option(
      "--lidar-topic", lidar_topic, "bag LiDAR topic (default: rig lidar.topic, or the only one)");
  c->add_option(
      "--motor-topic", motor_topic, "bag motor topic (default: rig motor.topic, or the only one)");
  c->add_option("--time-field",
                time_field,
                "per-point time field (default: rig lidar.time_field, or detected)");
  c->add_option("--time-unit", time_unit, "auto|s|ms|us|ns (auto: integers are ns)")
      ->check(CLI::IsMember({"auto", "s", "ms", "us", "ns"}));
  c->add_option("--start",
                start,
                "[s] skip this much from the start (bag: of the bag; files: of the first point)");
  c->add_option("--duration", duration, "[s] read this much (0: to the end)");
  c->add_option(
      "--max-points", max_points, "keep the first N points (0: all; default input.max_points)");
}

void RecordingsOptions::Add(CLI::App* c) {
  c->add_option("--points",
                points,
                "scan: PCD (ascii/binary/binary_compressed) or PLY; repeat with --encoder for a "
                "joint calibration of several recordings");
  c->add_option("--encoder", encoders, "encoder CSV with header time,angle (one per --points)");
  c->add_option("--bag",
                bags,
                "bag with the LiDAR and motor topics (instead of files): a ROS 1 .bag, a rosbag2 "
                "directory, or an .mcap or .db3 file; repeat for a joint calibration");
  c->add_option("--lidar-topic",
                lidar_topics,
                "bag LiDAR topic (default: rig lidar.topic, or the only one); once, or once per "
                "--bag");
  c->add_option("--motor-topic",
                motor_topics,
                "bag motor topic (default: rig motor.topic, or the only one); once, or once per "
                "--bag");
  c->add_option("--time-field",
                time_field,
                "per-point time field (default: rig lidar.time_field, or detected)");
  c->add_option("--time-unit", time_unit, "auto|s|ms|us|ns (auto: integers are ns)")
      ->check(CLI::IsMember({"auto", "s", "ms", "us", "ns"}));
  c->add_option("--start",
                starts,
                "[s] skip this much from the start (bag: of the bag; files: of the first point); "
                "once, or once per recording");
  c->add_option(
      "--duration", durations, "[s] read this much (0: to the end); once, or once per recording");
  c->add_option(
      "--max-points", max_points, "keep the first N points (0: all; default input.max_points)");
}

namespace {

// The value of a per-recording option for recording i of n: given once (for all) or n times.
template <class T>
T PerRecording(const std::vector<T>& values,
               std::size_t i,
               std::size_t n,
               const char* flag,
               const char* what,
               T fallback) {
  if (values.empty()) return fallback;
  if (values.size() == 1) return values.front();
  if (values.size() != n)
    throw Error(ErrorCode::kInvalidConfig,
                Format("%s is given %zu times for %zu %s: give it once (for all) or once per "
                       "%s, in order (the --points files first, then the --bag files)",
                       flag,
                       values.size(),
                       n,
                       n == 1 ? what : (std::string(what) + "s").c_str(),
                       what));
  return values[i];
}

}  // namespace

std::vector<InputOptions> RecordingsOptions::Split() const {
  if (points.size() != encoders.size())
    throw Error(ErrorCode::kInvalidConfig,
                Format("give one --encoder per --points (got %zu --points and %zu --encoder)",
                       points.size(),
                       encoders.size()));
  const std::size_t n = points.size() + bags.size();
  if (n == 0) throw Error(ErrorCode::kInvalidConfig, "give --bag, or --points with --encoder");
  if (bags.empty() && (!lidar_topics.empty() || !motor_topics.empty()))
    throw Error(ErrorCode::kInvalidConfig, "--lidar-topic and --motor-topic need a --bag");
  std::vector<InputOptions> out(n);
  for (std::size_t i = 0; i < n; ++i) {
    InputOptions& o = out[i];
    if (i < points.size()) {
      o.points = points[i];
      o.encoder = encoders[i];
    } else {
      const std::size_t b = i - points.size();
      o.bag = bags[b];
      o.lidar_topic =
          PerRecording(lidar_topics, b, bags.size(), "--lidar-topic", "bag", std::string());
      o.motor_topic =
          PerRecording(motor_topics, b, bags.size(), "--motor-topic", "bag", std::string());
    }
    o.time_field = time_field;
    o.time_unit = time_unit;
    o.start = PerRecording(starts, i, n, "--start", "recording", -1.0);
    o.duration = PerRecording(durations, i, n, "--duration", "recording", -1.0);
    o.max_points = max_points;
  }
  return out;
}

}  // namespace limo::cli
