// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Sub-commands of the `limo` tool. Only the CLI prints; the library returns values and errors.

#include <CLI/CLI.hpp>
#include <cstdint>
#include <string>

#include "limo/calibrate.hpp"
#include "limo/error.hpp"
#include "limo/io.hpp"
#include "limo/simulate.hpp"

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

struct CalibrateOptions {
  std::string points, encoder, rig, output, config, truth, method = "limo";
  std::string time_field, time_unit = "auto", time_offset, deskewed;
  int threads = -1;
  std::int64_t seed = -1;
  bool verbose = false, quiet = false;
};
struct SimulateOptions {
  std::string out = "sim", scene = "room", real_scan, format = "pcd-binary";
  SimulationConfig config;
  double speed_rpm = 0.0;  // 0: keep config.motor_speed_rad_s
  std::string units = "rad";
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

void AddCalibrate(CLI::App* app, CalibrateOptions* o);
void AddSimulate(CLI::App* app, SimulateOptions* o);
void AddDemo(CLI::App* app, DemoOptions* o);
void AddConfig(CLI::App* app, ConfigOptions* o);
int RunCalibrate(const CalibrateOptions& o);
int RunSimulate(const SimulateOptions& o);
int RunDemo(const DemoOptions& o);
int RunConfig(const ConfigOptions& o);

}  // namespace limo::cli
