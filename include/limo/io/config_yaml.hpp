// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The config YAML: every CalibrationConfig parameter, section = struct, key = field.

#include <string>

#include "limo/core/config.hpp"

namespace limo {

/// @brief Loads a config YAML mirroring CalibrationConfig one to one, over `base`. Unknown keys
/// are errors (typos must not pass silently). Throws limo::Error(kIo / kParse / kInvalidConfig).
CalibrationConfig LoadConfig(const std::string& path, CalibrationConfig base = {});
CalibrationConfig ParseConfig(const std::string& yaml_text,
                              CalibrationConfig base = {},
                              const std::string& source_name = "<string>");

/// @brief Serialises a config to YAML (the format LoadConfig reads).
std::string DumpConfig(const CalibrationConfig& config);

}  // namespace limo
