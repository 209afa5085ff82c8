// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The paper's experiments on one recording: the voxel size x planarity threshold sweep
/// (Figs. 4 and 5) and the batch stability analysis (Figs. 6 and 7).

#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/core/types.hpp"
#include "limo/eval/evaluate.hpp"
#include "limo/pipeline/calibrate.hpp"

namespace limo {

/// @brief Receives (done, total) after each calibration of a long experiment.
using ExperimentProgress = std::function<void(std::size_t done, std::size_t total)>;

/// @brief The grid of the sweep (YAML section `sweep`).
struct SweepConfig {
  std::vector<double> voxel_sizes_m = {0.5, 1.0, 1.5, 2.0, 2.5, 3.0};  ///< [m]
  std::vector<double> planarities = {0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9};
};

/// @brief One cell of the sweep: MakePaperConfig(voxel, planarity) calibrated and evaluated.
struct SweepCell {
  double voxel_size_m = 0.0;
  double min_planarity = 0.0;
  bool ok = false;
  std::string error;  ///< why the calibration failed (e.g. no primitives), when !ok
  Rig rig;
  double mse_m2 = 0.0;                   ///< plane-fitting error (point-weighted, EvaluateRigs)
  double runtime_s = 0.0;                ///< wall time of Calibrate()
  std::size_t planes = 0, selected = 0;  ///< of the final pass
  std::optional<TruthError> truth_error;
};

struct SweepResult {
  std::vector<double> voxel_sizes_m;
  std::vector<double> planarities;
  std::vector<SweepCell> cells;  ///< voxel-major: cells[v * planarities.size() + p]
  const SweepCell& at(std::size_t v, std::size_t p) const {
    return cells[v * planarities.size() + p];
  }
};

/// @brief Calibrates every grid cell with MakePaperConfig(voxel, planarity, base) and evaluates
/// it on `selection`. A cell whose calibration throws is kept with ok = false and the message.
SweepResult RunSweep(const Scan& scan,
                     const EncoderSamples& encoder,
                     const Rig& initial,
                     const CalibrationConfig& base,
                     const SweepConfig& sweep,
                     const RegionSelection& selection,
                     const Rig* truth,
                     const EvaluationConfig& evaluation,
                     const ExperimentProgress& progress = {});

/// @brief One batch of one method.
struct BatchResult {
  std::string method;
  int batch = 0;
  std::size_t points = 0;
  bool ok = false;
  std::string error;
  Rig rig;
  std::vector<double> iteration_costs;   ///< every pass's solver costs, concatenated
  std::vector<std::size_t> pass_starts;  ///< index in iteration_costs where each pass begins
  double runtime_s = 0.0;
  std::optional<TruthError> truth_error;
};

/// @brief Spread of one method's estimates over the batches that calibrated.
struct MethodSpread {
  std::string method;
  std::size_t batches = 0;  ///< that calibrated
  double roll_std_deg = 0.0, pitch_std_deg = 0.0;
  double x_std_mm = 0.0, y_std_mm = 0.0;
  double roll_range_deg = 0.0, pitch_range_deg = 0.0;  ///< max - min
  double x_range_mm = 0.0, y_range_mm = 0.0;
  double mean_runtime_s = 0.0;
};

struct StabilityResult {
  int batches = 0;
  std::vector<BatchResult> results;  ///< method-major, batch order
  std::vector<MethodSpread> spread;  ///< one per method, in the order given
};

/// @brief Splits the scan into `batches` consecutive parts of equal point count (the paper:
/// 500k points into five of 100k) and calibrates each alone with every method.
StabilityResult RunStability(const Scan& scan,
                             const EncoderSamples& encoder,
                             const Rig& initial,
                             const std::vector<std::pair<std::string, CalibrationConfig>>& methods,
                             int batches,
                             const Rig* truth,
                             const ExperimentProgress& progress = {});

/// @brief JSON files of the two experiments (read back by `limo report`). Throw limo::Error.
void WriteSweepJson(const std::string& path, const SweepResult& sweep);
SweepResult ReadSweepJson(const std::string& path);
void WriteSweepCsv(const std::string& path, const SweepResult& sweep);
void WriteStabilityJson(const std::string& path, const StabilityResult& stability);
StabilityResult ReadStabilityJson(const std::string& path);
void WriteStabilityCsv(const std::string& path, const StabilityResult& stability);

}  // namespace limo
