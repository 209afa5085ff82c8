// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The common path in one include (link limo::limo): read a scan, its encoder stream and
/// the rig guess from files, calibrate, write the result.
///
/// @code
///   #include <limo/limo.hpp>
///   const limo::CalibrationResult r = limo::Calibrate(limo::ReadPointCloud("scan.pcd"),
///       limo::ReadEncoderCsv("encoder.csv"), limo::ReadRig("rig.yaml"),
///       limo::CalibrationConfig{});
/// @endcode
///
/// The layers beyond the common path have their own headers and targets: the simulator
/// (limo/sim/simulate.hpp, limo::sim), the evaluation (limo/eval/, limo::eval), ROS1 bags
/// (limo/bag/bag.hpp, limo::bag) and the HTML report (limo/report/report.hpp, limo::report).

#include "limo/core/config.hpp"
#include "limo/core/error.hpp"
#include "limo/core/parameters.hpp"
#include "limo/core/result.hpp"
#include "limo/core/types.hpp"
#include "limo/core/units.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/encoder_csv.hpp"
#include "limo/io/export.hpp"
#include "limo/io/point_cloud.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/calibrate.hpp"
