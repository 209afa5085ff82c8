// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// `limo inspect`, `limo extract` and `limo assemble`.
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>

#include "commands.hpp"
#include "input.hpp"
#include "limo/bag/bag.hpp"
#include "limo/core/error.hpp"
#include "limo/core/units.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo::cli {
namespace {

/// The cloud format from the file name: .ply is PLY binary, anything else PCD binary.
CloudFormat FormatFor(const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  return ext == ".ply" ? CloudFormat::kPlyBinary : CloudFormat::kPcdBinary;
}

Rig RigOrDefault(const std::string& path) { return path.empty() ? Rig{} : ReadRig(path); }

}  // namespace

// ---------------------------------------------------------------------------------------------
// inspect
// ---------------------------------------------------------------------------------------------

void AddInspect(CLI::App* app, InspectOptions* o) {
  CLI::App* c = app->add_subcommand(
      "inspect",
      "summarise a bag (ROS 1 or ROS 2): topics, rates, motor speed, clocks, and warnings");
  c->add_option("bag", o->bag, "a ROS 1 .bag, a rosbag2 directory, or an .mcap or .db3 file")
      ->required();
  c->add_option("--rig", o->rig, "rig YAML (topics, time settings and motor units)");
  c->add_option("--lidar-topic", o->lidar_topic, "LiDAR topic (default: the only one)");
  c->add_option("--motor-topic", o->motor_topic, "motor topic (default: the only one)");
}

int RunInspect(const InspectOptions& o) {
  InputOptions in;
  in.lidar_topic = o.lidar_topic;
  in.motor_topic = o.motor_topic;
  const Rig rig = WithOverrides(RigOrDefault(o.rig), in);
  ProgressBar bar("reading " + o.bag, StderrIsTerminal());
  const BagInspection r = InspectBag(o.bag, rig, !o.rig.empty(), bar.Callback());
  bar.Clear();
  const BagSummary& s = r.summary;
  std::printf("bag %s (%s): %.1f MB, %zu messages, %.3f s (%.3f to %.3f)\n",
              s.path.c_str(),
              s.format == bag::StorageFormat::kRos1   ? "ROS 1"
              : s.format == bag::StorageFormat::kMcap ? "ROS 2, MCAP"
                                                      : "ROS 2, sqlite3",
              static_cast<double>(s.file_bytes) / 1e6,
              s.messages,
              s.duration_s(),
              s.start_s,
              s.end_s);
  for (const std::string& w : s.warnings) std::printf("  warning: %s\n", w.c_str());
  std::printf("\n  %-28s %-36s %9s %9s  %s\n", "topic", "type", "messages", "rate Hz", "use");
  for (const BagTopic& t : s.topics) {
    const double span = t.last_s - t.first_s;
    const double rate = span > 0.0 ? static_cast<double>(t.messages - 1) / span : 0.0;
    std::string use = t.lidar ? "LiDAR" : t.motor ? "motor" : "";
    if (r.streams && t.name == r.streams->lidar_topic) use = "LiDAR (selected)";
    if (r.streams && t.name == r.streams->motor_topic) use = "motor (selected)";
    std::printf("  %-28s %-36s %9zu %9.2f  %s\n",
                t.name.c_str(),
                t.datatype.c_str(),
                t.messages,
                rate,
                use.c_str());
  }
  if (!r.streams) {
    std::printf("\n  streams: %s\n", r.streams_error.c_str());
    return kExitInput;
  }
  const BagStreams& st = *r.streams;
  std::printf("\n  LiDAR %s: %.1f Hz, %.0f points per message, %zu points over %.3f s\n",
              st.lidar_topic.c_str(),
              r.lidar_rate_hz,
              r.points_per_message,
              r.lidar_points,
              r.lidar_point_span_s);
  std::printf("    point time: %s (%s) in %s, %s; receive time - last point time: %.1f ms\n",
              r.time.field.c_str(),
              r.time.datatype.c_str(),
              r.time.unit.c_str(),
              r.time.reference.c_str(),
              r.lidar_latency_s * 1e3);
  std::printf("  motor %s: %.1f Hz, %s stamps, largest gap %.1f ms\n",
              st.motor_topic.c_str(),
              r.motor_rate_hz,
              ToString(st.motor_stamp),
              r.motor_max_gap_s * 1e3);
  std::printf("    speed (units %s): mean %.3f rad/s (%.2f rpm), min %.3f, max %.3f rad/s, %s\n",
              r.motor_units_assumed.c_str(),
              r.motor_speed_mean,
              r.motor_speed_mean * 60.0 / kTwoPi,
              r.motor_speed_min,
              r.motor_speed_max,
              r.motor_direction.c_str());
  std::printf("    rotation over the bag: %.1f deg (%.2f turns)\n",
              RadToDeg(r.motor_rotation_rad),
              r.motor_rotation_rad / kTwoPi);
  if (st.motor_stamp == StampSource::kHeader)
    std::printf("    receive time - header stamp: %.1f ms\n", r.motor_latency_s * 1e3);
  std::printf("  LiDAR-to-encoder stamp offset: %.1f ms\n", r.stamp_offset_s * 1e3);
  if (r.warnings.empty()) {
    std::printf("\n  no warnings\n");
  } else {
    std::printf("\n");
    for (const std::string& w : r.warnings) std::printf("  warning: %s\n", w.c_str());
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// extract
// ---------------------------------------------------------------------------------------------

void AddExtract(CLI::App* app, ExtractOptions* o) {
  CLI::App* c = app->add_subcommand(
      "extract", "write a bag's LiDAR points (with times) and encoder stream as plain files");
  c->add_option("bag", o->in.bag, "a ROS 1 .bag, a rosbag2 directory, or an .mcap or .db3 file")
      ->required();
  c->add_option("--out", o->out, "output directory (points.pcd|ply, encoder.csv, rig.yaml)")
      ->capture_default_str();
  c->add_option("--rig", o->rig, "rig YAML (topics, time settings); copied to the output");
  c->add_option("--format",
                o->format,
                "pcd-ascii | pcd-binary | pcd-binary-compressed | ply-ascii | ply-binary")
      ->capture_default_str();
  c->add_option("--lidar-topic", o->in.lidar_topic, "LiDAR topic (default: the only one)");
  c->add_option("--motor-topic", o->in.motor_topic, "motor topic (default: the only one)");
  c->add_option("--time-field", o->in.time_field, "PointCloud2 time field (default: detected)");
  c->add_option("--time-unit", o->in.time_unit, "auto|s|ms|us|ns")
      ->check(CLI::IsMember({"auto", "s", "ms", "us", "ns"}));
  c->add_option("--start", o->in.start, "[s] from the bag's start");
  c->add_option("--duration", o->in.duration, "[s] (default: to the end)");
  c->add_option("--max-points", o->in.max_points, "stop after N points (default 0: all)");
  c->add_flag("--quiet,-q", o->quiet, "print nothing but errors");
}

int RunExtract(const ExtractOptions& o) {
  const Rig rig = WithOverrides(RigOrDefault(o.rig), o.in);
  InputConfig window;
  window.max_points = 0;  // everything unless asked
  window = WithOverrides(window, o.in);
  const CloudFormat format = CloudFormatFromString(o.format);
  std::error_code ec;
  std::filesystem::create_directories(o.out, ec);
  if (ec) throw Error(ErrorCode::kIo, "cannot create directory " + o.out + ": " + ec.message());
  const bool ply = format == CloudFormat::kPlyAscii || format == CloudFormat::kPlyBinary;
  const std::string points_path = o.out + (ply ? "/points.ply" : "/points.pcd");
  const std::string encoder_path = o.out + "/encoder.csv";
  const std::string rig_path = o.out + "/rig.yaml";

  const BagReader reader(o.in.bag);
  const BagStreams streams = reader.Resolve(rig.lidar, rig.motor_stream);
  const auto [begin, end] = reader.Window(window.start_s, window.duration_s);
  PointCloudWriter writer(points_path, format);
  ProgressBar bar("extracting " + o.in.bag, StderrIsTerminal() && !o.quiet);
  std::size_t messages = 0, zero = 0, nonfinite = 0;
  double first_receive = NAN, last_receive = NAN;
  TimeInterpretation time;
  reader.ForEachLidarFrame(
      streams,
      rig.lidar,
      begin,
      end,
      [&](LidarFrame& f) {
        ++messages;
        if (std::isnan(first_receive)) first_receive = f.receive_s;
        last_receive = f.receive_s;
        zero += f.dropped_zero;
        nonfinite += f.dropped_nonfinite;
        if (window.max_points) {
          const std::size_t room = window.max_points - writer.points();
          if (f.scan.size() > room) {
            f.scan.points.resize(room);
            f.scan.times.resize(room);
            f.scan.intensity.resize(room);
          }
        }
        writer.Append(f.scan);
        return !(window.max_points && writer.points() >= window.max_points);
      },
      &time,
      bar.Callback());
  bar.Clear();
  if (writer.points() == 0)
    throw Error(ErrorCode::kInvalidInput, "bag " + o.in.bag + ": no LiDAR point in the window");
  std::size_t duplicates = 0;
  const EncoderSamples encoder = ToEncoderSamples(
      reader.ReadMotor(streams, rig.motor_stream, first_receive - 2.0, last_receive + 2.0),
      streams.motor_stamp,
      &duplicates);
  if (encoder.size() < 2) {
    throw Error(ErrorCode::kInvalidInput,
                "bag " + o.in.bag + ": the motor topic " + streams.motor_topic +
                    " has fewer than 2 messages around the LiDAR window");
  }
  writer.Close();
  WriteEncoderCsv(encoder_path, encoder);
  // The rig for the files: the given one (or defaults) with the stream settings that were used,
  // and the units the motor type records when no rig was given.
  Rig out = rig;
  out.lidar.topic = streams.lidar_topic;
  out.motor_stream.topic = streams.motor_topic;
  if (o.rig.empty() && streams.motor_type == MotorMessageType::kString)
    out.motor.units = AngleUnits::kDeg;
  WriteRig(rig_path, out);
  if (!o.quiet) {
    std::printf(
        "extracted %zu points from %zu %s messages (time %s %s in %s, %s; %zu no-return "
        "and %zu non-finite points dropped)\n",
        writer.points(),
        messages,
        streams.lidar_topic.c_str(),
        time.field.c_str(),
        time.datatype.c_str(),
        time.unit.c_str(),
        time.reference.c_str(),
        zero,
        nonfinite);
    std::printf(
        "  and %zu motor samples of %s (%s stamps%s)\n",
        encoder.size(),
        streams.motor_topic.c_str(),
        ToString(streams.motor_stamp),
        duplicates ? (", " + std::to_string(duplicates) + " repeated stamps dropped").c_str() : "");
    std::printf("  wrote %s %s %s\n", points_path.c_str(), encoder_path.c_str(), rig_path.c_str());
    if (o.rig.empty()) {
      std::printf(
          "  note: %s holds default extrinsic and motor values; edit it (motor.units, "
          "sign, the initial guess) before calibrating\n",
          rig_path.c_str());
    }
  }
  return kExitOk;
}

// ---------------------------------------------------------------------------------------------
// assemble
// ---------------------------------------------------------------------------------------------

void AddAssemble(CLI::App* app, AssembleOptions* o) {
  CLI::App* c = app->add_subcommand(
      "assemble",
      "the motor-compensated cloud in the base frame, as PCD/PLY and/or a new bag for odometry");
  o->in.Add(c);
  // assemble reads the whole window, not input.max_points (RunAssemble sets max_points 0).
  c->get_option("--max-points")
      ->description("stop after N points (default 0: all points of the window)");
  c->add_option("--rig", o->rig, "rig YAML (a calibration result)")->required();
  c->add_option("--cloud", o->cloud, "write the whole cloud here (.pcd or .ply, binary)");
  c->add_option("--out-bag",
                o->out_bag,
                "write a bag: every topic copied plus the base-frame PointCloud2 per LiDAR "
                "frame (needs --bag); .bag: ROS 1, .mcap / .db3: one rosbag2 storage file, "
                "otherwise a rosbag2 directory (or as --out-format says)");
  c->add_option("--out-format",
                o->out_format,
                "auto | ros1 | mcap | sqlite3 (auto: from the --out-bag name, else as the input: "
                "ROS 1 for a ROS 1 bag, a rosbag2 MCAP directory for ROS 2)")
      ->check(CLI::IsMember({"auto", "ros1", "mcap", "sqlite3"}))
      ->capture_default_str();
  c->add_option("--topic", o->topic, "topic of the base-frame clouds")->capture_default_str();
  c->add_option("--frame", o->frame, "frame_id of the base-frame clouds")->capture_default_str();
  c->add_option("--compression",
                o->compression,
                "output bag compression: ROS 1 none | lz4 | bz2 (default none); MCAP zstd | lz4 "
                "| none (default zstd)")
      ->check(CLI::IsMember({"none", "lz4", "bz2", "zstd"}));
  c->add_option("--min-range", o->min_range, "[m] drop closer points (0: keep all)")
      ->capture_default_str();
  c->add_option("--max-range", o->max_range, "[m] drop farther points (0: keep all)")
      ->capture_default_str();
  c->add_flag("--no-lidar-copy", o->no_lidar_copy, "do not copy the original LiDAR topic");
  c->add_option("--max-gap", o->max_gap, "[s] drop points in longer encoder gaps")
      ->capture_default_str();
  c->add_flag("--quiet,-q", o->quiet, "print nothing but errors");
}

int RunAssemble(const AssembleOptions& o) {
  CheckSources(o.in);
  if (o.cloud.empty() && o.out_bag.empty())
    throw Error(ErrorCode::kInvalidConfig, "give --cloud and/or --out-bag");
  if (!o.out_bag.empty() && o.in.bag.empty())
    throw Error(ErrorCode::kInvalidConfig, "--out-bag needs a bag input (--bag)");
  const Rig rig = WithOverrides(ReadRig(o.rig), o.in);
  const bool progress = StderrIsTerminal() && !o.quiet;
  if (!o.out_bag.empty()) {
    AssembleBagOptions ao;
    ao.topic = o.topic;
    ao.frame_id = o.frame;
    ao.copy_lidar = !o.no_lidar_copy;
    ao.compression = o.compression;
    if (o.out_format != "auto") {
      bag::StorageFormat f{};
      bag::StorageFormatFromString(o.out_format, &f);
      ao.format = f;
    }
    ao.max_encoder_gap_s = o.max_gap;
    ao.min_range_m = o.min_range;
    ao.max_range_m = o.max_range;
    ProgressBar bar("assembling " + o.in.bag, progress);
    const AssembleBagReport r = WriteAssembledBag(o.in.bag, o.out_bag, rig, ao, bar.Callback());
    bar.Clear();
    if (!o.quiet) {
      std::printf(
          "wrote %s: %zu base-frame clouds on %s (frame %s, %zu points; %zu without a "
          "motor angle dropped) and %zu other messages copied\n",
          o.out_bag.c_str(),
          r.frames,
          o.topic.c_str(),
          o.frame.c_str(),
          r.points,
          r.dropped_no_motor,
          r.copied);
    }
  }
  if (o.cloud.empty()) return kExitOk;
  InputConfig window;
  window.max_points = 0;  // the whole recording unless asked
  window = WithOverrides(window, o.in);
  PointCloudWriter writer(o.cloud, FormatFor(o.cloud));
  std::size_t dropped = 0;
  if (!o.in.bag.empty()) {
    const BagReader reader(o.in.bag);
    const BagStreams streams = reader.Resolve(rig.lidar, rig.motor_stream);
    const EncoderSamples encoder = ToEncoderSamples(
        reader.ReadMotor(streams, rig.motor_stream, -HUGE_VAL, HUGE_VAL), streams.motor_stamp);
    const MotorTrajectory motor(encoder, rig.motor);
    const auto [begin, end] = reader.Window(window.start_s, window.duration_s);
    ProgressBar bar("assembling " + o.in.bag, progress);
    reader.ForEachLidarFrame(
        streams,
        rig.lidar,
        begin,
        end,
        [&](LidarFrame& f) {
          std::size_t lost = 0;
          writer.Append(AssembleScan(f.scan, motor, rig, o.max_gap, &lost));
          dropped += lost;
          return !(window.max_points && writer.points() >= window.max_points);
        },
        nullptr,
        bar.Callback());
    bar.Clear();
  }
  if (o.in.bag.empty()) {
    const LoadedInput in = LoadInput(o.in, rig, window, false);
    const MotorTrajectory motor(in.encoder, rig.motor);
    writer.Append(AssembleScan(in.scan, motor, rig, o.max_gap, &dropped));
  }
  writer.Close();
  if (!o.quiet) {
    std::printf("wrote %s: %zu base-frame points (%zu without a motor angle dropped)\n",
                o.cloud.c_str(),
                writer.points(),
                dropped);
  }
  return kExitOk;
}

}  // namespace limo::cli
