// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Point cloud files: PCD and PLY scans, read whole or written whole or chunk by chunk.
///
/// Every reader validates what it reads and throws limo::Error (kIo, kParse or kInvalidInput)
/// with a message naming the file and, where it applies, the line, field or byte offset.

#include <cstdio>
#include <string>

#include "limo/core/types.hpp"

namespace limo {

/// @brief Options of ReadPointCloud.
struct PointReadOptions {
  /// Name of the per-point time field; empty: the first of `t`, `time`, `timestamp`,
  /// `offset_time` found in the file.
  std::string time_field;
  TimeUnit time_unit = TimeUnit::kAuto;
  bool drop_zero_points = true;  ///< drop exact (0,0,0) points (no-return placeholders)
  bool require_time = true;      ///< throw if no time field is found
  /// Points with NaN/Inf coordinates or time are dropped and counted; more than this fraction of
  /// the file is an error (kInvalidInput).
  double max_nonfinite_fraction = 0.5;
};

/// @brief Statistics of one read, for the verbose report.
struct PointReadInfo {
  std::string format;      ///< e.g. "pcd binary_compressed", "ply binary_little_endian"
  std::string time_field;  ///< the field used ("" if none)
  std::string time_unit;   ///< the unit applied ("s", "ns", ...)
  std::size_t points_in_file = 0;
  std::size_t dropped_zero = 0;       ///< no-return (0,0,0) points dropped
  std::size_t dropped_nonfinite = 0;  ///< points with NaN/Inf coordinates or time dropped
};

/// @brief Reads a PCD (ascii, binary, binary_compressed) or PLY (ascii, binary_little_endian)
/// file, chosen by its magic line. Fields x y z [m] are required; `intensity` is optional.
Scan ReadPointCloud(const std::string& path,
                    const PointReadOptions& options = {},
                    PointReadInfo* info = nullptr);

/// @brief Output encodings of WritePointCloud.
enum class CloudFormat {
  kPcdAscii,
  kPcdBinary,
  kPcdBinaryCompressed,
  kPlyAscii,
  kPlyBinary,  ///< binary_little_endian
};

/// @brief Parses "pcd-ascii", "pcd-binary", "pcd-binary-compressed", "ply-ascii", "ply-binary".
CloudFormat CloudFormatFromString(const std::string& s);
const char* ToString(CloudFormat f);

/// @brief Writes x y z (float32), intensity (float32, if present) and the time field `t`
/// as float64 absolute seconds.
void WritePointCloud(const std::string& path, const Scan& scan, CloudFormat format);

/// @brief Writes a point cloud chunk by chunk, for clouds that need not fit in memory (a whole
/// bag's points). Fields x y z intensity (float32) and t (float64 absolute seconds). The points
/// go to a temporary file; Close() writes the header and the file appears under `path` only
/// then (a destroyed writer that was not closed leaves nothing behind). PCD binary_compressed
/// needs every point at once and is collected in memory.
class PointCloudWriter {
 public:
  PointCloudWriter(const std::string& path, CloudFormat format);  ///< throws kIo
  ~PointCloudWriter();
  PointCloudWriter(const PointCloudWriter&) = delete;
  PointCloudWriter& operator=(const PointCloudWriter&) = delete;
  /// Appends the points of `chunk` (times required; intensity optional: 0 when absent).
  void Append(const Scan& chunk);
  void Close();  ///< throws kIo
  std::size_t points() const { return points_; }

 private:
  std::string path_, body_path_;
  CloudFormat format_;
  std::FILE* body_ = nullptr;
  Scan pending_;  ///< binary_compressed only
  std::size_t points_ = 0;
  bool closed_ = false;
};

}  // namespace limo
