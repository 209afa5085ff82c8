// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The ROS 2 node in one process (the cross-implementation test with a Fast DDS peer process is
// ros2_integration.sh): its YAML, and a node playing both roles on Cyclone DDS fed by another
// Cyclone participant that publishes a simulated ROS 2 bag's messages (each the bag's CDR,
// deserialized into the typed sample and written), at the bag's pace. What the node publishes
// must be what the library computes from the bag: every frame's cloud point by point
// (bag::WriteAssembledBag, i.e. `limo assemble --out-bag`), the calibration extrinsic exactly
// (ReadBag + Calibrate, i.e. `limo calibrate --bag`), /tf_static and the status.

#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <Eigen/Geometry>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "diagnostic_msgs.h"
#include "limo/bag/bag.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/point_cloud2.hpp"
#include "limo/bag/storage.hpp"
#include "limo/core/error.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/ros2/conventions.hpp"
#include "limo/ros2/dds.hpp"
#include "limo/ros2/node.hpp"
#include "limo/sim/simulate.hpp"
#include "std_msgs.h"
#include "tf2_msgs.h"

namespace fs = std::filesystem;

namespace limo::ros2 {
namespace {

constexpr double kPi = 3.14159265358979323846;

// ---------------------------------------------------------------------------------------------
// The node YAML
// ---------------------------------------------------------------------------------------------

TEST(NodeConfig, DumpReadsBackAndEveryKeyIsKnown) {
  NodeConfig c;
  c.node.domain_id = 42;
  c.node.node_namespace = "/robot1";
  c.node.lidar_reliability = InputReliability::kBestEffort;
  c.calibrate.min_rotation_deg = 170.5;
  c.assemble.assembler.cloud.max_encoder_gap_s = 0.1;
  c.assemble.output_qos.reliability = QosProfile::Reliability::kBestEffort;
  c.assemble.follow_calibration = false;
  const std::string text = DumpNodeConfig(c);
  const NodeConfig back = ParseNodeConfig(text);
  EXPECT_EQ(DumpNodeConfig(back), text);
  EXPECT_EQ(back.node.domain_id, 42);
  EXPECT_EQ(back.node.node_namespace, "/robot1");
  EXPECT_EQ(back.node.lidar_reliability, InputReliability::kBestEffort);
  EXPECT_EQ(back.calibrate.min_rotation_deg, 170.5);
  EXPECT_EQ(back.assemble.assembler.cloud.max_encoder_gap_s, 0.1);
  EXPECT_EQ(back.assemble.output_qos.reliability, QosProfile::Reliability::kBestEffort);
  EXPECT_FALSE(back.assemble.follow_calibration);
  // The defaults dump as the structs' defaults.
  const NodeConfig defaults;
  EXPECT_EQ(DumpNodeConfig(ParseNodeConfig("")), DumpNodeConfig(defaults));
}

TEST(NodeConfig, BadInputIsAnErrorThatSaysWhere) {
  const auto message = [](const std::string& yaml) -> std::string {
    try {
      ParseNodeConfig(yaml, "node.yaml");
    } catch (const Error& e) {
      EXPECT_EQ(e.code(), ErrorCode::kInvalidConfig) << yaml;
      return e.what();
    }
    ADD_FAILURE() << "no error for: " << yaml;
    return "";
  };
  EXPECT_NE(message("node:\n  lidar_topik: /x\n").find("unknown key 'node.lidar_topik'"),
            std::string::npos);
  EXPECT_NE(message("nodes:\n  name: x\n").find("unknown section 'nodes'"), std::string::npos);
  EXPECT_NE(message("node:\n  lidar_reliability: sometimes\n").find("auto, reliable or"),
            std::string::npos);
  EXPECT_NE(message("node:\n  domain_id: 300\n").find("0..232"), std::string::npos);
  EXPECT_NE(message("node:\n  motor_depth: 0\n").find(">= 1"), std::string::npos);
  EXPECT_NE(message("node:\n  namespace: robot\n").find("absolute"), std::string::npos);
  EXPECT_NE(message("assemble:\n  topic: /limo//points\n").find("assemble.topic"),
            std::string::npos);
  EXPECT_NE(message("calibrate:\n  encoder_timeout_s: -1\n").find("encoder_timeout_s"),
            std::string::npos);
  EXPECT_NE(message("node:\n  motor_depth: many\n").find("line 2"), std::string::npos);
  try {
    ParseNodeConfig("node: [", "node.yaml");
    ADD_FAILURE();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kParse);
  }
  EXPECT_THROW(LoadNodeConfig("/nonexistent/node.yaml"), Error);
}

// ---------------------------------------------------------------------------------------------
// A live node
// ---------------------------------------------------------------------------------------------

/// A domain of this test's own (the integration test and test_ros2_dds use others).
int TestDomain() { return 20 + static_cast<int>(::getpid() % 60); }

/// Loopback only, before the first participant: nothing leaves the machine.
void UseLoopback() {
  setenv("CYCLONEDDS_URI",
         "<CycloneDDS><Domain><General><Interfaces><NetworkInterface name=\"lo\"/>"
         "</Interfaces></General></Domain></CycloneDDS>",
         1);
}

struct Bag {
  std::string dir, path;
  Rig rig;
};

Bag MakeBag(std::size_t points) {
  Bag b;
  b.dir = (fs::temp_directory_path() / ("limo_ros2_node_" + std::to_string(::getpid()))).string();
  fs::remove_all(b.dir);
  fs::create_directories(b.dir);
  b.path = b.dir + "/scan.mcap";
  SimulationConfig sc;
  sc.num_points = points;
  sc.motor_speed_rad_s = 30.0 * 2.0 * kPi / 60.0;
  sc.motor.units = AngleUnits::kRad;
  const Simulation sim = Simulate(sc);
  SimulatedBagOptions o;
  o.lidar = LidarMessageType::kLivoxCustom;
  o.motor = MotorMessageType::kJointState;
  o.motor_topic = "/joint_states";
  const Rig streams = WriteSimulatedBag(b.path, sim.scan, sim.encoder, sim.truth, o);
  b.rig = sim.initial;
  b.rig.motor_stream = streams.motor_stream;
  b.rig.lidar = streams.lidar;
  b.rig.motor.units = streams.motor.units;
  return b;
}

/// Publishes a bag's LiDAR and motor messages on DDS as a ROS 2 driver does, at the bag's pace.
class Player {
 public:
  Player(dds_entity_t participant, const std::string& path) : path_(path) {
    source_ = bag::OpenMessageSource(path);
    for (const bag::StoredTopic& t : source_->topics()) {
      const dds_topic_descriptor_t* desc = DescriptorOf(t.type);
      writers_.push_back({0, desc});
      if (!desc) continue;
      const dds_entity_t topic =
          dds_create_topic(participant, desc, DdsTopicName(t.name).c_str(), nullptr, nullptr);
      QosProfile qos = DefaultQos();
      qos.depth = 1000;
      const CycloneQos q(qos);
      writers_.back().writer = dds_create_writer(participant, topic, q.get(), nullptr);
      EXPECT_GT(writers_.back().writer, 0) << t.name;
    }
  }
  /// Waits until a reader matches every writer (at most timeout_s).
  bool WaitMatched(double timeout_s) const {
    const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (std::chrono::steady_clock::now() < end) {
      bool all = true;
      for (const Writer& w : writers_) {
        if (!w.writer) continue;
        dds_publication_matched_status_t st;
        dds_get_publication_matched_status(w.writer, &st);
        all = all && st.current_count > 0;
      }
      if (all) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
  }
  /// Every message in log-time order at `rate` x the bag's pace.
  void Play(double rate) {
    const auto start = std::chrono::steady_clock::now();
    std::int64_t first_ns = -1;
    source_->Read({}, 0, INT64_MAX, [&](const bag::StoredMessage& m) {
      const Writer& w = writers_[m.topic];
      if (!w.writer) return true;
      if (first_ns < 0) first_ns = m.log_ns;
      std::this_thread::sleep_until(
          start + std::chrono::duration<double>(1e-9 * (m.log_ns - first_ns) / rate));
      // The CDR body (after the 4-byte encapsulation header) into the typed sample.
      void* sample = dds_alloc(w.desc->m_size);
      dds_istream_t is;
      dds_istream_init(&is, static_cast<std::uint32_t>(m.size - 4), m.data + 4, 1);
      dds_stream_read(&is, static_cast<char*>(sample), w.desc->m_ops);
      dds_istream_fini(&is);
      EXPECT_EQ(dds_write(w.writer, sample), DDS_RETCODE_OK);
      dds_sample_free(sample, w.desc, DDS_FREE_ALL);
      ++published_;
      return true;
    });
  }
  std::size_t published() const { return published_; }

 private:
  struct Writer {
    dds_entity_t writer = 0;
    const dds_topic_descriptor_t* desc = nullptr;
  };
  std::string path_;
  std::unique_ptr<bag::MessageSource> source_;
  std::vector<Writer> writers_;
  std::size_t published_ = 0;
};

dds_entity_t MakeReader(dds_entity_t participant,
                        const char* type,
                        const std::string& topic,
                        const QosProfile& qos) {
  const dds_entity_t t = dds_create_topic(
      participant, DescriptorOf(type), DdsTopicName(topic).c_str(), nullptr, nullptr);
  const CycloneQos q(qos);
  return dds_create_reader(participant, t, q.get(), nullptr);
}

/// The PointCloud2 messages of `topic` in a bag, decoded.
std::vector<bag::PointCloud2> ReadClouds(const std::string& path, const std::string& topic) {
  std::vector<bag::PointCloud2> out;
  const std::unique_ptr<bag::MessageSource> source = bag::OpenMessageSource(path);
  const std::vector<bag::StoredTopic>& topics = source->topics();
  std::vector<std::size_t> wanted;
  for (std::size_t i = 0; i < topics.size(); ++i)
    if (topics[i].name == topic) wanted.push_back(i);
  source->Read(wanted, 0, INT64_MAX, [&](const bag::StoredMessage& m) {
    out.push_back(bag::DecodePointCloud2Message(m.data, m.size, topics[m.topic].encoding));
    return true;
  });
  return out;
}

TEST(Node, BothRolesOnDdsMatchTheLibraryOnTheBag) {
  UseLoopback();
  // 400k points at 30 rpm: 2 s, 360 deg of motor travel; calibrate on the first 200k (180 deg).
  const Bag b = MakeBag(400000);
  CalibrationConfig calibration;
  calibration.input.max_points = 200000;
  NodeConfig config;
  config.node.domain_id = TestDomain();
  config.node.discovery_period_s = 0.1;
  config.calibrate.min_rotation_deg = 170.0;
  config.calibrate.output = b.dir + "/node_result.yaml";
  config.assemble.follow_calibration = false;  // every frame with the rig's calibration
  std::vector<std::string> log;
  std::mutex log_mutex;
  Node node(NodeRoles::kAll, config, b.rig, calibration, [&](NodeLogLevel, const std::string& l) {
    std::lock_guard<std::mutex> lock(log_mutex);
    log.push_back(l);
  });
  EXPECT_EQ(node.domain_id(), TestDomain());
  std::atomic<bool> stop{false};
  std::thread spin([&] { node.Run(stop); });

  // The test's participant: the player and readers of what the node publishes.
  const dds_entity_t participant = dds_create_participant(TestDomain(), nullptr, nullptr);
  ASSERT_GT(participant, 0);
  QosProfile keep_all = DefaultQos();
  keep_all.depth = 1000;
  const dds_entity_t clouds =
      MakeReader(participant, "sensor_msgs/msg/PointCloud2", "/limo/points", keep_all);
  const dds_entity_t results =
      MakeReader(participant, "std_msgs/msg/String", "/limo/calibration", LatchedQos());
  const dds_entity_t statics =
      MakeReader(participant, "tf2_msgs/msg/TFMessage", "/tf_static", LatchedQos());
  const dds_entity_t tf = MakeReader(participant, "tf2_msgs/msg/TFMessage", "/tf", keep_all);
  const dds_entity_t status =
      MakeReader(participant, "diagnostic_msgs/msg/DiagnosticArray", "/limo/status", keep_all);
  Player player(participant, b.path);
  ASSERT_TRUE(player.WaitMatched(20.0)) << "the node's readers did not appear";
  // The node's readers exist once it has resolved the inputs; its writers must match ours too.
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::vector<std::vector<std::uint8_t>> received;
  std::thread take([&] {
    while (!stop.load()) {
      for (SerializedSample& s : TakeSerialized(clouds, 16)) received.push_back(std::move(s.cdr));
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  });
  player.Play(1.0);
  // The calibration (a worker) and the last frames.
  std::string result_yaml;
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(60);
  while (result_yaml.empty() && std::chrono::steady_clock::now() < deadline) {
    void* samples[1] = {};
    dds_sample_info_t info[1];
    if (dds_take(results, samples, info, 1, 1) > 0) {
      if (info[0].valid_data)
        result_yaml = static_cast<std_msgs_msg_dds__String_*>(samples[0])->data;
      dds_return_loan(results, samples, 1);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  stop.store(true);
  take.join();
  spin.join();
  for (SerializedSample& s : TakeSerialized(clouds, 1000)) received.push_back(std::move(s.cdr));
  std::string all_log;
  for (const std::string& l : log) all_log += l + "\n";
  SCOPED_TRACE(all_log);

  // Clouds: those `limo assemble --out-bag` writes from the bag, point by point, all of them
  // (but possibly the last frame, whose points end after the encoder's last sample).
  AssembleBagOptions options;
  options.copy_lidar = false;
  WriteAssembledBag(b.path, b.dir + "/cli.mcap", b.rig, options);
  const std::vector<bag::PointCloud2> expected = ReadClouds(b.dir + "/cli.mcap", "/limo/points");
  ASSERT_GE(expected.size(), 19u);
  EXPECT_GE(received.size() + 1, expected.size());
  EXPECT_LE(received.size(), expected.size());
  for (std::size_t k = 0; k < received.size() && k < expected.size(); ++k) {
    const bag::PointCloud2 got = bag::DecodePointCloud2Message(
        received[k].data(), received[k].size(), bag::MessageEncoding::kCdr);
    const bag::PointCloud2& e = expected[k];
    EXPECT_EQ(got.frame_id, "base");
    EXPECT_EQ(got.sec, e.sec) << k;
    EXPECT_EQ(got.nsec, e.nsec) << k;
    EXPECT_EQ(got.width, e.width) << k;
    EXPECT_EQ(got.point_step, e.point_step) << k;
    ASSERT_EQ(got.fields.size(), e.fields.size());
    for (std::size_t f = 0; f < e.fields.size(); ++f)
      EXPECT_EQ(got.fields[f].name, e.fields[f].name);
    ASSERT_EQ(got.data.size(), e.data.size()) << k;
    // x y z within float rounding (the live encoder history unwraps from a later sample),
    // intensity, time and ring exact.
    for (std::size_t i = 0; i < e.width; ++i) {
      const std::uint8_t* pe = e.data.data() + i * e.point_step;
      const std::uint8_t* pa = got.data.data() + i * e.point_step;
      for (int c = 0; c < 3; ++c) {
        float ve = 0, va = 0;
        std::memcpy(&ve, pe + 4 * c, 4);
        std::memcpy(&va, pa + 4 * c, 4);
        ASSERT_NEAR(va, ve, 1e-5f + 1e-6f * std::fabs(ve)) << "frame " << k << " point " << i;
      }
      ASSERT_EQ(std::memcmp(pe + 12, pa + 12, e.point_step - 12), 0) << "frame " << k;
    }
  }

  // The calibration: what `limo calibrate --bag --max-points 200000` computes, exactly.
  ASSERT_FALSE(result_yaml.empty()) << "no result on /limo/calibration";
  const BagData data = ReadBag(b.path, b.rig, calibration.input);
  const CalibrationResult reference = Calibrate(data.scan, data.encoder, b.rig, calibration);
  const Rig live = ParseRig(result_yaml, "/limo/calibration");
  const Rig cli = ParseRig(ResultText(reference, calibration), "reference");
  EXPECT_EQ(live.extrinsic.roll_rad, cli.extrinsic.roll_rad);
  EXPECT_EQ(live.extrinsic.pitch_rad, cli.extrinsic.pitch_rad);
  EXPECT_EQ(live.extrinsic.translation.x(), cli.extrinsic.translation.x());
  EXPECT_EQ(live.extrinsic.translation.y(), cli.extrinsic.translation.y());
  EXPECT_EQ(live.motor.time_offset_s, cli.motor.time_offset_s);
  // The result file is the published text.
  std::ifstream in(config.calibrate.output);
  const std::string file((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_EQ(file, result_yaml);

  // /tf_static: motor -> lidar of the result (the calibrate role's, latched; the assemble role
  // publishes the rig's it keeps using).
  bool found = false;
  void* samples[8] = {};
  dds_sample_info_t info[8];
  const dds_return_t n = dds_take(statics, samples, info, 8, 8);
  for (dds_return_t i = 0; i < n; ++i) {
    const auto* m = static_cast<const tf2_msgs_msg_dds__TFMessage_*>(samples[i]);
    for (std::uint32_t k = 0; info[i].valid_data && k < m->transforms._length; ++k) {
      const auto& t = m->transforms._buffer[k];
      if (std::string(t.header.frame_id) != "motor" || std::string(t.child_frame_id) != "lidar")
        continue;
      const Eigen::Quaterniond q(t.transform.rotation.w,
                                 t.transform.rotation.x,
                                 t.transform.rotation.y,
                                 t.transform.rotation.z);
      if (std::abs(std::abs(q.dot(Eigen::Quaterniond(live.extrinsic.Rotation()))) - 1.0) < 1e-12 &&
          std::abs(t.transform.translation.x - live.extrinsic.translation.x()) < 1e-12)
        found = true;
    }
  }
  if (n > 0) dds_return_loan(statics, samples, n);
  EXPECT_TRUE(found) << "no motor -> lidar of the result on /tf_static";

  // /tf: base -> motor, rotations about z.
  std::size_t base_motor = 0;
  for (;;) {
    const dds_return_t k = dds_take(tf, samples, info, 8, 8);
    if (k <= 0) break;
    for (dds_return_t i = 0; i < k; ++i) {
      const auto* m = static_cast<const tf2_msgs_msg_dds__TFMessage_*>(samples[i]);
      for (std::uint32_t j = 0; info[i].valid_data && j < m->transforms._length; ++j) {
        const auto& t = m->transforms._buffer[j];
        EXPECT_EQ(std::string(t.header.frame_id), "base");
        EXPECT_EQ(std::string(t.child_frame_id), "motor");
        EXPECT_EQ(t.transform.rotation.x, 0.0);
        EXPECT_EQ(t.transform.rotation.y, 0.0);
        ++base_motor;
      }
    }
    dds_return_loan(tf, samples, k);
  }
  EXPECT_GT(base_motor, 100u);

  // The status reports the result.
  std::map<std::string, std::string> last;
  for (;;) {
    const dds_return_t k = dds_take(status, samples, info, 8, 8);
    if (k <= 0) break;
    for (dds_return_t i = 0; i < k; ++i) {
      const auto* m = static_cast<const diagnostic_msgs_msg_dds__DiagnosticArray_*>(samples[i]);
      if (!info[i].valid_data || m->status._length != 1) continue;
      last.clear();
      const auto& s = m->status._buffer[0];
      for (std::uint32_t j = 0; j < s.values._length; ++j)
        last[s.values._buffer[j].key] = s.values._buffer[j].value;
    }
    dds_return_loan(status, samples, k);
  }
  EXPECT_EQ(last["runs"], "1");
  EXPECT_EQ(last["verdict"], ToString(reference.verdict));
  EXPECT_TRUE(last.count("sigma_roll_deg"));
  EXPECT_EQ(last["state"], "idle");

  dds_delete(participant);
  fs::remove_all(b.dir);
}

}  // namespace
}  // namespace limo::ros2
