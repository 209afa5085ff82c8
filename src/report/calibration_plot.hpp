// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The report's "Trust" section: the calibration plot of the 1-sigma. Every (run,
/// parameter) of the benchmark matrix (docs/matrix.csv, embedded at build time as
/// src/report/benchmark_calibration.inc by scripts/calibration_table.py) as |error| against its
/// reported 1-sigma on log-log axes, with the lines |error| = 1, 2 and 3 sigma, this run's own
/// 1-sigma (and, with a truth, its own errors) on top, and the coverage numbers of the table.

#include <cstddef>
#include <string>
#include <vector>

#include "limo/report/report.hpp"

namespace limo::detail {

/// @brief One (run, parameter) of the benchmark matrix.
struct BenchmarkPoint {
  int parameter;  ///< 0 roll, 1 pitch, 2 x, 3 y
  double sigma;   ///< the reported 1-sigma [deg for roll/pitch, mm for x/y]
  double error;   ///< |calibrated - true|, same units
  int condition;  ///< index into BenchmarkConditions()
  int scene;      ///< index into BenchmarkScenes()
};

/// @brief The embedded table: every benchmark run that did not fail, every parameter with a
/// finite positive sigma and a verdict other than unconstrained.
std::vector<BenchmarkPoint> BenchmarkPoints();
/// @brief The matrix's condition names (BenchmarkPoint::condition indexes them).
std::vector<std::string> BenchmarkConditions();
/// @brief The matrix's scene names (BenchmarkPoint::scene indexes them).
std::vector<std::string> BenchmarkScenes();
/// @brief The runs of the matrix the table was made from (failed ones included).
std::size_t BenchmarkRuns();

/// @brief How well the 1-sigma covers the error over a set of points: |error| / sigma.
struct Coverage {
  std::size_t count = 0;    ///< points
  double p95 = 0.0;         ///< 95th percentile (interpolated, as bench/matrix.cpp); NaN: none
  double max = 0.0;         ///< largest; NaN: none
  std::size_t beyond2 = 0;  ///< points with |error| > 2 sigma
  std::size_t beyond3 = 0;  ///< points with |error| > 3 sigma
  std::size_t worst = 0;    ///< index (into the points given) of the largest
};

/// @brief The coverage of the points whose parameter is in [first_parameter, last_parameter].
Coverage CoverageOf(const std::vector<BenchmarkPoint>& points,
                    int first_parameter,
                    int last_parameter);

/// @brief The section "Trust: the 1-sigma against the benchmark" (id "trust", plots
/// "trust-rotation" and "trust-translation"); empty without a result.
std::string RenderTrust(const ReportInput& in);

}  // namespace limo::detail
