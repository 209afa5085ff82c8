// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// What limo_assemble_node adds to the bag layer's live logic, without a ROS master: messages of
// simulated ROS 1 bags as topic_tools::ShapeShifter, as the node receives them, decoded by
// LidarDecoder / MotorDecoder, assembled by bag::LiveAssembler and converted by ToRosMessage,
// against the sensor_msgs::PointCloud2 of WriteAssembledBag (`limo assemble --out-bag`). The live
// logic itself is tested without ROS in tests/test_live.cpp.
#include <gtest/gtest.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <topic_tools/shape_shifter.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "cloud_points.hpp"
#include "limo/bag/bag.hpp"
#include "limo/bag/live.hpp"
#include "limo/sim/simulate.hpp"
#include "ros_streams.hpp"

namespace fs = std::filesystem;
using limo::bag::LiveAssembler;

namespace {

constexpr double kPi = 3.14159265358979323846;

/// A simulated bag (room scene, 30 rpm so that 1.25 turns fit in the points) in a fresh
/// directory, with the rig that reads it.
struct SimulatedBag {
  std::string dir, path;
  limo::Rig rig;
};

SimulatedBag MakeBag(const std::string& tag,
                     limo::LidarMessageType lidar,
                     limo::MotorMessageType motor,
                     std::size_t points) {
  SimulatedBag b;
  b.dir = (fs::temp_directory_path() / ("limo_ros_live_" + tag + "_" + std::to_string(::getpid())))
              .string();
  fs::remove_all(b.dir);
  fs::create_directories(b.dir);
  b.path = b.dir + "/scan.bag";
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

/// Calls lidar(message, bag time) / motor(message, bag time) for every message, in bag order.
template <class Lidar, class Motor>
void Replay(const SimulatedBag& b, Lidar&& lidar, Motor&& motor) {
  rosbag::Bag bag(b.path, rosbag::bagmode::Read);
  rosbag::View view(bag);
  for (const rosbag::MessageInstance& m : view) {
    const auto message = m.instantiate<topic_tools::ShapeShifter>();
    ASSERT_TRUE(message);
    if (m.getTopic() == b.rig.lidar.topic) lidar(*message, m.getTime().toSec());
    if (m.getTopic() == b.rig.motor_stream.topic) motor(*message, m.getTime().toSec());
  }
}

std::vector<sensor_msgs::PointCloud2> ReadClouds(const std::string& path,
                                                 const std::string& topic) {
  std::vector<sensor_msgs::PointCloud2> out;
  rosbag::Bag bag(path, rosbag::bagmode::Read);
  rosbag::View view(bag, rosbag::TopicQuery(topic));
  for (const rosbag::MessageInstance& m : view)
    out.push_back(*m.instantiate<sensor_msgs::PointCloud2>());
  return out;
}

/// The node's clouds from the bag's messages, in bag order (decoded as ShapeShifter, converted by
/// ToRosMessage).
std::vector<sensor_msgs::PointCloud2> AssembleLive(const SimulatedBag& b,
                                                   LiveAssembler::Stats* stats) {
  LiveAssembler::Settings settings;
  LiveAssembler live(settings, b.rig, limo::StampSource::kReceive);
  limo::ros_nodes::LidarDecoder lidar(b.rig.lidar);
  limo::ros_nodes::MotorDecoder motor(b.rig.motor_stream);
  std::vector<sensor_msgs::PointCloud2> out;
  std::vector<std::string> warnings;
  const auto flush = [&] {
    live.Flush(
        0.0,
        [&](LiveAssembler::Output& o) {
          out.emplace_back();
          limo::ros_nodes::ToRosMessage(std::move(o.cloud), &out.back());
          EXPECT_TRUE(o.cloud.data.empty());  // moved, not copied
        },
        [&](const std::string& w) { warnings.push_back(w); });
  };
  Replay(
      b,
      [&](const topic_tools::ShapeShifter& m, double t) {
        limo::LidarFrame f;
        std::string error;
        ASSERT_TRUE(lidar.Decode(m, t, &f, &error)) << error;
        live.AddLidar(std::move(f), 0.0);
        flush();
      },
      [&](const topic_tools::ShapeShifter& m, double t) {
        limo::MotorMessage mm;
        std::string error;
        ASSERT_TRUE(motor.Decode(m, t, &mm, &error)) << error;
        live.SetMotorStamp(*motor.stamp());
        live.AddMotor(mm);
        flush();
      });
  *stats = live.stats();
  stats->dropped_waiting += live.queued();  // never covered: the end of the bag
  return out;
}

/// Point by point: x y z within float rounding, intensity, time and ring exact.
void ExpectSameClouds(const std::vector<sensor_msgs::PointCloud2>& expected,
                      const std::vector<sensor_msgs::PointCloud2>& actual) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    const sensor_msgs::PointCloud2& e = expected[k];
    const sensor_msgs::PointCloud2& a = actual[k];
    ASSERT_EQ(a.header.stamp, e.header.stamp) << "frame " << k;
    EXPECT_EQ(a.header.frame_id, e.header.frame_id);
    EXPECT_EQ(a.header.seq, e.header.seq);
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

class AssembleNodeMatchesAssembleBag
    : public ::testing::TestWithParam<std::pair<limo::LidarMessageType, limo::MotorMessageType>> {};

TEST_P(AssembleNodeMatchesAssembleBag, PointByPoint) {
  const auto [lidar, motor] = GetParam();
  const SimulatedBag b = MakeBag("assemble", lidar, motor, 100000);
  const std::string out = b.dir + "/assembled.bag";
  limo::AssembleBagOptions options;
  limo::WriteAssembledBag(b.path, out, b.rig, options);
  const std::vector<sensor_msgs::PointCloud2> expected = ReadClouds(out, options.topic);
  LiveAssembler::Stats stats;
  const std::vector<sensor_msgs::PointCloud2> live = AssembleLive(b, &stats);
  // The bag's last frame may end after the encoder's last sample: the live assembler waits for
  // the encoder (and would drop it after max_wait_s), `limo assemble` writes its covered part.
  ASSERT_GE(expected.size(), 4u);
  ASSERT_LE(expected.size() - live.size(), 1u);
  EXPECT_EQ(stats.frames, live.size());
  ExpectSameClouds(
      std::vector<sensor_msgs::PointCloud2>(expected.begin(), expected.begin() + live.size()),
      live);
  fs::remove_all(b.dir);
}

INSTANTIATE_TEST_SUITE_P(Types,
                         AssembleNodeMatchesAssembleBag,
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

}  // namespace
