// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Whole-file reads and atomic writes: every file the project writes appears complete
/// under its name or not at all.

#include <string>

namespace limo {

/// @brief Reads a whole regular file with one read. Throws limo::Error(kIo) naming the file.
std::string ReadWholeFile(const std::string& path);

/// @brief Writes `bytes` to a temporary file next to `path`, then renames it over `path`, so a
/// crash never leaves a half-written file under the final name. Throws limo::Error(kIo).
void WriteFileAtomic(const std::string& path, const std::string& bytes);

}  // namespace limo
