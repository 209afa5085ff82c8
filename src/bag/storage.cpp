// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The storage formats behind one interface: detection from the first bytes of a file (or the
// directory of a rosbag2 bag), and the readers and writers of each format.
#include "limo/bag/storage.hpp"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>

#include "bag/storage_internal.hpp"
#include "limo/bag/mcap.hpp"
#include "limo/bag/rosbag2.hpp"
#include "limo/core/enum_names.hpp"
#include "limo/core/error.hpp"

namespace limo::bag {
namespace {

namespace fs = std::filesystem;

constexpr std::pair<const char*, StorageFormat> kStorageFormatNames[] = {
    {"ros1", StorageFormat::kRos1},
    {"mcap", StorageFormat::kMcap},
    {"sqlite3", StorageFormat::kSqlite3},
};
constexpr std::pair<const char*, MessageEncoding> kMessageEncodingNames[] = {
    {"ros1", MessageEncoding::kRos1},
    {"cdr", MessageEncoding::kCdr},
};

constexpr char kRos1Magic[] = "#ROSBAG V2.0\n";
constexpr char kRos1OldMagic[] = "#ROSRECORD V1.";

/// The first bytes of a regular file (fewer if it is shorter).
std::string Head(const std::string& path, std::size_t n) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCode::kIo, "bag " + path + ": cannot open");
  std::string head(n, '\0');
  in.read(head.data(), static_cast<std::streamsize>(n));
  head.resize(static_cast<std::size_t>(in.gcount()));
  return head;
}

bool StartsWith(const std::string& s, const char* prefix) {
  return s.compare(0, std::strlen(prefix), prefix) == 0;
}

/// A file given as `dir/metadata.yaml` means its bag directory.
std::string BagPath(const std::string& path) {
  const fs::path p(path);
  if (p.filename() == "metadata.yaml") {
    std::error_code ec;
    if (fs::is_regular_file(p, ec)) return p.parent_path().empty() ? "." : p.parent_path().string();
  }
  return path;
}

}  // namespace

const char* ToString(StorageFormat v) { return limo::detail::NameOf(kStorageFormatNames, v); }
const char* ToString(MessageEncoding v) { return limo::detail::NameOf(kMessageEncodingNames, v); }

bool StorageFormatFromString(const std::string& s, StorageFormat* v) {
  return limo::detail::ValueOf(kStorageFormatNames, s, v);
}

BagOutput ChooseBagOutput(const std::string& path,
                          const std::optional<StorageFormat>& requested,
                          StorageFormat fallback) {
  const std::string ext = fs::path(path).extension().string();
  StorageFormat format = fallback;
  if (requested) {
    format = *requested;
  } else if (ext == ".bag") {
    format = StorageFormat::kRos1;
  } else if (ext == ".mcap") {
    format = StorageFormat::kMcap;
  } else if (ext == ".db3") {
    format = StorageFormat::kSqlite3;
  }
  BagOutput out;
  out.format = format;
  out.rosbag2_directory = (format == StorageFormat::kMcap && ext != ".mcap") ||
                          (format == StorageFormat::kSqlite3 && ext != ".db3");
  return out;
}

double NsToSeconds(std::int64_t ns) {
  // As ROS 1's Time::toSec: whole seconds plus 1e-9 * nanoseconds (floor division, so that a
  // negative time keeps 0 <= nsec < 1e9 as ROS 1's normalisation does).
  std::int64_t sec = ns / 1000000000;
  std::int64_t nsec = ns % 1000000000;
  if (nsec < 0) {
    nsec += 1000000000;
    sec -= 1;
  }
  return static_cast<double>(sec) + 1e-9 * static_cast<double>(nsec);
}

std::int64_t SecondsToNs(double s) {
  if (std::isnan(s)) return 0;
  if (s >= 9.2e9) return std::numeric_limits<std::int64_t>::max();
  if (s <= -9.2e9) return std::numeric_limits<std::int64_t>::min();
  // As ROS 1's Time::fromSec: floor for the seconds, the fraction rounded to nanoseconds.
  const double whole = std::floor(s);
  auto nsec = static_cast<std::int64_t>(std::llround((s - whole) * 1e9));
  return static_cast<std::int64_t>(whole) * 1000000000 + nsec;
}

StorageFormat DetectStorageFormat(const std::string& given) {
  const std::string path = BagPath(given);
  std::error_code ec;
  if (!fs::exists(path, ec)) throw Error(ErrorCode::kIo, "bag " + path + ": no such file");
  if (fs::is_directory(path, ec)) return detail::Rosbag2DirectoryFormat(path);
  if (!fs::is_regular_file(path, ec))
    throw Error(ErrorCode::kIo, "bag " + path + ": not a regular file or directory");
  const std::string head = Head(path, 16);
  const auto* bytes = reinterpret_cast<const std::uint8_t*>(head.data());
  if (StartsWith(head, kRos1Magic)) return StorageFormat::kRos1;
  if (HasMcapMagic(bytes, head.size())) return StorageFormat::kMcap;
  if (HasSqlite3Magic(bytes, head.size())) return StorageFormat::kSqlite3;
  if (head.empty()) throw Error(ErrorCode::kParse, "bag " + path + ": the file is empty");
  if (StartsWith(head, kRos1OldMagic)) {
    throw Error(ErrorCode::kParse,
                "bag " + path +
                    ": a ROS 1 bag of format 1.x; limo reads format 2.0 (convert it with "
                    "`rosbag fix` or `rosbag reindex` on a ROS 1 machine)");
  }
  throw Error(ErrorCode::kParse,
              "bag " + path +
                  ": not a bag limo can read: neither a ROS 1 bag (#ROSBAG V2.0), an MCAP file, a "
                  "rosbag2 sqlite3 file nor a rosbag2 directory");
}

std::unique_ptr<MessageSource> OpenMessageSource(const std::string& given) {
  const std::string path = BagPath(given);
  std::error_code ec;
  if (fs::is_directory(path, ec)) return OpenRosbag2Directory(path);
  switch (DetectStorageFormat(path)) {
    case StorageFormat::kRos1:
      return detail::OpenRos1(path);
    case StorageFormat::kMcap:
      return OpenMcap(path);
    case StorageFormat::kSqlite3:
      return OpenSqlite3(path);
  }
  throw Error(ErrorCode::kParse, "bag " + path + ": unknown format");
}

std::unique_ptr<MessageSink> OpenMessageSink(const std::string& path,
                                             StorageFormat format,
                                             const SinkOptions& options) {
  std::error_code ec;
  if (fs::exists(path, ec) || fs::is_symlink(path, ec))
    throw Error(ErrorCode::kIo, "bag " + path + ": exists already; limo does not overwrite a bag");
  switch (format) {
    case StorageFormat::kRos1:
      return detail::CreateRos1(path, options);
    case StorageFormat::kMcap:
      return options.rosbag2_directory ? CreateRosbag2Directory(path, format, options)
                                       : CreateMcap(path, options);
    case StorageFormat::kSqlite3:
      return options.rosbag2_directory ? CreateRosbag2Directory(path, format, options)
                                       : CreateSqlite3(path, options);
  }
  throw Error(ErrorCode::kInvalidConfig, "unknown bag format");
}

#ifndef LIMO_HAVE_ROSBAG
namespace detail {
std::unique_ptr<MessageSource> OpenRos1(const std::string& path) {
  throw Error(ErrorCode::kParse,
              "bag " + path +
                  ": a ROS 1 bag, but this limo was built without ROS 1 bag support "
                  "(apt-get install librosbag-storage-dev and rebuild)");
}
std::unique_ptr<MessageSink> CreateRos1(const std::string& path, const SinkOptions&) {
  throw Error(ErrorCode::kInvalidConfig,
              "cannot write the ROS 1 bag " + path +
                  ": this limo was built without ROS 1 bag support (apt-get install "
                  "librosbag-storage-dev and rebuild)");
}
}  // namespace detail
#endif

}  // namespace limo::bag
