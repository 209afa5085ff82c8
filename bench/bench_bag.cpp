// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Bag reading speed (Google Benchmark) over the storage formats limo reads, and a memory check
// that reads stream. Requirements: a 500k-point bag read in well under the calibration's own
// time; from a zstd MCAP in at most twice the ROS 1 time; only the window held in memory.
// Median of 5 repetitions; scripts/bench_bag.sh writes docs/bag_speed.md.
//
//  - BM_ReadBag/<lidar>/<storage>/<points>/<max_points>: limo::ReadBag of a simulated recording
//    (room scene, seed 1; Livox CustomMsg or Livox-style PointCloud2 at 10 Hz, String motor at
//    500 Hz), window input.max_points = max_points (0: the whole bag); what
//    `limo calibrate --bag` does before calibrating. <storage>: ros1 (a ROS 1 `.bag`, no
//    compression), mcap_zstd / mcap_lz4 / mcap_none (a rosbag2 directory holding an MCAP file,
//    768 KiB chunks, as `ros2 bag record` writes), sqlite3 (a rosbag2 directory holding a .db3).
//    The ROS 2 bags hold CDR messages, the ROS 1 bag ROS 1 serialisation.
//  - BM_CalibrateFromBag/livox/<storage>/500000: ReadBag + Calibrate, default config.
//  - BM_StorageRead/livox/<storage>/<lidar|motor|both>/500000: bag::MessageSource::Read of the
//    LiDAR topic, the motor topic, or both in one pass, of the whole 500k-point bag, no
//    decoding: the storage's share (chunk reads, decompression, CRC checks) of ReadBag's LiDAR
//    pass and of its motor pass, and what one pass for both would cost.
//  - BM_ReadFiles/500000: ReadPointCloud (pcd-binary) + ReadEncoderCsv of the same data.
// Counter bag_MB: the bag's bytes on disk (all files of a rosbag2 directory).
// The bags and files are written once, outside the timing, in a temporary directory.
//
// `limo_bench_bag --memory` (instead of the benchmarks) prints JSON: the peak resident memory
// growth of ReadBag on MCAP zstd bags of 500k and 4M points, whole bag and 500k / 2M windows.
// Each read runs in a fresh process (this program run again with `--memory_read`), which reports
// VmHWM after the read minus VmRSS before it (/proc/self/status), and the bytes of the result
// (36 bytes a point: xyz double, time double, intensity float). A read that streams grows by
// the result plus a few chunks, whatever the bag's size.

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <string>
#include <tuple>
#include <vector>

#include "bench_temp_dir.hpp"
#include "limo/bag/bag.hpp"
#include "limo/bag/storage.hpp"
#include "limo/core/error.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

extern char** environ;

namespace {

limo::bench::TempDir& Temp() {
  static limo::bench::TempDir dir("limo_bench_bag");
  return dir;
}

/// A storage a bag is written in.
struct Storage {
  const char* name;  ///< as in the benchmark names
  limo::bag::StorageFormat format;
  const char* compression;  ///< SimulatedBagOptions::compression
  const char* suffix;       ///< of the bag's path: ".bag", or none (a rosbag2 directory)
};

constexpr std::array<Storage, 5> kStorages = {{
    {"ros1", limo::bag::StorageFormat::kRos1, "none", ".bag"},
    {"mcap_zstd", limo::bag::StorageFormat::kMcap, "zstd", ""},
    {"mcap_lz4", limo::bag::StorageFormat::kMcap, "lz4", ""},
    {"mcap_none", limo::bag::StorageFormat::kMcap, "none", ""},
    {"sqlite3", limo::bag::StorageFormat::kSqlite3, "", ""},
}};

const Storage& StorageNamed(const std::string& name) {
  for (const Storage& s : kStorages)
    if (name == s.name) return s;
  throw limo::Error(limo::ErrorCode::kInvalidInput, "no storage " + name);
}

/// Bytes on disk of a file, or of every file under a directory.
std::uint64_t DiskBytes(const std::string& path) {
  namespace fs = std::filesystem;
  if (!fs::is_directory(path)) return fs::file_size(path);
  std::uint64_t total = 0;
  for (const auto& e : fs::recursive_directory_iterator(path))
    if (e.is_regular_file()) total += e.file_size();
  return total;
}

/// Simulated once per point count (the room scene, seed 1).
const limo::Simulation& Sim(std::int64_t points) {
  static std::map<std::int64_t, limo::Simulation> cache;
  auto it = cache.find(points);
  if (it != cache.end()) return it->second;
  limo::SimulationConfig sc;
  sc.num_points = static_cast<std::size_t>(points);
  sc.motor.units = limo::AngleUnits::kDeg;  // a String motor records degrees
  return cache.emplace(points, limo::Simulate(sc)).first->second;
}

struct Recording {
  std::string bag;
  limo::Rig rig;  ///< initial guess with the bag's stream settings
  double bag_mb = 0.0;
};

/// Writes `sim` as a bag of `storage` at `path` and returns the rig that reads it.
Recording WriteBag(const std::string& path,
                   const limo::Simulation& sim,
                   limo::LidarMessageType lidar,
                   const Storage& storage) {
  limo::SimulatedBagOptions o;
  o.lidar = lidar;
  o.format = storage.format;
  o.compression = storage.compression;
  Recording r;
  r.bag = path;
  const limo::Rig streams = limo::WriteSimulatedBag(r.bag, sim.scan, sim.encoder, sim.truth, o);
  r.rig = sim.initial;
  r.rig.lidar = streams.lidar;
  r.rig.motor_stream = streams.motor_stream;
  r.rig.motor.units = streams.motor.units;
  r.bag_mb = static_cast<double>(DiskBytes(r.bag)) / 1e6;
  return r;
}

/// Written once per (lidar type, points, storage).
const Recording& Get(limo::LidarMessageType lidar, std::int64_t points, const Storage& storage) {
  static std::map<std::tuple<int, std::int64_t, std::string>, Recording> cache;
  const auto key = std::make_tuple(static_cast<int>(lidar), points, std::string(storage.name));
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  const std::string path = Temp().path() + "/" + std::to_string(std::get<0>(key)) + "_" +
                           std::to_string(points) + "_" + storage.name + storage.suffix;
  return cache.emplace(key, WriteBag(path, Sim(points), lidar, storage)).first->second;
}

void Count(benchmark::State& state, double bag_mb, std::size_t points) {
  state.counters["points"] = static_cast<double>(points);
  state.counters["bag_MB"] = bag_mb;
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
}

/// range(0): points simulated; range(1): input.max_points (0: the whole bag).
void BM_ReadBag(benchmark::State& state, limo::LidarMessageType lidar, const Storage* storage) {
  const Recording& r = Get(lidar, state.range(0), *storage);
  limo::InputConfig in;
  in.max_points = static_cast<std::size_t>(state.range(1));
  std::size_t points = 0;
  for (auto _ : state) {
    const limo::BagData d = limo::ReadBag(r.bag, r.rig, in);
    points = d.scan.size();
    benchmark::DoNotOptimize(d.scan.points.data());
  }
  Count(state, r.bag_mb, points);
}

void BM_CalibrateFromBag(benchmark::State& state, const Storage* storage) {
  const Recording& r = Get(limo::LidarMessageType::kLivoxCustom, state.range(0), *storage);
  const limo::CalibrationConfig config;
  double read_s = 0.0, calibrate_s = 0.0;
  for (auto _ : state) {
    const auto t0 = std::chrono::steady_clock::now();
    const limo::BagData d = limo::ReadBag(r.bag, r.rig, config.input);
    const auto t1 = std::chrono::steady_clock::now();
    const limo::CalibrationResult res = limo::Calibrate(d.scan, d.encoder, r.rig, config);
    const auto t2 = std::chrono::steady_clock::now();
    read_s += std::chrono::duration<double>(t1 - t0).count();
    calibrate_s += std::chrono::duration<double>(t2 - t1).count();
    benchmark::DoNotOptimize(res.rig.extrinsic.roll_rad);
  }
  const auto n = static_cast<double>(state.iterations());
  state.counters["read_s"] = read_s / n;
  state.counters["calibrate_s"] = calibrate_s / n;
  Count(state, r.bag_mb, static_cast<std::size_t>(state.range(0)));
}

/// The storage alone: MessageSource::Read of one topic ("both": the two in one pass) of the whole
/// bag, no decoding (what ReadBag's LiDAR pass and motor pass cost before the decoders).
/// range(0): points simulated.
void BM_StorageRead(benchmark::State& state, const Storage* storage, const char* topic) {
  const Recording& r = Get(limo::LidarMessageType::kLivoxCustom, state.range(0), *storage);
  std::size_t bytes = 0, messages = 0;
  for (auto _ : state) {
    const std::unique_ptr<limo::bag::MessageSource> src = limo::bag::OpenMessageSource(r.bag);
    std::vector<std::size_t> wanted;
    for (std::size_t i = 0; i < src->topics().size(); ++i)
      if (src->topics()[i].name == topic || std::strcmp(topic, "both") == 0) wanted.push_back(i);
    bytes = messages = 0;
    std::uint8_t sum = 0;
    src->Read(wanted,
              std::numeric_limits<std::int64_t>::min(),
              std::numeric_limits<std::int64_t>::max(),
              [&](const limo::bag::StoredMessage& m) {
                bytes += m.size;
                ++messages;
                sum ^= m.size ? m.data[m.size - 1] : 0;
                return true;
              });
    benchmark::DoNotOptimize(sum);
  }
  Count(state, r.bag_mb, static_cast<std::size_t>(state.range(0)));
  state.counters["messages"] = static_cast<double>(messages);
  state.counters["message_MB"] = static_cast<double>(bytes) / 1e6;
}

/// The same data as the ROS 1 bag, as a binary PCD and a CSV.
void BM_ReadFiles(benchmark::State& state) {
  const std::int64_t n = state.range(0);
  const std::string stem = Temp().path() + "/files_" + std::to_string(n);
  const std::string pcd = stem + ".pcd", csv = stem + ".csv";
  if (!std::filesystem::exists(pcd)) {
    limo::WritePointCloud(pcd, Sim(n).scan, limo::CloudFormat::kPcdBinary);
    limo::WriteEncoderCsv(csv, Sim(n).encoder);
  }
  std::size_t points = 0;
  for (auto _ : state) {
    const limo::Scan s = limo::ReadPointCloud(pcd);
    const limo::EncoderSamples e = limo::ReadEncoderCsv(csv);
    points = s.size();
    benchmark::DoNotOptimize(e.times.data());
  }
  Count(state, static_cast<double>(DiskBytes(pcd) + DiskBytes(csv)) / 1e6, points);
}

void Configure(benchmark::internal::Benchmark* b) {
  b->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->Repetitions(5)
      ->ReportAggregatesOnly(true)
      ->ComputeStatistics("min", [](const std::vector<double>& v) {
        return *std::min_element(v.begin(), v.end());
      });
}

void RegisterBenchmarks() {
  using limo::LidarMessageType;
  const std::pair<const char*, LidarMessageType> lidars[] = {
      {"livox", LidarMessageType::kLivoxCustom}, {"pointcloud2", LidarMessageType::kPointCloud2}};
  for (const auto& [lidar_name, lidar] : lidars) {
    for (const Storage& s : kStorages) {
      const std::string name = std::string("BM_ReadBag/") + lidar_name + "/" + s.name;
      auto* b = benchmark::RegisterBenchmark(name.c_str(), BM_ReadBag, lidar, &s);
      if (lidar == LidarMessageType::kLivoxCustom && s.format == limo::bag::StorageFormat::kRos1)
        b->Args({100000, 100000});
      b->Args({500000, 500000});
      const bool whole =
          lidar == LidarMessageType::kLivoxCustom &&
          (std::strcmp(s.name, "ros1") == 0 || std::strcmp(s.name, "mcap_zstd") == 0);
      if (whole) b->Args({2000000, 0});
      b->Apply(Configure);
    }
  }
  for (const char* s : {"ros1", "mcap_zstd"}) {
    const std::string name = std::string("BM_CalibrateFromBag/livox/") + s;
    benchmark::RegisterBenchmark(name.c_str(), BM_CalibrateFromBag, &StorageNamed(s))
        ->Arg(500000)
        ->Apply(Configure);
  }
  for (const char* s : {"ros1", "mcap_zstd", "mcap_lz4", "mcap_none"}) {
    for (const char* topic : {"/livox/lidar", "/rotorpos", "both"}) {
      const char* what = std::strcmp(topic, "both") == 0        ? "both"
                         : std::strcmp(topic, "/rotorpos") == 0 ? "motor"
                                                                : "lidar";
      const std::string name = std::string("BM_StorageRead/livox/") + s + "/" + what;
      benchmark::RegisterBenchmark(name.c_str(), BM_StorageRead, &StorageNamed(s), topic)
          ->Arg(500000)
          ->Apply(Configure);
    }
  }
  benchmark::RegisterBenchmark("BM_ReadFiles", BM_ReadFiles)->Arg(500000)->Apply(Configure);
}

// --- memory check --------------------------------------------------------------------------

/// A field of /proc/self/status in bytes (e.g. "VmRSS", "VmHWM"); 0 when absent.
std::uint64_t StatusBytes(const char* field) {
  std::ifstream in("/proc/self/status");
  std::string line;
  const std::string key = std::string(field) + ":";
  while (std::getline(in, line)) {
    if (line.compare(0, key.size(), key) == 0)
      return std::strtoull(line.c_str() + key.size(), nullptr, 10) * 1024;  // "... kB"
  }
  return 0;
}

/// `--memory_read <bag> <max_points>`, in a fresh process: one ReadBag of a bag that
/// WriteSimulatedBag wrote with its default topics; prints
/// "<rss_before> <hwm_after> <points> <result_bytes> <seconds>".
int MemoryRead(const std::string& bag, std::size_t max_points) {
  // The streams WriteSimulatedBag returns for its default options.
  limo::Rig rig;
  rig.lidar.topic = "/livox/lidar";
  rig.motor_stream.topic = "/rotorpos";
  rig.motor.units = limo::AngleUnits::kDeg;
  limo::InputConfig in;
  in.max_points = max_points;
  const std::uint64_t before = StatusBytes("VmRSS");
  const auto t0 = std::chrono::steady_clock::now();
  const limo::BagData d = limo::ReadBag(bag, rig, in);
  const auto t1 = std::chrono::steady_clock::now();
  const std::uint64_t hwm = StatusBytes("VmHWM");
  const std::uint64_t result =
      d.scan.points.capacity() * sizeof(Eigen::Vector3d) +
      d.scan.times.capacity() * sizeof(double) + d.scan.intensity.capacity() * sizeof(float) +
      (d.encoder.times.capacity() + d.encoder.angles.capacity()) * sizeof(double);
  std::printf("%llu %llu %zu %llu %.6f\n",
              static_cast<unsigned long long>(before),
              static_cast<unsigned long long>(hwm),
              d.scan.size(),
              static_cast<unsigned long long>(result),
              std::chrono::duration<double>(t1 - t0).count());
  return 0;
}

/// Runs this program again with `args` and returns its standard output.
std::string RunSelf(const std::vector<std::string>& args) {
  int fds[2];
  if (pipe(fds) != 0) throw limo::Error(limo::ErrorCode::kIo, "pipe failed");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_adddup2(&actions, fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_addclose(&actions, fds[0]);
  std::vector<std::string> all = {"/proc/self/exe"};
  all.insert(all.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : all) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_t pid = 0;
  const std::string exe = std::filesystem::read_symlink("/proc/self/exe").string();
  const int rc = posix_spawn(&pid, exe.c_str(), &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  close(fds[1]);
  if (rc != 0) {
    close(fds[0]);
    throw limo::Error(limo::ErrorCode::kIo, "cannot run " + exe);
  }
  std::string out;
  char buf[4096];
  ssize_t n = 0;
  while ((n = read(fds[0], buf, sizeof buf)) > 0) out.append(buf, static_cast<std::size_t>(n));
  close(fds[0]);
  int status = 0;
  waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0)
    throw limo::Error(limo::ErrorCode::kIo, "the memory read failed: " + out);
  return out;
}

/// `--memory`: writes the bags, reads each in a fresh process, prints JSON.
int Memory() {
  struct Case {
    std::int64_t bag_points;
    const char* storage;
    std::size_t max_points;
  };
  const Case cases[] = {
      {500000, "mcap_zstd", 0},
      {4000000, "mcap_zstd", 500000},
      {4000000, "mcap_zstd", 2000000},
      {4000000, "mcap_zstd", 0},
      {4000000, "ros1", 500000},
      {4000000, "ros1", 0},
  };
  std::map<std::pair<std::int64_t, std::string>, std::pair<std::string, double>> bags;
  for (const Case& c : cases) {
    const auto key = std::make_pair(c.bag_points, std::string(c.storage));
    if (bags.count(key)) continue;
    const Storage& s = StorageNamed(c.storage);
    const std::string path =
        Temp().path() + "/memory_" + std::to_string(c.bag_points) + "_" + s.name + s.suffix;
    const Recording r = WriteBag(path, Sim(c.bag_points), limo::LidarMessageType::kLivoxCustom, s);
    bags[key] = {r.bag, r.bag_mb};
  }
  std::printf("[\n");
  bool first = true;
  for (const Case& c : cases) {
    const auto& [path, mb] = bags.at({c.bag_points, std::string(c.storage)});
    std::istringstream out(RunSelf({"--memory_read", path, std::to_string(c.max_points)}));
    unsigned long long before = 0, hwm = 0, result = 0;
    std::size_t points = 0;
    double seconds = 0.0;
    out >> before >> hwm >> points >> result >> seconds;
    std::printf(
        "%s  {\"storage\": \"%s\", \"bag_points\": %lld, \"bag_MB\": %.1f, "
        "\"max_points\": %zu, \"points\": %zu, \"rss_before_MB\": %.1f, "
        "\"peak_growth_MB\": %.1f, \"result_MB\": %.1f, \"read_s\": %.4f}",
        first ? "" : ",\n",
        c.storage,
        static_cast<long long>(c.bag_points),
        mb,
        c.max_points,
        points,
        static_cast<double>(before) / 1e6,
        static_cast<double>(hwm - std::min(hwm, before)) / 1e6,
        static_cast<double>(result) / 1e6,
        seconds);
    first = false;
  }
  std::printf("\n]\n");
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    if (argc == 4 && std::strcmp(argv[1], "--memory_read") == 0)
      return MemoryRead(argv[2], std::strtoull(argv[3], nullptr, 10));
    if (argc == 2 && std::strcmp(argv[1], "--memory") == 0) return Memory();
  } catch (const limo::Error& e) {
    std::fprintf(stderr, "limo_bench_bag: %s\n", e.what());
    return 1;
  }
  // As the `limo` tool does (apps/limo.cpp): keep freed blocks in the heap, so that repeated
  // reads do not pay first-touch page faults again.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  RegisterBenchmarks();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
