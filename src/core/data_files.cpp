// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/core/data_files.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <system_error>

#include "limo/core/error.hpp"

namespace limo {

namespace {

std::mutex& RootsMutex() {
  static std::mutex m;
  return m;
}

std::vector<std::string>& ExtraRoots() {
  static std::vector<std::string> roots;
  return roots;
}

// <d>/share/limo_calib/data for `start` and every ancestor <d> of it.
void AddAncestors(const std::filesystem::path& start, std::vector<std::string>* dirs) {
  for (std::filesystem::path d = start; !d.empty(); d = d.parent_path()) {
    dirs->push_back((d / "share" / "limo_calib" / "data").string());
    if (d == d.root_path()) break;
  }
}

}  // namespace

void AddDataSearchRoot(const std::string& directory) {
  const std::lock_guard<std::mutex> lock(RootsMutex());
  std::vector<std::string>& roots = ExtraRoots();
  if (std::find(roots.begin(), roots.end(), directory) == roots.end()) roots.push_back(directory);
}

std::vector<std::string> DataDirectories() {
  namespace fs = std::filesystem;
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("LIMO_DATA_DIR"); env != nullptr && *env != '\0')
    dirs.emplace_back(env);
  {
    const std::lock_guard<std::mutex> lock(RootsMutex());
    for (const std::string& root : ExtraRoots()) AddAncestors(fs::path(root), &dirs);
  }
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) AddAncestors(exe.parent_path(), &dirs);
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
