// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The live logic the ROS 1 and ROS 2 nodes share (limo/bag/live.hpp), without ROS:
// CalibrationWindow (what a calibrate node gathers) and LiveAssembler (what an assemble node
// publishes), fed with the messages of simulated bags decoded one by one by the bag layer's
// decoders, in bag order, as a node receives them, and compared with ReadBag and
// WriteAssembledBag (`limo calibrate --bag`, `limo assemble --out-bag`).
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "cloud_points.hpp"
#include "limo/bag/bag.hpp"
#include "limo/bag/live.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/bag/storage.hpp"
#include "limo/sim/simulate.hpp"

namespace fs = std::filesystem;
using limo::bag::CalibrationWindow;
using limo::bag::LiveAssembler;
using limo::bag::PointCloud2;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// A simulated bag (room scene, 30 rpm so that 1.25 turns fit in the points; one MCAP file, CDR)
/// in a fresh directory, with the rig that reads it.
struct SimulatedBag {
  std::string dir, path;
  limo::Rig rig;
};

SimulatedBag MakeBag(const std::string& tag,
                     limo::LidarMessageType lidar,
                     limo::MotorMessageType motor,
                     std::size_t points) {
  SimulatedBag b;
  b.dir = (fs::temp_directory_path() / ("limo_live_" + tag + "_" + std::to_string(::getpid())))
              .string();
  fs::remove_all(b.dir);
  fs::create_directories(b.dir);
  b.path = b.dir + "/scan.mcap";
  limo::SimulationConfig sc;
  sc.num_points = points;
  sc.motor_speed_rad_s = 30.0 * 2.0 * kPi / 60.0;
  sc.motor.units =
      motor == limo::MotorMessageType::kString ? limo::AngleUnits::kDeg : limo::AngleUnits::kRad;
  const limo::Simulation sim = limo::Simulate(sc);
  limo::SimulatedBagOptions o;
  o.lidar = lidar;
  o.motor = motor;
  if (motor == limo::MotorMessageType::kJointState) o.motor_topic = "/joint_states";
  const limo::Rig streams = limo::WriteSimulatedBag(b.path, sim.scan, sim.encoder, sim.truth, o);
  b.rig = sim.initial;
  b.rig.motor_stream = streams.motor_stream;
  b.rig.lidar = streams.lidar;
  b.rig.motor.units = streams.motor.units;
  return b;
}

/// Decodes every LiDAR and motor message of the bag, in bag order, one at a time as a node
/// receives them, and calls lidar(frame) / motor(message, stamp source).
template <class Lidar, class Motor>
void Replay(const SimulatedBag& b, Lidar&& lidar, Motor&& motor) {
  const std::unique_ptr<limo::bag::MessageSource> source = limo::bag::OpenMessageSource(b.path);
  const std::vector<limo::bag::StoredTopic>& topics = source->topics();
  // The stamp source as ReadBag resolves it (kAuto: the header when the type has one).
  const limo::BagStreams streams = limo::BagReader(b.path).Resolve(b.rig.lidar, b.rig.motor_stream);
  limo::bag::LidarDecodeState state;
  source->Read({}, 0, INT64_MAX, [&](const limo::bag::StoredMessage& m) {
    const limo::bag::StoredTopic& topic = topics[m.topic];
    const double receive_s = limo::bag::NsToSeconds(m.log_ns);
    // CDR, as a ROS 2 node receives it
    if (topic.name == streams.lidar_topic || topic.name == streams.motor_topic) {
      EXPECT_EQ(topic.encoding, limo::bag::MessageEncoding::kCdr) << topic.name;
    }
    if (topic.name == streams.lidar_topic) {
      const std::optional<limo::LidarMessageType> type = limo::bag::LidarTypeOf(topic);
      EXPECT_TRUE(type);
      limo::LidarFrame f;
      if (type == limo::LidarMessageType::kLivoxCustom) {
        limo::bag::DecodeLivoxCustom(m.data, m.size, topic.encoding, b.rig.lidar, &state, &f);
      } else {
        limo::bag::DecodePointCloud2(m.data, m.size, topic.encoding, b.rig.lidar, &state, &f);
      }
      f.receive_s = receive_s;
      lidar(f);
    } else if (topic.name == streams.motor_topic) {
      const limo::bag::StampedIntLayout layout =
          topic.encoding == limo::bag::MessageEncoding::kRos1
              ? limo::bag::ParseStampedIntDefinition(topic.definition)
              : limo::bag::StampedIntLayoutOfRos2(topic.type, topic.definition);
      limo::MotorMessage mm;
      limo::bag::DecodeMotor(streams.motor_type,
                             layout,
                             m.data,
                             m.size,
                             topic.encoding,
                             b.rig.motor_stream.joint,
                             &mm);
      mm.receive_s = receive_s;
      motor(mm, streams.motor_stamp);
    }
    return true;
  });
}

/// The PointCloud2 messages of `topic`, decoded.
std::vector<PointCloud2> ReadClouds(const std::string& path, const std::string& topic) {
  std::vector<PointCloud2> out;
  const std::unique_ptr<limo::bag::MessageSource> source = limo::bag::OpenMessageSource(path);
  const std::vector<limo::bag::StoredTopic>& topics = source->topics();
  std::vector<std::size_t> wanted;
  for (std::size_t i = 0; i < topics.size(); ++i)
    if (topics[i].name == topic) wanted.push_back(i);
  EXPECT_EQ(wanted.size(), 1u) << topic;
  if (wanted.empty()) return out;
  source->Read(wanted, 0, INT64_MAX, [&](const limo::bag::StoredMessage& m) {
    out.push_back(limo::bag::DecodePointCloud2Message(m.data, m.size, topics[m.topic].encoding));
    return true;
  });
  return out;
}

// ---------------------------------------------------------------------------------------------
// CalibrationWindow
// ---------------------------------------------------------------------------------------------

/// A frame of n points at times t0, t0 + dt, ...
limo::LidarFrame Frame(double t0, double dt, std::size_t n) {
  limo::LidarFrame f;
  for (std::size_t i = 0; i < n; ++i) {
    f.scan.points.emplace_back(1.0, 2.0, 3.0);
    f.scan.times.push_back(t0 + dt * static_cast<double>(i));
    f.scan.intensity.push_back(1.0f);
  }
  return f;
}

/// A motor sample (radians, receive-stamped) of a motor turning at `speed` rad/s.
limo::MotorMessage Motor(double t, double speed) {
  limo::MotorMessage m;
  m.receive_s = t;
  m.raw = limo::WrapPi(speed * t);
  return m;
}

TEST(CalibrationWindow, CutsAtMaxPointsOnceTheMotorTurnedFarEnough) {
  CalibrationWindow::Settings s;
  s.max_points = 250;
  s.min_rotation_deg = 90.0;
  CalibrationWindow w(s, limo::MotorModel{}, limo::StampSource::kReceive);
  const double speed = kPi;  // 180 deg/s
  for (double t = 0.0; t < 0.5; t += 0.002) w.AddMotor(Motor(t, speed));
  w.Start();
  // 100 points per 0.1 s frame: 250 points = 0.25 s = 45 deg: short of 90 deg.
  double t = 0.5;
  for (int k = 0; k < 5; ++k, t += 0.1) {
    for (double tm = t; tm < t + 0.1; tm += 0.002) w.AddMotor(Motor(tm, speed));
    w.AddLidar(Frame(t, 0.001, 100));
  }
  // Whole frames until the rotation is reached: 5 frames = 0.5 s = 90 deg (just under: the
  // last point is at 0.499 s after the first).
  EXPECT_EQ(w.progress().points, 500u);
  EXPECT_FALSE(w.progress().lidar_done);
  for (int k = 0; k < 2 && !w.progress().lidar_done; ++k, t += 0.1) {
    for (double tm = t; tm < t + 0.1; tm += 0.002) w.AddMotor(Motor(tm, speed));
    w.AddLidar(Frame(t, 0.001, 100));
  }
  ASSERT_TRUE(w.progress().lidar_done);
  EXPECT_EQ(w.progress().points, 600u);
  EXPECT_GE(w.progress().rotation_deg, 90.0);
  EXPECT_EQ(w.progress().points % 100, 0u);  // whole frames, no cut
  // Ready once the encoder is encoder_margin_s past the last point.
  EXPECT_FALSE(w.progress().ready);
  for (double tm = t; tm < t + 0.3; tm += 0.002) w.AddMotor(Motor(tm, speed));
  EXPECT_TRUE(w.progress().ready);
  limo::Scan scan;
  limo::EncoderSamples encoder;
  const std::size_t points = w.progress().points;
  w.Take(&scan, &encoder);
  EXPECT_EQ(scan.size(), points);
  EXPECT_FALSE(w.active());
  // The encoder from motor_history_s before the first point to the latest sample.
  EXPECT_EQ(encoder.times.front(), 0.0);  // less than motor_history_s before: all of it
  EXPECT_GE(encoder.times.back(), scan.times.back() + s.encoder_margin_s);
}

TEST(CalibrationWindow, CutsTheLastFrameAtMaxPointsAsReadBagDoes) {
  CalibrationWindow::Settings s;
  s.max_points = 250;
  s.min_rotation_deg = 10.0;
  CalibrationWindow w(s, limo::MotorModel{}, limo::StampSource::kReceive);
  w.Start();
  double t = 0.0;
  for (int k = 0; k < 3; ++k, t += 0.1) {
    for (double tm = t; tm < t + 0.1; tm += 0.002) w.AddMotor(Motor(tm, kPi));
    w.AddLidar(Frame(t, 0.001, 100));
  }
  ASSERT_TRUE(w.progress().lidar_done);
  EXPECT_EQ(w.progress().points, 250u);
  EXPECT_NEAR(w.progress().last_point_s, 0.249, 1e-9);
  // Frames after that are not taken.
  w.AddLidar(Frame(t, 0.001, 100));
  EXPECT_EQ(w.progress().points, 250u);
  // Nothing is gathered before Start().
  CalibrationWindow idle(s, limo::MotorModel{}, limo::StampSource::kReceive);
  idle.AddLidar(Frame(0.0, 0.001, 100));
  EXPECT_EQ(idle.progress().points, 0u);
}

TEST(CalibrationWindow, GathersWhatReadBagReadsFromTheSameBag) {
  const SimulatedBag b = MakeBag(
      "window", limo::LidarMessageType::kLivoxCustom, limo::MotorMessageType::kString, 120000);
  limo::InputConfig input;
  input.max_points = 50000;
  const limo::BagData expected = limo::ReadBag(b.path, b.rig, input);
  CalibrationWindow::Settings s;
  s.max_points = input.max_points;
  s.min_rotation_deg = 0.0;
  CalibrationWindow w(s, b.rig.motor, limo::StampSource::kReceive);
  w.Start();
  Replay(
      b,
      [&](const limo::LidarFrame& f) { w.AddLidar(f); },
      [&](const limo::MotorMessage& m, limo::StampSource stamp) {
        w.SetMotorStamp(stamp);
        w.AddMotor(m);
      });
  ASSERT_TRUE(w.progress().ready);
  limo::Scan scan;
  limo::EncoderSamples encoder;
  w.Take(&scan, &encoder);
  ASSERT_EQ(scan.size(), expected.scan.size());
  EXPECT_EQ(scan.points, expected.scan.points);
  EXPECT_EQ(scan.times, expected.scan.times);
  EXPECT_EQ(scan.intensity, expected.scan.intensity);
  // The encoder samples ReadBag takes (2 s around the LiDAR window) that the window has.
  std::size_t common = 0;
  for (std::size_t i = 0; i < expected.encoder.size(); ++i) {
    const double t = expected.encoder.times[i];
    if (t < encoder.times.front() || t > encoder.times.back()) continue;
    ++common;
  }
  EXPECT_GE(encoder.times.back(), scan.times.back() + s.encoder_margin_s);
  EXPECT_LE(encoder.times.front(), scan.times.front());
  EXPECT_EQ(common, encoder.size());  // every sample the window has, ReadBag has too
  fs::remove_all(b.dir);
}

// ---------------------------------------------------------------------------------------------
// LiveAssembler
// ---------------------------------------------------------------------------------------------

/// The live assembler's clouds from the bag's messages, in bag order.
std::vector<PointCloud2> AssembleLive(const SimulatedBag& b, LiveAssembler::Stats* stats) {
  LiveAssembler::Settings settings;
  LiveAssembler live(settings, b.rig, limo::StampSource::kReceive);
  std::vector<PointCloud2> out;
  std::vector<std::string> warnings;
  const auto flush = [&] {
    live.Flush(
        0.0,
        [&](LiveAssembler::Output& o) { out.push_back(o.cloud); },
        [&](const std::string& w) { warnings.push_back(w); });
  };
  Replay(
      b,
      [&](limo::LidarFrame& f) {
        live.AddLidar(std::move(f), 0.0);
        flush();
      },
      [&](const limo::MotorMessage& m, limo::StampSource stamp) {
        live.SetMotorStamp(stamp);
        live.AddMotor(m);
        flush();
      });
  *stats = live.stats();
  stats->dropped_waiting += live.queued();  // never covered: the end of the bag
  return out;
}

/// Point by point: x y z within float rounding, intensity, time and ring exact.
void ExpectSameClouds(const std::vector<PointCloud2>& expected,
                      const std::vector<PointCloud2>& actual) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const PointCloud2& e = expected[k];
    const PointCloud2& a = actual[k];
    ASSERT_EQ(a.sec, e.sec) << "frame " << k;
    ASSERT_EQ(a.nsec, e.nsec) << "frame " << k;
    EXPECT_EQ(a.frame_id, e.frame_id);
    EXPECT_EQ(a.seq, k);  // the live clouds are numbered (CDR has no seq to compare)
    ASSERT_EQ(a.width, e.width);
    ASSERT_EQ(a.point_step, e.point_step);
    ASSERT_EQ(a.fields.size(), e.fields.size());
    for (std::size_t f = 0; f < e.fields.size(); ++f) {
      EXPECT_EQ(a.fields[f].name, e.fields[f].name);
      EXPECT_EQ(a.fields[f].offset, e.fields[f].offset);
      EXPECT_EQ(a.fields[f].datatype, e.fields[f].datatype);
    }
    limo::test::ExpectSamePoints(e.data.data(), a.data.data(), e.width, e.point_step, k);
  }
}

class LiveAssemblerMatchesAssembleBag
    : public ::testing::TestWithParam<std::pair<limo::LidarMessageType, limo::MotorMessageType>> {};

TEST_P(LiveAssemblerMatchesAssembleBag, PointByPoint) {
  const auto [lidar, motor] = GetParam();
  const SimulatedBag b = MakeBag("assemble", lidar, motor, 100000);
  const std::string out = b.dir + "/assembled.mcap";
  limo::AssembleBagOptions options;
  limo::WriteAssembledBag(b.path, out, b.rig, options);
  const std::vector<PointCloud2> expected = ReadClouds(out, options.topic);
  LiveAssembler::Stats stats;
  const std::vector<PointCloud2> live = AssembleLive(b, &stats);
  // The bag's last frame may end after the encoder's last sample: the live assembler waits for
  // the encoder (and would drop it after max_wait_s), `limo assemble` writes its covered part.
  ASSERT_GE(expected.size(), 4u);
  ASSERT_LE(expected.size() - live.size(), 1u);
  EXPECT_EQ(stats.frames, live.size());
  ExpectSameClouds(std::vector<PointCloud2>(expected.begin(), expected.begin() + live.size()),
                   live);
  fs::remove_all(b.dir);
}

INSTANTIATE_TEST_SUITE_P(Types,
                         LiveAssemblerMatchesAssembleBag,
                         ::testing::Values(std::make_pair(limo::LidarMessageType::kLivoxCustom,
                                                          limo::MotorMessageType::kString),
                                           std::make_pair(limo::LidarMessageType::kPointCloud2,
                                                          limo::MotorMessageType::kJointState)),
                         [](const auto& param_info) {
                           return std::string(param_info.param.first ==
                                                      limo::LidarMessageType::kLivoxCustom
                                                  ? "LivoxString"
                                                  : "PointCloud2JointState");
                         });

TEST(LiveAssembler, DropsAFrameTheEncoderDoesNotReachInTime) {
  LiveAssembler::Settings settings;
  settings.max_wait_s = 0.5;
  LiveAssembler live(settings, limo::Rig{}, limo::StampSource::kReceive);
  for (double t = 0.0; t < 0.05; t += 0.002) live.AddMotor(Motor(t, kPi));
  live.AddLidar(Frame(0.0, 0.001, 100), /*received_s=*/10.0);
  std::vector<std::string> warnings;
  std::size_t emitted = 0;
  const auto emit = [&](LiveAssembler::Output&) { ++emitted; };
  const auto warn = [&](const std::string& w) { warnings.push_back(w); };
  live.Flush(10.2, emit, warn);  // still waiting
  EXPECT_EQ(live.queued(), 1u);
  EXPECT_TRUE(warnings.empty());
  live.Flush(10.6, emit, warn);  // waited too long
  EXPECT_EQ(live.queued(), 0u);
  EXPECT_EQ(emitted, 0u);
  ASSERT_EQ(warnings.size(), 1u);
  EXPECT_NE(warnings[0].find("did not reach"), std::string::npos);
  EXPECT_EQ(live.stats().dropped_waiting, 1u);
  // Once covered, a frame is assembled at once, with the calibration set last.
  live.AddLidar(Frame(0.1, 0.001, 100), 11.0);
  limo::Rig rig;
  rig.extrinsic.translation = Eigen::Vector3d(0.1, 0.0, 0.0);
  live.SetRig(rig);
  for (double t = 0.05; t < 0.25; t += 0.002) live.AddMotor(Motor(t, kPi));
  live.Flush(11.0, emit, warn);
  EXPECT_EQ(emitted, 1u);
  EXPECT_EQ(live.rig().extrinsic.translation.x(), 0.1);
}

}  // namespace
