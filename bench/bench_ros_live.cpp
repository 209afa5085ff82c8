// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Per-frame cost of the ROS nodes' callbacks (Google Benchmark), without a ROS master: what
// limo_assemble_node does with one Mid-360 frame (20,000 points = 0.1 s at 200k points/s) and
// what limo_calibrate_node does while gathering. Requirement: far below the 100 ms between
// frames. Median of 5 repetitions (README, "Running on the robot").
//
//  - BM_AssembleNodeFrame/<lidar>: a frame's message (topic_tools::ShapeShifter, as the node
//    receives it) decoded, assembled into the base frame with the motor angle per point
//    (bag::LiveAssembler: bag::AssembleFrame), converted by ToRosMessage and serialised as roscpp
//    publishes it.
//  - BM_CalibrateNodeFrame/livox: decoded and appended to the CalibrationWindow (with its
//    motor-rotation update).
// The frames come from a simulated bag (room scene, String motor at 500 Hz), written and read
// once outside the timing; every motor sample is given to the assembler first, so each frame is
// covered when it arrives.

#include <benchmark/benchmark.h>
#include <ros/serialization.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <topic_tools/shape_shifter.h>

#include <map>
#include <string>
#include <vector>

#include "bench_temp_dir.hpp"
#include "limo/bag/bag.hpp"
#include "limo/bag/live.hpp"
#include "limo/sim/simulate.hpp"
#include "ros_streams.hpp"

namespace {

struct Stream {
  limo::Rig rig;
  std::vector<topic_tools::ShapeShifter> lidar, motor;
  std::vector<double> lidar_time, motor_time;  ///< [s] bag (receive) times
};

/// A simulated second (200k points, 10 frames) as the messages a node receives; once per type.
const Stream& Get(limo::LidarMessageType type) {
  static std::map<int, Stream> cache;
  auto it = cache.find(static_cast<int>(type));
  if (it != cache.end()) return it->second;
  static limo::bench::TempDir dir("limo_bench_ros");
  limo::SimulationConfig sc;
  sc.num_points = 200000;
  sc.motor.units = limo::AngleUnits::kDeg;  // a String motor records degrees
  const limo::Simulation sim = limo::Simulate(sc);
  limo::SimulatedBagOptions o;
  o.lidar = type;
  const std::string path = dir.path() + "/" + std::to_string(static_cast<int>(type)) + ".bag";
  const limo::Rig streams = limo::WriteSimulatedBag(path, sim.scan, sim.encoder, sim.initial, o);
  Stream s;
  s.rig = sim.initial;
  s.rig.lidar = streams.lidar;
  s.rig.motor_stream = streams.motor_stream;
  s.rig.motor.units = streams.motor.units;
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  for (const rosbag::MessageInstance& m : rosbag::View(bag)) {
    const bool is_lidar = m.getTopic() == s.rig.lidar.topic;
    (is_lidar ? s.lidar : s.motor).push_back(*m.instantiate<topic_tools::ShapeShifter>());
    (is_lidar ? s.lidar_time : s.motor_time).push_back(m.getTime().toSec());
  }
  return cache.emplace(static_cast<int>(type), std::move(s)).first->second;
}

void BM_AssembleNodeFrame(benchmark::State& state, limo::LidarMessageType type) {
  const Stream& s = Get(type);
  limo::bag::LiveAssembler live({}, s.rig, limo::StampSource::kReceive);
  limo::ros_nodes::MotorDecoder motor(s.rig.motor_stream);
  for (std::size_t i = 0; i < s.motor.size(); ++i) {
    limo::MotorMessage m;
    std::string error;
    if (!motor.Decode(s.motor[i], s.motor_time[i], &m, &error)) {
      state.SkipWithError(error.c_str());
      return;
    }
    live.SetMotorStamp(*motor.stamp());
    live.AddMotor(m);
  }
  limo::ros_nodes::LidarDecoder lidar(s.rig.lidar);
  std::vector<std::uint8_t> wire;
  std::size_t k = 0, points = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % s.lidar.size();
    // decode, assemble, encode
    limo::LidarFrame frame;
    std::string error;
    lidar.Decode(s.lidar[i], s.lidar_time[i], &frame, &error);
    live.AddLidar(std::move(frame), 0.0);
    live.Flush(
        0.0,
        [&](limo::bag::LiveAssembler::Output& out) {
          // what the node does with it: the ROS message, serialised once as publish does
          sensor_msgs::PointCloud2 message;
          limo::ros_nodes::ToRosMessage(std::move(out.cloud), &message);
          const ros::SerializedMessage m = ros::serialization::serializeMessage(message);
          points += message.width;
          benchmark::DoNotOptimize(m.buf.get());
        },
        [](const std::string&) {});
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
  state.counters["points/frame"] =
      static_cast<double>(points) / static_cast<double>(std::max<std::size_t>(1, k));
}

void BM_CalibrateNodeFrame(benchmark::State& state) {
  const Stream& s = Get(limo::LidarMessageType::kLivoxCustom);
  limo::bag::CalibrationWindow::Settings settings;
  settings.max_points = 500000;
  limo::bag::CalibrationWindow window(settings, s.rig.motor, limo::StampSource::kReceive);
  limo::ros_nodes::MotorDecoder motor(s.rig.motor_stream);
  for (std::size_t i = 0; i < s.motor.size(); ++i) {
    limo::MotorMessage m;
    std::string error;
    motor.Decode(s.motor[i], s.motor_time[i], &m, &error);
    window.AddMotor(m);
  }
  limo::ros_nodes::LidarDecoder lidar(s.rig.lidar);
  std::size_t k = 0, points = 0;
  for (auto _ : state) {
    const std::size_t i = k++ % s.lidar.size();
    if (i == 0) window.Start();  // one pass over the second of data per gathering
    limo::LidarFrame frame;
    std::string error;
    lidar.Decode(s.lidar[i], s.lidar_time[i], &frame, &error);
    window.AddLidar(frame);
    points += frame.scan.size();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
}

void Configure(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)->ReportAggregatesOnly(true);
}

}  // namespace

BENCHMARK_CAPTURE(BM_AssembleNodeFrame, livox, limo::LidarMessageType::kLivoxCustom)
    ->Apply(Configure);
BENCHMARK_CAPTURE(BM_AssembleNodeFrame, pointcloud2, limo::LidarMessageType::kPointCloud2)
    ->Apply(Configure);
BENCHMARK(BM_CalibrateNodeFrame)->Name("BM_CalibrateNodeFrame/livox")->Apply(Configure);

BENCHMARK_MAIN();
