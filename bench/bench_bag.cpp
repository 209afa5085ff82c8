// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Bag reading speed (Google Benchmark). Requirement: a 500k-point bag read in well under the
// calibration's own time. Median of 5 repetitions; scripts/bench_bag.sh writes docs/bag_speed.md.
//
//  - BM_ReadBag/<lidar>/<points>/<max_points>: limo::ReadBag of a simulated recording (room
//    scene, seed 1; Livox CustomMsg or Livox-style PointCloud2 at 10 Hz, String motor at
//    500 Hz), window input.max_points = max_points (0: the whole bag); what
//    `limo calibrate --bag` does before calibrating.
//  - BM_CalibrateFromBag/livox/500000: ReadBag + Calibrate, default config: the whole run.
//  - BM_ReadFiles/500000: ReadPointCloud (pcd-binary) + ReadEncoderCsv of the same data.
// The bags and files are written once, outside the timing, in a temporary directory.

#include <benchmark/benchmark.h>
#include <malloc.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <map>
#include <string>

#include "bench_temp_dir.hpp"
#include "limo/bag/bag.hpp"
#include "limo/core/error.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

namespace {

limo::bench::TempDir& Temp() {
  static limo::bench::TempDir dir("limo_bench_bag");
  return dir;
}

struct Recording {
  std::string bag, pcd, csv;
  limo::Rig rig;  ///< initial guess with the bag's stream settings
  double bag_mb = 0.0;
};

/// Simulated once per (lidar type, points).
const Recording& Get(limo::LidarMessageType lidar, std::int64_t points) {
  static std::map<std::pair<int, std::int64_t>, Recording> cache;
  const auto key = std::make_pair(static_cast<int>(lidar), points);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  limo::SimulationConfig sc;
  sc.num_points = static_cast<std::size_t>(points);
  sc.motor.units = limo::AngleUnits::kDeg;  // a String motor records degrees
  const limo::Simulation sim = limo::Simulate(sc);
  const std::string stem =
      Temp().path() + "/" + std::to_string(key.first) + "_" + std::to_string(points);
  Recording r;
  r.bag = stem + ".bag";
  r.pcd = stem + ".pcd";
  r.csv = stem + ".csv";
  limo::SimulatedBagOptions o;
  o.lidar = lidar;
  const limo::Rig streams = limo::WriteSimulatedBag(r.bag, sim.scan, sim.encoder, sim.truth, o);
  r.rig = sim.initial;
  r.rig.lidar = streams.lidar;
  r.rig.motor_stream = streams.motor_stream;
  r.rig.motor.units = streams.motor.units;
  limo::WritePointCloud(r.pcd, sim.scan, limo::CloudFormat::kPcdBinary);
  limo::WriteEncoderCsv(r.csv, sim.encoder);
  r.bag_mb = static_cast<double>(std::filesystem::file_size(r.bag)) / 1e6;
  return cache.emplace(key, std::move(r)).first->second;
}

void Count(benchmark::State& state, const Recording& r, std::size_t points) {
  state.counters["points"] = static_cast<double>(points);
  state.counters["bag_MB"] = r.bag_mb;
  state.counters["points_per_s"] = benchmark::Counter(
      static_cast<double>(points), benchmark::Counter::kIsIterationInvariantRate);
}

/// range(0): points simulated; range(1): input.max_points (0: the whole bag).
void BM_ReadBag(benchmark::State& state, limo::LidarMessageType lidar) {
  const Recording& r = Get(lidar, state.range(0));
  limo::InputConfig in;
  in.max_points = static_cast<std::size_t>(state.range(1));
  std::size_t points = 0;
  for (auto _ : state) {
    const limo::BagData d = limo::ReadBag(r.bag, r.rig, in);
    points = d.scan.size();
    benchmark::DoNotOptimize(d.scan.points.data());
  }
  Count(state, r, points);
}

void BM_CalibrateFromBag(benchmark::State& state) {
  const Recording& r = Get(limo::LidarMessageType::kLivoxCustom, state.range(0));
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
  Count(state, r, static_cast<std::size_t>(state.range(0)));
}

void BM_ReadFiles(benchmark::State& state) {
  const Recording& r = Get(limo::LidarMessageType::kLivoxCustom, state.range(0));
  std::size_t points = 0;
  for (auto _ : state) {
    const limo::Scan s = limo::ReadPointCloud(r.pcd);
    const limo::EncoderSamples e = limo::ReadEncoderCsv(r.csv);
    points = s.size();
    benchmark::DoNotOptimize(e.times.data());
  }
  Count(state, r, points);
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

}  // namespace

BENCHMARK_CAPTURE(BM_ReadBag, livox, limo::LidarMessageType::kLivoxCustom)
    ->Args({100000, 100000})
    ->Args({500000, 500000})
    ->Args({2000000, 0})
    ->Apply(Configure);
BENCHMARK_CAPTURE(BM_ReadBag, pointcloud2, limo::LidarMessageType::kPointCloud2)
    ->Args({500000, 500000})
    ->Apply(Configure);
BENCHMARK(BM_CalibrateFromBag)->Name("BM_CalibrateFromBag/livox")->Arg(500000)->Apply(Configure);
BENCHMARK(BM_ReadFiles)->Arg(500000)->Apply(Configure);

int main(int argc, char** argv) {
  // As the `limo` tool does (apps/limo.cpp): keep freed blocks in the heap, so that repeated
  // reads do not pay first-touch page faults again.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
