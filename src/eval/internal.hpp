// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Private entry points of evaluate.cpp (not installed): the region YAML parser on text,
/// for the fuzzers and the tests.

#include <string>
#include <vector>

#include "limo/eval/evaluate.hpp"

namespace limo::detail {

/// @brief ReadRegions on the text of a file: the same checks and messages, prefixed with
/// `source_name` instead of a path. Throws limo::Error (kParse, kInvalidInput).
std::vector<PlaneRegion> ParseRegions(const std::string& text, const std::string& source_name);

}  // namespace limo::detail
