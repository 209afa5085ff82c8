// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief A self-contained HTML report of a calibration: the result and its uncertainty (with the
/// calibration plot of the 1-sigma against the benchmark matrix), the
/// verdict, before/after views of the assembled cloud, the plane-fitting error, the cost per
/// iteration, the normal distribution before/after homogenization, residual histograms and,
/// when they were run, the sweep and stability experiments. No network is needed to view it:
/// plots are inline SVG (vector, with axes, units and legends); the cloud views are PNG images
/// (inline, base64) inside SVG axes.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "limo/core/result.hpp"
#include "limo/core/types.hpp"
#include "limo/eval/evaluate.hpp"
#include "limo/eval/experiments.hpp"

namespace limo {

/// @brief Base-frame points of one assembly, for the cloud views (a subsample is enough).
struct CloudSample {
  std::vector<Eigen::Vector3f> points;  ///< [m] in B
  std::vector<float> motor_angle;       ///< [rad] theta of each point (for colouring)
};

/// @brief One recording of a joint calibration: its cloud before and after (the report shows
/// them with CalibrationResult::recordings, what each recording contributes).
struct RecordingClouds {
  std::string name;
  CloudSample before, after;
};

/// @brief Everything a report shows. Pointers may be null: that part is left out.
struct ReportInput {
  std::string title = "limo-calib report";
  std::string command;                        ///< how the run was made (shown verbatim)
  std::string source;                         ///< the data: bag or point file
  std::string machine;                        ///< e.g. "AMD EPYC, 2 cores"
  std::string date;                           ///< ISO 8601
  const CalibrationResult* result = nullptr;  ///< the calibration (costs, passes, uncertainty,
                                              ///< diagnostics, warnings)
  Rig initial;                                ///< the initial guess
  Rig calibrated;                             ///< the result's rig
  std::optional<Rig> truth;                   ///< simulated data
  std::vector<PlaneRegion> regions;           ///< the evaluation regions
  std::vector<RigEvaluation> evaluation;      ///< per rig (initial first, calibrated last)
  CloudSample before;  ///< the same points assembled with the initial rig ...
  CloudSample after;   ///< ... and with the calibrated rig
  /// A joint calibration: every recording's clouds (the first is also `before` / `after`).
  std::vector<RecordingClouds> recordings;
  const SweepResult* sweep = nullptr;
  const StabilityResult* stability = nullptr;
};

/// @brief "<CPU model>, <N> threads" of this machine (from /proc/cpuinfo), for reports.
std::string DescribeMachine();

/// @brief The report as one HTML document.
std::string RenderReport(const ReportInput& input);

/// @brief Writes RenderReport(input) to `path` (atomically). Throws limo::Error(kIo).
void WriteReport(const std::string& path, const ReportInput& input);

}  // namespace limo
