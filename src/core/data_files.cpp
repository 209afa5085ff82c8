// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/core/data_files.hpp"

#include <cstdlib>
#include <filesystem>
#include <system_error>

#include "limo/core/error.hpp"

namespace limo {

std::vector<std::string> DataDirectories() {
  namespace fs = std::filesystem;
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("LIMO_DATA_DIR"); env != nullptr && *env != '\0')
    dirs.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    for (fs::path d = exe.parent_path(); !d.empty(); d = d.parent_path()) {
      dirs.push_back((d / "share" / "limo_calib" / "data").string());
      if (d == d.root_path()) break;
    }
  }
  return dirs;
}

std::string FindDataFile(const std::string& relative) {
  namespace fs = std::filesystem;
  std::string searched;
  for (const std::string& dir : DataDirectories()) {
    const fs::path candidate = fs::path(dir) / relative;
    std::error_code ec;
    if (fs::is_regular_file(candidate, ec)) return candidate.string();
    searched += "\n  " + dir;
  }
  throw Error(ErrorCode::kIo,
              "data file " + relative + " not found; looked in:" + searched +
                  "\n(set LIMO_DATA_DIR to the project's data/ directory)");
}

}  // namespace limo
