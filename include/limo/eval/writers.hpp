// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The files of an evaluation (`limo evaluate --csv / --json`). Like every file the
/// project writes, they appear complete under their name or not at all (WriteFileAtomic). The
/// experiments' files are in experiments.hpp; both are written by the same JSON and CSV code.

#include <string>
#include <vector>

#include "limo/eval/evaluate.hpp"

namespace limo {

/// @brief CSV, header `rig,region,points,mse_m2,rms_m`: a row per rig and region in the order of
/// `evaluation` and its regions, then a row `<rig>,all,,<mean_mse_m2>,<its root>` per rig.
/// Numbers with 10 significant digits (empty when not finite); labels quoted when they hold a
/// comma or a quote. Throws limo::Error(kIo).
void WriteEvaluationCsv(const std::string& path, const std::vector<RigEvaluation>& evaluation);

/// @brief JSON, `{"rigs": [...]}` with one object a line per rig: label, roll_deg, pitch_deg,
/// x_m, y_m, mean_mse_m2, mean_region_mse_m2, truth_error (roll_deg, pitch_deg, x_mm, y_mm; only
/// when known) and regions (name, points, mse_m2). Numbers with 10 significant digits, null when
/// not finite; strings escaped. Throws limo::Error(kIo).
void WriteEvaluationJson(const std::string& path, const std::vector<RigEvaluation>& evaluation);

}  // namespace limo
