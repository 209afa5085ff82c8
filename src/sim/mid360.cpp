// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Livox Mid-360 scan pattern: the vendor beam table (data/livox/README.md) and its extension to
// arbitrary lengths.

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "limo/core/error.hpp"
#include "limo/core/units.hpp"
#include "sim/internal.hpp"

namespace limo::detail {
namespace {

constexpr int kBeamColumns = 3;

/// @brief Parses one floating field; false if it is not a complete finite number.
bool ParseDouble(const std::string& field, double* value) {
  const char* begin = field.c_str();
  char* end = nullptr;
  errno = 0;
  *value = std::strtod(begin, &end);
  if (end == begin || errno == ERANGE || !std::isfinite(*value)) return false;
  while (*end == ' ' || *end == '\t') ++end;
  return *end == '\0';
}

/// @brief Splits a CSV line into exactly kBeamColumns numbers; false if it does not parse.
bool ParseRow(const std::string& line, double (&values)[kBeamColumns]) {
  std::stringstream ss(line);
  std::string field;
  int n = 0;
  while (std::getline(ss, field, ',')) {
    if (n >= kBeamColumns || !ParseDouble(field, &values[n])) return false;
    ++n;
  }
  return n == kBeamColumns;
}

[[noreturn]] void ThrowParse(const std::string& path, std::size_t line, const std::string& what) {
  throw Error(ErrorCode::kParse,
              "beam table '" + path + "', line " + std::to_string(line) + ": " + what);
}

/// @brief Checks one parsed row against the documented layout and appends it.
void AppendRow(const std::string& path,
               std::size_t line_no,
               const double (&v)[kBeamColumns],
               std::vector<BeamRow>* rows) {
  const auto expected = static_cast<double>(rows->size() + 1);
  if (v[0] != expected)
    ThrowParse(path,
               line_no,
               "firing index must be consecutive from 1 (expected " +
                   std::to_string(rows->size() + 1) + ")");
  if (v[2] < 0.0 || v[2] > 180.0) ThrowParse(path, line_no, "zenith must be in [0, 180] deg");
  rows->push_back({static_cast<std::int64_t>(v[0]), v[1], v[2]});
}

}  // namespace

std::vector<BeamRow> ReadBeamTable(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw Error(ErrorCode::kIo, "cannot open beam table '" + path + "'");
  std::vector<BeamRow> rows;
  std::string line;
  std::size_t line_no = 0;
  while (std::getline(in, line)) {
    ++line_no;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (line.empty()) continue;
    double v[kBeamColumns];
    if (!ParseRow(line, v)) {
      if (line_no == 1) continue;  // the header `Time/s,Azimuth/deg,Zenith/deg`
      ThrowParse(path, line_no, "expected 3 numbers 'index,azimuth_deg,zenith_deg'");
    }
    AppendRow(path, line_no, v, &rows);
  }
  if (in.bad()) throw Error(ErrorCode::kIo, "error reading beam table '" + path + "'");
  if (rows.empty()) throw Error(ErrorCode::kParse, "beam table '" + path + "' has no rows");
  return rows;
}

FiringPattern::FiringPattern(const std::vector<BeamRow>& rows,
                             double rate_hz,
                             double replay_step_deg)
    : rate_hz_(rate_hz), replay_step_rad_(replay_step_deg * kDegToRad) {
  cos_az_.reserve(rows.size());
  sin_az_.reserve(rows.size());
  sin_zen_.reserve(rows.size());
  cos_zen_.reserve(rows.size());
  for (const BeamRow& r : rows) {
    cos_az_.push_back(std::cos(r.azimuth_deg * kDegToRad));
    sin_az_.push_back(std::sin(r.azimuth_deg * kDegToRad));
    sin_zen_.push_back(std::sin(r.zenith_deg * kDegToRad));
    cos_zen_.push_back(std::cos(r.zenith_deg * kDegToRad));
  }
}

// Only the first 10,000 rows (0.05 s) of the vendor's 800,000-row table are available. The real
// Mid-360 pattern is non-repetitive: it drifts in azimuth from frame to frame, so the beams fill
// the field of view over time instead of retracing the same lines. We mimic this by replaying
// the table and turning replay k about the LiDAR z axis by k * replay_step (the golden angle by
// default, which never brings a replay back onto an earlier one). Elevation coverage is that of
// the table: one full top-to-bottom sweep of the Mid-360's zenith range per replay.
Eigen::Vector3d FiringPattern::Direction(std::uint64_t i) const {
  const std::size_t n = cos_az_.size();
  const std::size_t row = static_cast<std::size_t>(i % n);
  const double replay = static_cast<double>(i / n);
  const double turn = std::fmod(replay * replay_step_rad_, kTwoPi);
  const double ct = std::cos(turn), st = std::sin(turn);
  const double ca = ct * cos_az_[row] - st * sin_az_[row];  // cos(az + turn)
  const double sa = st * cos_az_[row] + ct * sin_az_[row];  // sin(az + turn)
  return {sin_zen_[row] * ca, sin_zen_[row] * sa, cos_zen_[row]};
}

}  // namespace limo::detail
