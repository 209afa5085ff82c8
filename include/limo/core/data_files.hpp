// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The data files the library ships (the Mid-360 beam table of the simulator), found at
/// run time, so a built or installed program works from any directory and no source path is
/// compiled in.

#include <string>
#include <vector>

namespace limo {

/// @brief Directories searched for a data file, in order: `$LIMO_DATA_DIR` when set, then
/// `<d>/share/limo_calib/data` for every ancestor `<d>` of each directory given to
/// AddDataSearchRoot (in the order given), then of the running program's directory (the build
/// tree links `<build>/share/limo_calib/data` to the source's `data/`; `cmake --install` puts the
/// data in `<prefix>/share/limo_calib/data`).
std::vector<std::string> DataDirectories();

/// @brief Also searches the ancestors of `directory` (before the program's own): for a library
/// loaded by a program installed elsewhere, e.g. the Python module, whose program is python3.
/// Thread-safe; a directory given twice is searched once.
void AddDataSearchRoot(const std::string& directory);

/// @brief The path of `relative` (e.g. "livox/mid360_first10000.csv") in the first data
/// directory that has it. Throws limo::Error(kIo) listing every directory searched.
std::string FindDataFile(const std::string& relative);

}  // namespace limo
