// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Whole-file reads and atomic writes (a temporary file next to the target, then a rename), shared
// by every writer of the project.

#include "limo/io/files.hpp"

#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <memory>
#include <new>
#include <random>

#include "io/internal.hpp"
#include "limo/core/error.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace limo {
namespace {

std::string ErrnoText() { return std::strerror(errno); }

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};

std::string MakeTempPath(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  static const unsigned salt = std::random_device{}();
  return path + ".tmp-" + std::to_string(salt) + "-" + std::to_string(counter++);
}

}  // namespace

namespace detail {

void AdviseHugePages(const void* data, std::size_t bytes) {
#if defined(__linux__) && defined(MADV_HUGEPAGE)
  constexpr std::uintptr_t kHuge = std::uintptr_t{2} << 20;
  if (data == nullptr || bytes < 2 * kHuge) return;
  const auto start = reinterpret_cast<std::uintptr_t>(data);
  const std::uintptr_t begin = (start + kHuge - 1) & ~(kHuge - 1);
  const std::uintptr_t end = (start + bytes) & ~(kHuge - 1);
  if (end > begin) madvise(reinterpret_cast<void*>(begin), end - begin, MADV_HUGEPAGE);
#else
  (void)data;
  (void)bytes;
#endif
}

std::string TempPathFor(const std::string& path) { return MakeTempPath(path); }

}  // namespace detail

std::string ReadWholeFile(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::file_status st = fs::status(path, ec);
  if (ec || !fs::exists(st)) {
    throw Error(ErrorCode::kIo,
                path + ": cannot open: " + (ec ? ec.message() : std::string("no such file")));
  }
  if (!fs::is_regular_file(st)) throw Error(ErrorCode::kIo, path + ": not a regular file");
  std::unique_ptr<std::FILE, FileCloser> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw Error(ErrorCode::kIo, path + ": cannot open: " + ErrnoText());
  const std::uintmax_t size = fs::file_size(path, ec);
  if (ec) throw Error(ErrorCode::kIo, path + ": cannot stat: " + ec.message());
  std::string bytes;
  try {
    bytes.reserve(static_cast<std::size_t>(size));
    detail::AdviseHugePages(bytes.data(), static_cast<std::size_t>(size));
    bytes.resize(static_cast<std::size_t>(size));
  } catch (const std::bad_alloc&) {
    throw Error(ErrorCode::kIo,
                path + ": file too large to load (" + std::to_string(size) + " bytes)");
  }
  if (std::fread(bytes.data(), 1, bytes.size(), f.get()) != bytes.size()) {
    throw Error(ErrorCode::kIo, path + ": read error: " + ErrnoText());
  }
  return bytes;
}

void WriteFileAtomic(const std::string& path, const std::string& bytes) {
  const std::string tmp = MakeTempPath(path);
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw Error(ErrorCode::kIo, path + ": cannot write (" + tmp + "): " + ErrnoText());
  bool ok = std::fwrite(bytes.data(), 1, bytes.size(), f) == bytes.size();
  ok = std::fflush(f) == 0 && ok;
  ok = std::fclose(f) == 0 && ok;
  if (!ok) {
    const std::string why = ErrnoText();
    std::remove(tmp.c_str());
    throw Error(ErrorCode::kIo, path + ": write error: " + why);
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const std::string why = ErrnoText();
    std::remove(tmp.c_str());
    throw Error(ErrorCode::kIo, path + ": cannot replace the file: " + why);
  }
}

}  // namespace limo
