// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The ROS 2 node's per-frame latency on DDS (Google Benchmark; README, "Running on a ROS 2
// robot"): one Mid-360 frame is 20,000 points (0.1 s at 200k points/s), 10 frames a second.
//
//  - BM_Ros2AssembleFrame/<lidar>: what the assemble role does with one frame, decode to
//    publish: the frame's CDR (as dds_takecdr gives it) decoded by the bag layer, assembled into
//    the base frame (bag::LiveAssembler) and written as a sensor_msgs/msg/PointCloud2 on a Cyclone
//    DDS writer with a matched reader (so the sample is serialized and delivered).
//  - BM_Ros2NodeLive/<lidar>: the whole node (limo::ros2::Node, assemble role, in its own
//    participant and thread) fed by another participant that publishes a simulated 10 s stream
//    (100 frames, JointState motor at 500 Hz) at its real pace, 10 Hz; each iteration is one
//    frame, its time (manual) from the player's write of the frame to the cloud's arrival at a
//    third reader: decode, the wait for the encoder sample past the frame's last point (up to
//    2 ms at 500 Hz), assembly, publish and two DDS hops. The time is the mean over the frames;
//    counters: the frames dropped (published - received; must be 0), the latency's median,
//    99th percentile and maximum.
// The frames come from a simulated MCAP bag (room scene), written and read once outside the
// timing. Loopback only; DDS domain 231.

#include <benchmark/benchmark.h>
#include <dds/dds.h>
#include <dds/ddsi/ddsi_cdrstream.h>
#include <stdlib.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <map>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "bench_temp_dir.hpp"
#include "limo/bag/bag.hpp"
#include "limo/bag/live.hpp"
#include "limo/bag/messages.hpp"
#include "limo/bag/storage.hpp"
#include "limo/ros2/conventions.hpp"
#include "limo/ros2/dds.hpp"
#include "limo/ros2/node.hpp"
#include "limo/sim/simulate.hpp"

namespace {

constexpr int kDomain = 231;
constexpr double kPi = 3.14159265358979323846;

struct Message {
  bool lidar = false;
  double time_s = 0.0;  ///< bag (log) time
  std::vector<std::uint8_t> cdr;
};

struct Stream {
  limo::Rig rig;
  std::string lidar_type, motor_type;
  std::vector<Message> messages;  ///< in log-time order
  std::size_t frames = 0;
};

/// A simulated stream of `seconds` (200k points/s, 10 frames/s, JointState at 500 Hz) as ROS 2
/// messages, once per LiDAR type and length.
const Stream& Get(limo::LidarMessageType type, int seconds) {
  static std::map<std::pair<int, int>, Stream> cache;
  const auto key = std::make_pair(static_cast<int>(type), seconds);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  static limo::bench::TempDir dir("limo_bench_ros2");
  limo::SimulationConfig sc;
  sc.num_points = static_cast<std::size_t>(seconds) * 200000;
  sc.motor_speed_rad_s = 30.0 * 2.0 * kPi / 60.0;
  sc.motor.units = limo::AngleUnits::kRad;
  const limo::Simulation sim = limo::Simulate(sc);
  limo::SimulatedBagOptions o;
  o.lidar = type;
  o.motor = limo::MotorMessageType::kJointState;
  o.motor_topic = "/joint_states";
  const std::string path =
      dir.path() + "/" + std::to_string(key.first) + "_" + std::to_string(seconds) + ".mcap";
  const limo::Rig streams = limo::WriteSimulatedBag(path, sim.scan, sim.encoder, sim.initial, o);
  Stream s;
  s.rig = sim.initial;
  s.rig.lidar = streams.lidar;
  s.rig.motor_stream = streams.motor_stream;
  s.rig.motor.units = streams.motor.units;
  const std::unique_ptr<limo::bag::MessageSource> source = limo::bag::OpenMessageSource(path);
  const std::vector<limo::bag::StoredTopic>& topics = source->topics();
  source->Read({}, 0, INT64_MAX, [&](const limo::bag::StoredMessage& m) {
    const limo::bag::StoredTopic& t = topics[m.topic];
    const bool lidar = t.name == o.lidar_topic;
    if (!lidar && t.name != o.motor_topic) return true;
    (lidar ? s.lidar_type : s.motor_type) = t.type;
    s.messages.push_back({lidar, limo::bag::NsToSeconds(m.log_ns), {m.data, m.data + m.size}});
    s.frames += lidar ? 1 : 0;
    return true;
  });
  return cache.emplace(key, std::move(s)).first->second;
}

void UseLoopback() { setenv("CYCLONEDDS_URI", limo::ros2::LoopbackConfig().c_str(), 1); }

dds_entity_t Endpoint(dds_entity_t participant,
                      const std::string& type,
                      const std::string& topic,
                      bool writer,
                      int depth) {
  const dds_entity_t t = dds_create_topic(participant,
                                          limo::ros2::DescriptorOf(type),
                                          limo::ros2::DdsTopicName(topic).c_str(),
                                          nullptr,
                                          nullptr);
  limo::ros2::QosProfile qos = limo::ros2::DefaultQos();
  qos.depth = depth;
  const limo::ros2::CycloneQos q(qos);
  return writer ? dds_create_writer(participant, t, q.get(), nullptr)
                : dds_create_reader(participant, t, q.get(), nullptr);
}

/// Writes a message's CDR as the typed sample (what a ROS 2 driver publishes).
void WriteCdr(dds_entity_t writer, const std::string& type, const std::vector<std::uint8_t>& cdr) {
  const dds_topic_descriptor_t* desc = limo::ros2::DescriptorOf(type);
  void* sample = dds_alloc(desc->m_size);
  dds_istream_t is;
  dds_istream_init(&is, static_cast<std::uint32_t>(cdr.size() - 4), cdr.data() + 4, 1);
  dds_stream_read(&is, static_cast<char*>(sample), desc->m_ops);
  dds_istream_fini(&is);
  dds_write(writer, sample);
  dds_sample_free(sample, desc, DDS_FREE_ALL);
}

void BM_Ros2AssembleFrame(benchmark::State& state, limo::LidarMessageType type) {
  UseLoopback();
  const Stream& s = Get(type, 1);
  limo::bag::LiveAssembler live({}, s.rig, limo::StampSource::kHeader);
  const limo::MotorMessageType motor = limo::MotorMessageType::kJointState;
  std::vector<const Message*> frames;
  for (const Message& m : s.messages) {
    if (m.lidar) {
      frames.push_back(&m);
      continue;
    }
    limo::MotorMessage mm;
    limo::bag::DecodeMotor(motor,
                           {},
                           m.cdr.data(),
                           m.cdr.size(),
                           limo::bag::MessageEncoding::kCdr,
                           s.rig.motor_stream.joint,
                           &mm);
    live.AddMotor(mm);
  }
  const dds_entity_t participant = dds_create_participant(kDomain, nullptr, nullptr);
  const dds_entity_t writer =
      Endpoint(participant, "sensor_msgs/msg/PointCloud2", "/limo/points", true, 10);
  const dds_entity_t reader =
      Endpoint(participant, "sensor_msgs/msg/PointCloud2", "/limo/points", false, 10);
  limo::bag::LidarDecodeState decode;
  std::size_t k = 0, points = 0;
  for (auto _ : state) {
    const Message& m = *frames[k++ % frames.size()];
    limo::LidarFrame frame;
    if (type == limo::LidarMessageType::kLivoxCustom) {
      limo::bag::DecodeLivoxCustom(m.cdr.data(),
                                   m.cdr.size(),
                                   limo::bag::MessageEncoding::kCdr,
                                   s.rig.lidar,
                                   &decode,
                                   &frame);
    } else {
      limo::bag::DecodePointCloud2(m.cdr.data(),
                                   m.cdr.size(),
                                   limo::bag::MessageEncoding::kCdr,
                                   s.rig.lidar,
                                   &decode,
                                   &frame);
    }
    live.AddLidar(std::move(frame), 0.0);
    live.Flush(
        0.0,
        [&](limo::bag::LiveAssembler::Output& out) {
          limo::ros2::WritePointCloud2(writer, out.cloud);
          points += out.cloud.width;
        },
        [](const std::string&) {});
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(points));
  state.counters["points/frame"] =
      static_cast<double>(points) / static_cast<double>(std::max<std::size_t>(1, k));
  benchmark::DoNotOptimize(reader);
  dds_delete(participant);
}

void BM_Ros2NodeLive(benchmark::State& state, limo::LidarMessageType type) {
  UseLoopback();
  const Stream& s = Get(type, 10);
  limo::ros2::NodeConfig config;
  config.node.domain_id = kDomain;
  config.node.discovery_period_s = 0.1;
  config.assemble.stats_period_s = 0.0;
  limo::ros2::Node node(limo::ros2::NodeRoles::kAssemble,
                        config,
                        s.rig,
                        limo::CalibrationConfig{},
                        [](limo::ros2::NodeLogLevel, const std::string&) {});
  std::atomic<bool> stop{false};
  std::thread spin([&] { node.Run(stop); });
  const dds_entity_t participant = dds_create_participant(kDomain, nullptr, nullptr);
  const dds_entity_t lidar = Endpoint(participant, s.lidar_type, "/livox/lidar", true, 10);
  const dds_entity_t motor = Endpoint(participant, s.motor_type, "/joint_states", true, 1000);
  const dds_entity_t clouds =
      Endpoint(participant, "sensor_msgs/msg/PointCloud2", "/limo/points", false, 100);
  // Until the node's readers and writer have matched ours.
  for (int i = 0; i < 400; ++i) {
    dds_publication_matched_status_t a, b;
    dds_subscription_matched_status_t c;
    dds_get_publication_matched_status(lidar, &a);
    dds_get_publication_matched_status(motor, &b);
    dds_get_subscription_matched_status(clouds, &c);
    if (a.current_count > 0 && b.current_count > 0 && c.current_count > 0) break;
    std::this_thread::sleep_for(std::chrono::milliseconds(25));
  }
  // Each frame's write time; the clouds' arrival times, taken on a thread of their own.
  using Clock = std::chrono::steady_clock;
  std::vector<Clock::time_point> written(s.frames), arrived;
  std::atomic<bool> taking{true};
  std::thread take([&] {
    while (taking.load()) {
      const std::size_t n = limo::ros2::TakeSerialized(clouds, 16).size();
      const Clock::time_point now = Clock::now();
      for (std::size_t i = 0; i < n; ++i) arrived.push_back(now);
      std::this_thread::sleep_for(std::chrono::microseconds(200));
    }
  });
  const Clock::time_point start = Clock::now() + std::chrono::milliseconds(100);
  const double t0 = s.messages.front().time_s;
  std::size_t frame = 0;
  for (const Message& m : s.messages) {
    std::this_thread::sleep_until(start + std::chrono::duration_cast<Clock::duration>(
                                              std::chrono::duration<double>(m.time_s - t0)));
    if (m.lidar) written[frame++] = Clock::now();
    WriteCdr(m.lidar ? lidar : motor, m.lidar ? s.lidar_type : s.motor_type, m.cdr);
  }
  std::this_thread::sleep_for(std::chrono::seconds(1));
  taking.store(false);
  take.join();
  stop.store(true);
  spin.join();
  dds_delete(participant);
  // The last frame's points end after the encoder's last sample: it is never covered.
  const std::size_t expected = s.frames - 1;
  std::vector<double> latency;
  for (std::size_t i = 0; i < std::min(expected, arrived.size()); ++i)
    latency.push_back(std::chrono::duration<double>(arrived[i] - written[i]).count());
  std::size_t i = 0;
  for (auto _ : state) {
    if (latency.empty()) break;
    state.SetIterationTime(latency[i++ % latency.size()]);
  }
  std::vector<double> sorted = latency;
  std::sort(sorted.begin(), sorted.end());
  state.counters["dropped"] = static_cast<double>(expected - std::min(expected, arrived.size()));
  state.counters["median_ms"] = sorted.empty() ? 0.0 : 1e3 * sorted[sorted.size() / 2];
  state.counters["p99_ms"] =
      sorted.empty() ? 0.0 : 1e3 * sorted[std::min(sorted.size() - 1, sorted.size() * 99 / 100)];
  state.counters["max_ms"] = sorted.empty() ? 0.0 : 1e3 * sorted.back();
}

void ConfigureFrame(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)->UseRealTime()->Repetitions(5)->ReportAggregatesOnly(true);
}

void ConfigureLive(benchmark::internal::Benchmark* b) {
  // One iteration per frame of the 10 s stream (the first 99 are covered by the encoder).
  b->Unit(benchmark::kMillisecond)
      ->UseManualTime()
      ->Iterations(99)
      ->Repetitions(3)
      ->ReportAggregatesOnly(true);
}

}  // namespace

BENCHMARK_CAPTURE(BM_Ros2AssembleFrame, livox, limo::LidarMessageType::kLivoxCustom)
    ->Apply(ConfigureFrame);
BENCHMARK_CAPTURE(BM_Ros2AssembleFrame, pointcloud2, limo::LidarMessageType::kPointCloud2)
    ->Apply(ConfigureFrame);
BENCHMARK_CAPTURE(BM_Ros2NodeLive, livox, limo::LidarMessageType::kLivoxCustom)
    ->Apply(ConfigureLive);
BENCHMARK_CAPTURE(BM_Ros2NodeLive, pointcloud2, limo::LidarMessageType::kPointCloud2)
    ->Apply(ConfigureLive);

BENCHMARK_MAIN();
