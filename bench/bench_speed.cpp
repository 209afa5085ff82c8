// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Speed benchmark (Google Benchmark). Requirement: 500k points calibrated in at most 0.5 s wall
// on the 2-core reference machine, file loading included, with a per-stage breakdown, and how
// the time grows from 100k to 5M points; median of 5 repetitions. Produces docs/speed.json and,
// through scripts/speed_table.py, docs/speed.md:
//   scripts/bench_speed.sh
//
//  - BM_CalibrateFromFiles/<points>: ReadRig + ReadPointCloud + ReadEncoderCsv + Calibrate with
//    the default config, exactly what `limo calibrate` does. The files (pcd-binary scan, encoder
//    CSV, initial rig) of the standard room scene (SimulationConfig defaults, seed 1) are
//    simulated and written once per point count, outside the timing.
//  - BM_LoadPcd/<format>/<points>: ReadPointCloud alone, pcd-binary and pcd-binary-compressed.
//  - BM_CalibrateInMemory/<scene>/500000: Calibrate alone on the room, trees and pipes scenes.
//  - BM_CalibrateFromFiles/<condition>/<scene>/500000: as BM_CalibrateFromFiles under issue 15's
//    conditions (bench/conditions.hpp: "issue15" on room, trees and pipes, "issue15hall" on
//    room; seed 1, pcd-binary files written once), where the time offset is estimated under the
//    motor's speed ripple (issue 15 item 4).
//  - BM_Floor/<condition>/<scene>/500000: the floor issue 15 measures against, on the same
//    files: ReadRig + ReadPointCloud + ReadEncoderCsv, the MotorTrajectory, then every point's
//    motor angle theta(t + dt) looked up and every point mapped once into the base frame with the
//    initial rig (AssembleScan: p_B = Rz(theta) (R p_L + t), a single-threaded loop), the cloud
//    kept. Counters: points, load_s (the three reads), motor_s (the trajectory), assemble_s.
//
// `limo_bench_speed --write_case=<condition>/<scene>/<points> --out=<dir>` writes that case's
// files (scan.pcd, encoder.csv, initial.yaml, truth.yaml), exactly as the benchmark does, and
// exits: scripts/bench_speed.sh times fresh `limo calibrate` and `limo assemble` processes on them.
//
// Counters: points; per-stage seconds from CalibrationResult::timings ("<stage>_s", averaged
// over the iterations); file loading seconds ("load_s"); errors of the (last) run against the
// simulation truth (roll_err_deg, pitch_err_deg, x_err_mm, y_err_mm; absolute values), so a
// speed-up that breaks the accuracy shows; outer passes, solver iterations, minor page faults
// and the CPU time other processes took ("other_cpu_s", contention on a shared machine) per run;
// whether the time offset was estimated ("dt_estimated", CalibrationResult::time_offset_estimated)
// and its error ("dt_err_us", |dt - true dt|).

#include <benchmark/benchmark.h>
#include <malloc.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "bench_temp_dir.hpp"
#include "conditions.hpp"
#include "limo/core/config.hpp"
#include "limo/core/error.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/sim/simulate.hpp"

namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

const std::vector<std::int64_t> kFilePoints = {100000, 250000, 500000, 1000000, 2000000, 5000000};
const limo::SceneKind kScenes[] = {
    limo::SceneKind::kRoom, limo::SceneKind::kTrees, limo::SceneKind::kPipes};
const limo::CloudFormat kFormats[] = {limo::CloudFormat::kPcdBinary,
                                      limo::CloudFormat::kPcdBinaryCompressed};

limo::bench::TempDir& Temp() {
  static limo::bench::TempDir dir("limo_bench_speed");
  return dir;
}

limo::Simulation SimulateStandard(limo::SceneKind scene, std::size_t points) {
  limo::SimulationConfig sc;  // the standard scene: defaults, seed 1
  sc.scene = scene;
  sc.seed = 1;
  sc.num_points = points;
  return limo::Simulate(sc);
}

// In-memory simulations, one per (scene, points) per process.
const limo::Simulation& GetSimulation(limo::SceneKind scene, std::size_t points) {
  static std::map<std::pair<int, std::size_t>, std::unique_ptr<limo::Simulation>> cache;
  auto& slot = cache[{static_cast<int>(scene), points}];
  if (!slot) slot = std::make_unique<limo::Simulation>(SimulateStandard(scene, points));
  return *slot;
}

// The files of the standard room scene with N points, and its truth. Simulated and written once
// per N per process (the 5M case takes a while); the in-memory scan is not kept.
struct SimFiles {
  std::map<int, std::string> points;  // by CloudFormat
  std::string encoder, initial;
  limo::Rig truth, initial_rig;
};

const SimFiles& GetFiles(std::size_t points) {
  static std::map<std::size_t, SimFiles> cache;
  auto it = cache.find(points);
  if (it != cache.end()) return it->second;
  const limo::Simulation sim = SimulateStandard(limo::SceneKind::kRoom, points);
  const std::string dir = Temp().path() + "/room_" + std::to_string(points);
  std::filesystem::create_directories(dir);
  SimFiles f;
  for (const limo::CloudFormat format : kFormats) {
    const std::string path = dir + "/scan_" + limo::ToString(format) + ".pcd";
    limo::WritePointCloud(path, sim.scan, format);
    f.points[static_cast<int>(format)] = path;
  }
  f.encoder = dir + "/encoder.csv";
  f.initial = dir + "/initial.yaml";
  limo::WriteEncoderCsv(f.encoder, sim.encoder);
  limo::WriteRig(f.initial, sim.initial);
  f.truth = sim.truth;
  f.initial_rig = sim.initial;
  return cache.emplace(points, std::move(f)).first->second;
}

// One case of issue 15's conditions: a named condition of bench/conditions.hpp on a scene.
struct ConditionCase {
  const char* condition;
  const char* scene;
};
const ConditionCase kConditionCases[] = {
    {"issue15", "room"}, {"issue15", "trees"}, {"issue15", "pipes"}, {"issue15hall", "room"}};
constexpr std::int64_t kConditionPoints = 500000;

// The simulation of `condition` on `scene` with N points, seed 1 (as limo_matrix builds it).
limo::Simulation SimulateCondition(const std::string& condition,
                                   const std::string& scene,
                                   std::size_t points) {
  std::vector<limo::bench::Condition> selected;
  if (!limo::bench::SelectConditions({condition}, &selected))
    throw limo::Error(limo::ErrorCode::kInvalidConfig, "unknown condition " + condition);
  limo::SimulationConfig sc = limo::bench::ConditionConfig(selected.front(), scene, 1, "");
  sc.num_points = points;
  return limo::Simulate(sc);
}

// Writes the files of a simulation into `dir`: scan.pcd (pcd-binary), encoder.csv, initial.yaml
// and truth.yaml.
SimFiles WriteSimFiles(const limo::Simulation& sim, const std::string& dir) {
  std::filesystem::create_directories(dir);
  SimFiles f;
  const std::string scan = dir + "/scan.pcd";
  limo::WritePointCloud(scan, sim.scan, limo::CloudFormat::kPcdBinary);
  f.points[static_cast<int>(limo::CloudFormat::kPcdBinary)] = scan;
  f.encoder = dir + "/encoder.csv";
  f.initial = dir + "/initial.yaml";
  limo::WriteEncoderCsv(f.encoder, sim.encoder);
  limo::WriteRig(f.initial, sim.initial);
  limo::WriteRig(dir + "/truth.yaml", sim.truth);
  f.truth = sim.truth;
  f.initial_rig = sim.initial;
  return f;
}

// The files of a condition case, simulated and written once per process (pcd-binary only).
const SimFiles& GetConditionFiles(const std::string& condition,
                                  const std::string& scene,
                                  std::size_t points) {
  static std::map<std::string, SimFiles> cache;
  const std::string key = condition + "_" + scene + "_" + std::to_string(points);
  auto it = cache.find(key);
  if (it != cache.end()) return it->second;
  SimFiles f =
      WriteSimFiles(SimulateCondition(condition, scene, points), Temp().path() + "/" + key);
  return cache.emplace(key, std::move(f)).first->second;
}

// The truth expressed in the result's gauge (yaw and z of the initial rig), as `limo calibrate
// --truth` reports it.
limo::Extrinsic TruthInGauge(const limo::Extrinsic& truth, const limo::Extrinsic& initial) {
  const Eigen::Matrix3d G = limo::RotZ(initial.yaw_rad - truth.yaw_rad);
  limo::Extrinsic e = limo::Extrinsic::FromRotation(G * truth.Rotation(), G * truth.translation);
  e.translation.z() = initial.translation.z();
  return e;
}

long MinorFaults() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return u.ru_minflt;
}

// CPU seconds of the whole machine (busy, steal included, from /proc/stat) and of this process,
// to show how much other work competed for the cores during a measurement.
struct CpuClock {
  double machine_s = 0.0;
  double own_s = 0.0;
  static CpuClock Now() {
    CpuClock c;
    std::ifstream stat("/proc/stat");
    std::string cpu;
    unsigned long long user = 0, nice = 0, system = 0, idle = 0, iowait = 0, irq = 0, softirq = 0,
                       steal = 0;
    if (stat >> cpu >> user >> nice >> system >> idle >> iowait >> irq >> softirq >> steal)
      c.machine_s = static_cast<double>(user + nice + system + irq + softirq + steal) /
                    static_cast<double>(sysconf(_SC_CLK_TCK));
    rusage u{};
    getrusage(RUSAGE_SELF, &u);
    c.own_s = static_cast<double>(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
              1e-6 * static_cast<double>(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
    return c;
  }
};

// Sums the per-stage times over the iterations and reports their means, with the accuracy of
// the last run, as counters.
class StageCounters {
 public:
  StageCounters() : faults_at_start_(MinorFaults()), cpu_at_start_(CpuClock::Now()) {}
  void Add(const limo::CalibrationResult& r) {
    for (const auto& t : r.timings) {
      if (!index_.count(t.name)) {
        index_[t.name] = stages_.size();
        stages_.push_back({t.name, 0.0});
      }
      stages_[index_[t.name]].seconds += t.seconds;
    }
    calibrate_s_ += r.runtime_s;
    last_ = r;
    ++runs_;
  }
  void AddLoad(double seconds) { load_s_ += seconds; }

  void Report(benchmark::State& state,
              const limo::Rig& truth,
              const limo::Rig& initial,
              bool with_load) const {
    if (runs_ == 0) return;
    const double n = static_cast<double>(runs_);
    state.counters["points"] = static_cast<double>(last_.input_points);
    for (const auto& s : stages_) state.counters[s.name + "_s"] = s.seconds / n;
    state.counters["calibrate_s"] = calibrate_s_ / n;
    if (with_load) state.counters["load_s"] = load_s_ / n;
    const limo::Extrinsic t = TruthInGauge(truth.extrinsic, initial.extrinsic);
    const limo::Extrinsic& a = last_.rig.extrinsic;
    state.counters["roll_err_deg"] = std::abs(a.roll_rad - t.roll_rad) * kRadToDeg;
    state.counters["pitch_err_deg"] = std::abs(a.pitch_rad - t.pitch_rad) * kRadToDeg;
    state.counters["x_err_mm"] = std::abs(a.translation.x() - t.translation.x()) * 1e3;
    state.counters["y_err_mm"] = std::abs(a.translation.y() - t.translation.y()) * 1e3;
    state.counters["converged"] = last_.converged ? 1.0 : 0.0;
    state.counters["dt_estimated"] = last_.time_offset_estimated ? 1.0 : 0.0;
    state.counters["dt_err_us"] =
        std::abs(last_.rig.motor.time_offset_s - truth.motor.time_offset_s) * 1e6;
    state.counters["passes"] = static_cast<double>(last_.passes.size());
    state.counters["solver_iterations"] = last_.solver_iterations;
    // Minor page faults per run: large blocks the heap does not keep (above glibc's largest
    // mmap threshold, 32 MB) are mapped, faulted in and unmapped again on every use.
    state.counters["page_faults"] = static_cast<double>(MinorFaults() - faults_at_start_) / n;
    // CPU seconds other processes (or the hypervisor) took per run (10 ms resolution): well
    // above 0, the measurement competed with other work for the cores.
    const CpuClock cpu = CpuClock::Now();
    const double other =
        (cpu.machine_s - cpu_at_start_.machine_s) - (cpu.own_s - cpu_at_start_.own_s);
    state.counters["other_cpu_s"] = std::max(0.0, other) / n;
  }

 private:
  std::map<std::string, std::size_t> index_;
  std::vector<limo::StageTiming> stages_;
  double calibrate_s_ = 0.0;
  double load_s_ = 0.0;
  std::size_t runs_ = 0;
  long faults_at_start_ = 0;
  CpuClock cpu_at_start_;
  limo::CalibrationResult last_;
};

// ReadRig + ReadPointCloud + ReadEncoderCsv + Calibrate(default config) on `files`.
void CalibrateFromFiles(benchmark::State& state, const SimFiles& files) {
  const std::string& scan_path = files.points.at(static_cast<int>(limo::CloudFormat::kPcdBinary));
  const limo::CalibrationConfig config;  // the default config of `limo calibrate`
  StageCounters counters;
  for (auto _ : state) {
    try {
      const auto t0 = std::chrono::steady_clock::now();
      const limo::Rig rig = limo::ReadRig(files.initial);
      const limo::Scan scan = limo::ReadPointCloud(scan_path);
      const limo::EncoderSamples encoder = limo::ReadEncoderCsv(files.encoder);
      counters.AddLoad(
          std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
      counters.Add(limo::Calibrate(scan, encoder, rig, config));
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
  counters.Report(state, files.truth, files.initial_rig, true);
}

// `limo calibrate` on the standard room scene with N points.
void BM_CalibrateFromFiles(benchmark::State& state) {
  const auto points = static_cast<std::size_t>(state.range(0));
  const SimFiles* files = nullptr;
  try {
    files = &GetFiles(points);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  CalibrateFromFiles(state, *files);
}

// `limo calibrate` on a case of issue 15's conditions.
void BM_CalibrateFromFilesCondition(benchmark::State& state, ConditionCase c) {
  const SimFiles* files = nullptr;
  try {
    files = &GetConditionFiles(c.condition, c.scene, static_cast<std::size_t>(state.range(0)));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  CalibrateFromFiles(state, *files);
}

// The floor of issue 15 on a case's files: read, look up every point's motor angle, map every
// point once into the base frame with the initial rig (single-threaded), keep the cloud.
void BM_Floor(benchmark::State& state, ConditionCase c) {
  const SimFiles* files = nullptr;
  try {
    files = &GetConditionFiles(c.condition, c.scene, static_cast<std::size_t>(state.range(0)));
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const std::string& scan_path = files->points.at(static_cast<int>(limo::CloudFormat::kPcdBinary));
  const double max_gap_s = limo::CalibrationConfig().preprocess.max_encoder_gap_s;
  double load_s = 0.0, motor_s = 0.0, assemble_s = 0.0;
  std::size_t runs = 0, mapped = 0, dropped = 0;
  using Clock = std::chrono::steady_clock;
  const auto seconds = [](Clock::time_point a, Clock::time_point b) {
    return std::chrono::duration<double>(b - a).count();
  };
  for (auto _ : state) {
    try {
      const auto t0 = Clock::now();
      const limo::Rig rig = limo::ReadRig(files->initial);
      const limo::Scan scan = limo::ReadPointCloud(scan_path);
      const limo::EncoderSamples encoder = limo::ReadEncoderCsv(files->encoder);
      const auto t1 = Clock::now();
      const limo::MotorTrajectory motor(encoder, rig.motor);
      const auto t2 = Clock::now();
      // theta(t + dt) per point (sorted times: O(1) amortised), p_B = Rz(theta) (R p_L + t).
      const limo::Scan base = limo::AssembleScan(scan, motor, rig, max_gap_s, &dropped);
      benchmark::DoNotOptimize(base.points.data());
      benchmark::ClobberMemory();
      const auto t3 = Clock::now();
      load_s += seconds(t0, t1);
      motor_s += seconds(t1, t2);
      assemble_s += seconds(t2, t3);
      mapped = base.size();
      ++runs;
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
  if (runs == 0) return;
  const double n = static_cast<double>(runs);
  state.counters["points"] = static_cast<double>(mapped + dropped);
  state.counters["mapped"] = static_cast<double>(mapped);
  state.counters["load_s"] = load_s / n;
  state.counters["motor_s"] = motor_s / n;
  state.counters["assemble_s"] = assemble_s / n;
  state.counters["threads"] = 1;  // the look-up and map loop (AssembleScan) is serial
}

// ReadPointCloud alone.
void BM_LoadPcd(benchmark::State& state, limo::CloudFormat format) {
  const auto points = static_cast<std::size_t>(state.range(0));
  const SimFiles* files = nullptr;
  try {
    files = &GetFiles(points);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const std::string& path = files->points.at(static_cast<int>(format));
  std::size_t read = 0;
  for (auto _ : state) {
    try {
      const limo::Scan scan = limo::ReadPointCloud(path);
      read = scan.size();
      benchmark::DoNotOptimize(scan.points.data());
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
  state.counters["points"] = static_cast<double>(read);
  std::error_code ec;
  state.counters["file_mb"] = static_cast<double>(std::filesystem::file_size(path, ec)) / 1e6;
}

// Calibrate alone on a simulated scene.
void BM_CalibrateInMemory(benchmark::State& state, limo::SceneKind scene) {
  const auto points = static_cast<std::size_t>(state.range(0));
  const limo::Simulation* sim = nullptr;
  try {
    sim = &GetSimulation(scene, points);
  } catch (const std::exception& e) {
    state.SkipWithError(e.what());
    return;
  }
  const limo::CalibrationConfig config;
  StageCounters counters;
  for (auto _ : state) {
    try {
      counters.Add(limo::Calibrate(sim->scan, sim->encoder, sim->initial, config));
    } catch (const std::exception& e) {
      state.SkipWithError(e.what());
      break;
    }
  }
  counters.Report(state, sim->truth, sim->initial, false);
}

// Median (and mean, stddev, cv) of 5 repetitions, wall time in ms.
benchmark::internal::Benchmark* Timed(benchmark::internal::Benchmark* b) {
  return b->Unit(benchmark::kMillisecond)
      ->UseRealTime()
      ->Repetitions(5)
      ->ReportAggregatesOnly(true);
}

void RegisterAll() {
  benchmark::internal::Benchmark* b =
      Timed(benchmark::RegisterBenchmark("BM_CalibrateFromFiles", BM_CalibrateFromFiles));
  for (const std::int64_t n : kFilePoints) b->Arg(n);
  for (const limo::CloudFormat format : kFormats) {
    b = Timed(benchmark::RegisterBenchmark(
        (std::string("BM_LoadPcd/") + limo::ToString(format)).c_str(), BM_LoadPcd, format));
    for (const std::int64_t n : kFilePoints) b->Arg(n);
  }
  for (const limo::SceneKind scene : kScenes)
    Timed(benchmark::RegisterBenchmark(
              (std::string("BM_CalibrateInMemory/") + limo::ToString(scene)).c_str(),
              BM_CalibrateInMemory,
              scene))
        ->Arg(500000);
  for (const ConditionCase& c : kConditionCases) {
    const std::string name = std::string(c.condition) + "/" + c.scene;
    Timed(benchmark::RegisterBenchmark(
              ("BM_CalibrateFromFiles/" + name).c_str(), BM_CalibrateFromFilesCondition, c))
        ->Arg(kConditionPoints);
    Timed(benchmark::RegisterBenchmark(("BM_Floor/" + name).c_str(), BM_Floor, c))
        ->Arg(kConditionPoints);
  }
}

// --write_case=<condition>/<scene>/<points> --out=<dir>: writes the case's files and returns
// true (the program then exits); false when neither flag is given. Throws on bad values.
bool WriteCaseFromArgs(int* argc, char** argv) {
  std::string spec, out;
  int kept = 1;
  for (int i = 1; i < *argc; ++i) {
    if (std::strncmp(argv[i], "--write_case=", 13) == 0) {
      spec = argv[i] + 13;
    } else if (std::strncmp(argv[i], "--out=", 6) == 0) {
      out = argv[i] + 6;
    } else {
      argv[kept++] = argv[i];
    }
  }
  *argc = kept;
  if (spec.empty() && out.empty()) return false;
  const std::size_t a = spec.find('/'), b = spec.rfind('/');
  if (spec.empty() || out.empty() || a == std::string::npos || a == b)
    throw limo::Error(limo::ErrorCode::kInvalidConfig,
                      "use --write_case=<condition>/<scene>/<points> --out=<dir>");
  const std::size_t points = std::stoul(spec.substr(b + 1));
  WriteSimFiles(SimulateCondition(spec.substr(0, a), spec.substr(a + 1, b - a - 1), points), out);
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  // Each outer pass allocates and frees tens of MB; by default glibc returns such blocks to the
  // kernel and every pass pays the page faults again (a third of the run time measured on a VM).
  // Keep freed memory in the heap instead.
  mallopt(M_MMAP_THRESHOLD, 32 << 20);  // the largest value glibc accepts
  mallopt(M_TRIM_THRESHOLD, 1 << 30);
  try {
    if (WriteCaseFromArgs(&argc, argv)) return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "limo_bench_speed: %s\n", e.what());
    return 2;
  }
  benchmark::AddCustomContext("nproc", std::to_string(sysconf(_SC_NPROCESSORS_ONLN)));
  benchmark::AddCustomContext("limo_build_type", LIMO_BUILD_TYPE);
  RegisterAll();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
