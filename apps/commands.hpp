// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Sub-commands of the `limo` tool. Only the CLI prints; the library returns values and errors.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/eval/experiments.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/sim/simulate.hpp"

namespace limo::cli {

// Exit codes: one per failure class (documented in the README).
constexpr int kExitOk = 0;
constexpr int kExitInternal = 1;
constexpr int kExitUsage = 2;
constexpr int kExitConfig = 3;
constexpr int kExitIo = 4;
constexpr int kExitParse = 5;
constexpr int kExitInput = 6;
constexpr int kExitDegenerate = 7;
constexpr int kExitNotConverged = 8;
constexpr int kExitUnconstrained = 9;  ///< result written, but a parameter is unconstrained
int ExitCodeOf(ErrorCode code);

/// Where a scan and its encoder come from: a bag, or a point file plus an encoder CSV.
struct InputOptions {
  std::string points, encoder, bag;
  std::string lidar_topic, motor_topic;  // override the rig's lidar.topic / motor.topic
  std::string time_field, time_unit;     // override the rig's lidar.time_field / time_unit
  double start = -1.0, duration = -1.0;  // override input.start_s / duration_s (< 0: keep)
  std::int64_t max_points = -1;          // override input.max_points (< 0: keep)
  void Add(CLI::App* c);
};

/// Report sources shared by calibrate --report and limo report.
struct ReportOptions {
  std::string path;              // --report / -o: the HTML file
  std::string sweep, stability;  // JSON files of limo sweep / limo stability to include
  std::string regions;           // region boxes (YAML); empty: found automatically
};
/// calibrate's data: one recording, or several calibrated jointly (repeated --points/--encoder
/// pairs and --bag). Per-recording settings are given once (for all) or once per recording.
struct RecordingsOptions {
  std::vector<std::string> points, encoders, bags;
  std::vector<std::string> lidar_topics, motor_topics;  // once, or once per --bag
  std::vector<double> starts, durations;                // once, or once per recording
  std::string time_field, time_unit;
  std::int64_t max_points = -1;
  void Add(CLI::App* c);
  /// One InputOptions per recording: the --points/--encoder pairs in order, then the --bag
  /// files in order. Throws kInvalidConfig when the counts do not fit.
  std::vector<InputOptions> Split() const;
};
struct CalibrateOptions {
  RecordingsOptions in;
  std::string rig, output, config, truth, method = "limo";
  std::string time_offset, deskewed;
  ReportOptions report;
  int threads = -1;
  std::int64_t seed = -1;
  bool verbose = false, quiet = false;
};
struct InspectOptions {
  std::string bag, rig, lidar_topic, motor_topic;
};
struct ExtractOptions {
  InputOptions in;
  std::string rig, out = "extracted", format = "pcd-binary";
  bool quiet = false;
};
struct AssembleOptions {
  InputOptions in;
  std::string rig, cloud, out_bag, topic = "/limo/points", frame = "base", compression;
  std::string out_format = "auto";
  bool no_lidar_copy = false, quiet = false;
  double max_gap = 0.1, min_range = 0.0, max_range = 0.0;
};
struct SimulateOptions {
  std::string out = "sim", scene = "room", real_scan, format = "pcd-binary";
  SimulationConfig config;
  double speed_rpm = -1.0;  // < 0: keep config.motor_speed_rad_s; 0: a motor that stands still
  std::string units = "rad";
  // --bag: also write the recording as a bag (ROS 1, MCAP or sqlite3: --bag-format)
  std::string bag, bag_lidar = "livox", bag_motor = "string", bag_format = "auto";
  bool quiet = false;
};
struct DemoOptions {
  std::string out = "limo-demo", scene = "room", method = "limo";
  std::int64_t seed = 7;
  std::size_t points = 500000;
  bool verbose = false;
};
struct ConfigOptions {
  std::string method = "limo";
};
struct EvaluateOptions {
  InputOptions in;
  std::vector<std::string> rigs, labels;
  std::string truth, regions, save_regions, csv, json, config;
};
/// What the experiments (sweep, stability) share: the data, the initial rig, the truth, a
/// parameter YAML and the output files.
struct ExperimentOptions {
  InputOptions in;
  std::string rig, truth, config, csv, json, report;
  bool quiet = false;
};
struct SweepOptions : ExperimentOptions {
  std::string regions;
  std::vector<double> voxels, planarities;
};
struct StabilityOptions : ExperimentOptions {
  std::vector<std::string> methods = {"limo", "vanilla"};
  int batches = 5;
};
/// `limo export`: the calibrated motor -> lidar transform for a robot description or tf.
struct ExportOptions {
  std::string file, as, parent = "motor", child = "lidar", name = "limo_lidar_joint", output;
};
struct ReportCommandOptions {
  InputOptions in;
  std::string result, truth;
  ReportOptions report;
};

void AddCalibrate(CLI::App* app, CalibrateOptions* o);
void AddInspect(CLI::App* app, InspectOptions* o);
void AddExtract(CLI::App* app, ExtractOptions* o);
void AddAssemble(CLI::App* app, AssembleOptions* o);
int RunInspect(const InspectOptions& o);
int RunExtract(const ExtractOptions& o);
int RunAssemble(const AssembleOptions& o);
void AddSimulate(CLI::App* app, SimulateOptions* o);
void AddDemo(CLI::App* app, DemoOptions* o);
void AddConfig(CLI::App* app, ConfigOptions* o);
int RunCalibrate(const CalibrateOptions& o);
int RunSimulate(const SimulateOptions& o);
int RunDemo(const DemoOptions& o);
int RunConfig(const ConfigOptions& o);
void AddEvaluate(CLI::App* app, EvaluateOptions* o);
void AddSweep(CLI::App* app, SweepOptions* o);
void AddStability(CLI::App* app, StabilityOptions* o);
void AddReport(CLI::App* app, ReportCommandOptions* o);
void AddExport(CLI::App* app, ExportOptions* o);
int RunExport(const ExportOptions& o);
int RunEvaluate(const EvaluateOptions& o);
int RunSweep(const SweepOptions& o);
int RunStability(const StabilityOptions& o);
int RunReport(const ReportCommandOptions& o);
/// Records the command line for reports ("how the run was made").
void SetInvocation(int argc, char** argv);
/// `--reproducible`: the output files carry no wall-clock values (run and stage times, the
/// date), so that the same input, config and seed give byte-identical files.
bool& Reproducible();
/// When Reproducible(): sets every wall-clock value of the result to 0.
void StripWallClock(CalibrationResult* r);
void StripWallClock(SweepResult* s);
void StripWallClock(StabilityResult* s);
/// Writes the HTML report of a calibration (calibrate --report, limo report).
void WriteRunReport(const ReportOptions& o,
                    const std::string& command,
                    const std::string& source,
                    const Scan& scan,
                    const EncoderSamples& encoder,
                    const CalibrationResult& result,
                    const Rig* truth);
/// The same for a calibration of several recordings: the first one's clouds and plane error
/// (the regions are of its scene), and every recording's clouds.
void WriteRunReport(const ReportOptions& o,
                    const std::string& command,
                    const std::string& source,
                    const std::vector<Recording>& recordings,
                    const CalibrationResult& result,
                    const Rig* truth);

}  // namespace limo::cli
