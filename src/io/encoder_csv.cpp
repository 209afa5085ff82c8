// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Encoder CSV: a header row naming `time` and `angle` (any order, extra columns ignored), then
// one sample per line.

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>

#include "io/internal.hpp"

namespace limo {
namespace {

using detail::ThrowParse;

std::string At(std::size_t line) { return "line " + std::to_string(line) + ": "; }

template <typename T>
char* PutNumber(char* p, char* end, T v) {
  return std::to_chars(p, end, v).ptr;
}

std::string Num(double v) {
  char buf[32];
  return std::string(buf, PutNumber(buf, buf + sizeof(buf), v));
}

std::vector<std::string_view> SplitCells(std::string_view text) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    const std::size_t end = comma == std::string_view::npos ? text.size() : comma;
    cells.push_back(detail::Trim(text.substr(start, end - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return cells;
}

std::string Lower(std::string_view s) {
  std::string out(s);
  for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return out;
}

struct CsvColumns {
  std::size_t time = 0;
  std::size_t angle = 0;
  std::size_t needed = 0;  ///< cells a data row must have at least
};

CsvColumns ParseHeaderRow(const std::string& path,
                          std::size_t line,
                          std::string_view text,
                          const std::vector<std::string_view>& cells) {
  int time = -1, angle = -1;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    const std::string name = Lower(cells[i]);
    int* slot = name == "time" ? &time : name == "angle" ? &angle : nullptr;
    if (!slot) continue;
    if (*slot >= 0) ThrowParse(path, At(line) + "header names column '" + name + "' twice");
    *slot = static_cast<int>(i);
  }
  if (time < 0 || angle < 0) {
    ThrowParse(path,
               At(line) + "the header row must name the columns 'time' and 'angle' (e.g. " +
                   "'time,angle'), found '" + detail::Printable(text) + "'");
  }
  CsvColumns c;
  c.time = static_cast<std::size_t>(time);
  c.angle = static_cast<std::size_t>(angle);
  c.needed = std::max(c.time, c.angle) + 1;
  return c;
}

double ParseCell(const std::string& path,
                 std::size_t line,
                 const char* column,
                 std::string_view cell) {
  double v = 0.0;
  if (!detail::ParseDouble(cell, &v)) {
    ThrowParse(path,
               At(line) + "column '" + column + "': cannot parse '" + detail::Printable(cell) +
                   "' as a number");
  }
  if (!std::isfinite(v)) {
    throw Error(ErrorCode::kInvalidInput,
                path + ": " + At(line) + "column '" + column + "' is not finite");
  }
  return v;
}

/// Parses one data row and appends it, checking that time increases.
void ParseDataRow(const std::string& path,
                  std::size_t line,
                  const std::vector<std::string_view>& cells,
                  const CsvColumns& cols,
                  std::size_t* last_line,
                  EncoderSamples* out) {
  if (cells.size() < cols.needed) {
    ThrowParse(path,
               At(line) + "expected at least " + std::to_string(cols.needed) +
                   " comma-separated values, found " + std::to_string(cells.size()));
  }
  const double t = ParseCell(path, line, "time", cells[cols.time]);
  const double a = ParseCell(path, line, "angle", cells[cols.angle]);
  if (!out->times.empty() && !(t > out->times.back())) {
    throw Error(ErrorCode::kInvalidInput,
                path + ": " + At(line) + "time " + Num(t) +
                    " is not greater than the previous time " + Num(out->times.back()) + " (line " +
                    std::to_string(*last_line) + "); times must be strictly increasing");
  }
  out->times.push_back(t);
  out->angles.push_back(a);
  *last_line = line;
}

}  // namespace

namespace detail {

EncoderSamples ParseEncoderCsv(const std::string& path, std::string_view view) {
  EncoderSamples out;
  const auto rows = static_cast<std::size_t>(std::count(view.begin(), view.end(), '\n'));
  out.times.reserve(rows);
  out.angles.reserve(rows);
  bool have_header = false;
  CsvColumns cols;
  std::size_t line = 0, last_line = 0, pos = 0;
  while (pos < view.size()) {
    std::size_t eol = view.find('\n', pos);
    if (eol == std::string_view::npos) eol = view.size();
    ++line;
    const std::string_view text = detail::Trim(view.substr(pos, eol - pos));
    pos = eol + 1;
    if (text.empty() || text[0] == '#') continue;
    const std::vector<std::string_view> cells = SplitCells(text);
    if (!have_header) {
      cols = ParseHeaderRow(path, line, text, cells);
      have_header = true;
    } else {
      ParseDataRow(path, line, cells, cols, &last_line, &out);
    }
  }
  if (!have_header) ThrowParse(path, "no header row 'time,angle' (empty file?)");
  if (out.size() < 2) {
    throw Error(
        ErrorCode::kInvalidInput,
        path + ": " + std::to_string(out.size()) + " encoder sample(s); at least 2 are needed");
  }
  return out;
}

}  // namespace detail

EncoderSamples ReadEncoderCsv(const std::string& path) {
  const std::string bytes = ReadWholeFile(path);
  return detail::ParseEncoderCsv(path, bytes);
}

void WriteEncoderCsv(const std::string& path, const EncoderSamples& samples) {
  if (samples.times.size() != samples.angles.size()) {
    throw Error(ErrorCode::kInvalidInput,
                path + ": " + std::to_string(samples.times.size()) + " times but " +
                    std::to_string(samples.angles.size()) + " angles");
  }
  std::string out = "time,angle\n";
  out.reserve(out.size() + samples.size() * 48);
  char buf[96];
  char* const end = buf + sizeof(buf);
  for (std::size_t i = 0; i < samples.size(); ++i) {
    char* p = PutNumber(buf, end, samples.times[i]);
    *p++ = ',';
    p = PutNumber(p, end, samples.angles[i]);
    *p++ = '\n';
    out.append(buf, static_cast<std::size_t>(p - buf));
  }
  WriteFileAtomic(path, out);
}

}  // namespace limo
