// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// PointCloudWriter: chunked PCD / PLY output with the header written last.
#include <cerrno>
#include <cstring>
#include <vector>

#include "io/internal.hpp"
#include "limo/core/error.hpp"
#include "limo/io/point_cloud.hpp"

namespace limo {
namespace {

std::string Errno() { return std::strerror(errno); }

}  // namespace

PointCloudWriter::PointCloudWriter(const std::string& path, CloudFormat format)
    : path_(path), format_(format) {
  if (format_ == CloudFormat::kPcdBinaryCompressed) return;
  body_path_ = detail::TempPathFor(path_);
  body_ = std::fopen(body_path_.c_str(), "wb");
  if (!body_)
    throw Error(ErrorCode::kIo, path_ + ": cannot write (" + body_path_ + "): " + Errno());
}

PointCloudWriter::~PointCloudWriter() {
  if (body_) std::fclose(body_);
  if (!body_path_.empty() && !closed_) std::remove(body_path_.c_str());
}

void PointCloudWriter::Append(const Scan& chunk) {
  if (closed_) throw Error(ErrorCode::kIo, path_ + ": append after close");
  if (chunk.times.size() != chunk.size())
    throw Error(ErrorCode::kInvalidInput, path_ + ": every point needs a time");
  Scan c;
  const Scan* s = &chunk;
  if (chunk.intensity.size() != chunk.size()) {
    c = chunk;
    c.intensity.assign(chunk.size(), 0.0f);
    s = &c;
  }
  points_ += s->size();
  if (format_ == CloudFormat::kPcdBinaryCompressed) {
    pending_.points.insert(pending_.points.end(), s->points.begin(), s->points.end());
    pending_.times.insert(pending_.times.end(), s->times.begin(), s->times.end());
    pending_.intensity.insert(pending_.intensity.end(), s->intensity.begin(), s->intensity.end());
    return;
  }
  std::string bytes;
  const bool ascii = format_ == CloudFormat::kPcdAscii || format_ == CloudFormat::kPlyAscii;
  if (ascii) {
    detail::AppendAsciiRows(*s, &bytes);
  } else {
    detail::AppendBinaryRecords(*s, &bytes);
  }
  if (std::fwrite(bytes.data(), 1, bytes.size(), body_) != bytes.size())
    throw Error(ErrorCode::kIo, path_ + ": write error: " + Errno());
}

void PointCloudWriter::Close() {
  if (closed_) return;
  if (format_ == CloudFormat::kPcdBinaryCompressed) {
    WritePointCloud(path_, pending_, format_);
    closed_ = true;
    return;
  }
  if (std::fclose(body_) != 0) {
    body_ = nullptr;
    throw Error(ErrorCode::kIo, path_ + ": write error: " + Errno());
  }
  body_ = nullptr;
  std::string header;
  switch (format_) {
    case CloudFormat::kPcdAscii:
      header = detail::PcdHeaderText(points_, true, true, "ascii");
      break;
    case CloudFormat::kPcdBinary:
      header = detail::PcdHeaderText(points_, true, true, "binary");
      break;
    case CloudFormat::kPlyAscii:
      header = detail::PlyHeaderText(points_, true, true, "ascii");
      break;
    default:
      header = detail::PlyHeaderText(points_, true, true, "binary_little_endian");
      break;
  }
  // header + body into a second temporary file, renamed over the target at the end
  const std::string out_path = detail::TempPathFor(path_);
  std::FILE* out = std::fopen(out_path.c_str(), "wb");
  std::FILE* in = std::fopen(body_path_.c_str(), "rb");
  bool ok = out && in && std::fwrite(header.data(), 1, header.size(), out) == header.size();
  std::vector<char> block(1 << 20);
  while (ok) {
    const std::size_t got = std::fread(block.data(), 1, block.size(), in);
    if (got == 0) break;
    ok = std::fwrite(block.data(), 1, got, out) == got;
  }
  const std::string why = Errno();
  if (in) std::fclose(in);
  if (out) ok = std::fclose(out) == 0 && ok;
  std::remove(body_path_.c_str());
  body_path_.clear();
  if (!ok || std::rename(out_path.c_str(), path_.c_str()) != 0) {
    std::remove(out_path.c_str());
    throw Error(ErrorCode::kIo, path_ + ": write error: " + why);
  }
  closed_ = true;
}

}  // namespace limo
