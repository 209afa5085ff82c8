// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Format-independent half of the point-cloud readers and writers: field selection, typed column
// decoding, time units, filtering, ascii row parsing, whole-file I/O and the public dispatchers.

#include <algorithm>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <initializer_list>
#include <limits>
#include <memory>
#include <new>
#include <random>
#include <type_traits>

#include "io/internal.hpp"

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace limo {
namespace detail {

std::size_t ScalarSize(Scalar s) {
  switch (s) {
    case Scalar::kI8:
    case Scalar::kU8:
      return 1;
    case Scalar::kI16:
    case Scalar::kU16:
      return 2;
    case Scalar::kI32:
    case Scalar::kU32:
    case Scalar::kF32:
      return 4;
    case Scalar::kI64:
    case Scalar::kU64:
    case Scalar::kF64:
      return 8;
    case Scalar::kInvalid:
      break;
  }
  return 0;
}

bool IsFloat(Scalar s) { return s == Scalar::kF32 || s == Scalar::kF64; }

Scalar PcdScalar(char type, std::size_t size) {
  const bool pow2 = size == 1 || size == 2 || size == 4 || size == 8;
  if (!pow2) return Scalar::kInvalid;
  static constexpr Scalar kU[] = {Scalar::kU8, Scalar::kU16, Scalar::kU32, Scalar::kU64};
  static constexpr Scalar kI[] = {Scalar::kI8, Scalar::kI16, Scalar::kI32, Scalar::kI64};
  const int idx = size == 1 ? 0 : size == 2 ? 1 : size == 4 ? 2 : 3;
  switch (type) {
    case 'F':
      return size == 4 ? Scalar::kF32 : size == 8 ? Scalar::kF64 : Scalar::kInvalid;
    case 'U':
      return kU[idx];
    case 'I':
      return kI[idx];
    default:
      return Scalar::kInvalid;
  }
}

namespace {

template <typename T>
T Load(const unsigned char* p) {
  T v;
  std::memcpy(&v, p, sizeof(T));
  return v;
}

/// Calls fn(T{}) with the C++ type of `s` (nothing for kInvalid).
template <typename Fn>
void DispatchScalar(Scalar s, Fn&& fn) {
  switch (s) {
    case Scalar::kI8:
      return fn(std::int8_t{});
    case Scalar::kU8:
      return fn(std::uint8_t{});
    case Scalar::kI16:
      return fn(std::int16_t{});
    case Scalar::kU16:
      return fn(std::uint16_t{});
    case Scalar::kI32:
      return fn(std::int32_t{});
    case Scalar::kU32:
      return fn(std::uint32_t{});
    case Scalar::kI64:
      return fn(std::int64_t{});
    case Scalar::kU64:
      return fn(std::uint64_t{});
    case Scalar::kF32:
      return fn(float{});
    case Scalar::kF64:
      return fn(double{});
    case Scalar::kInvalid:
      return;
  }
}

/// Sizes `v` to `n` elements, advising huge pages before the memory is first touched.
template <typename T>
void ResizeFresh(std::vector<T>* v, std::size_t n) {
  v->reserve(n);
  AdviseHugePages(v->data(), n * sizeof(T));
  v->resize(n);
}

/// out[i * out_stride] = column[i], converted to Out.
template <typename Out>
void DecodeColumn(const Column& c, std::size_t n, Out* out, std::size_t out_stride) {
  DispatchScalar(c.type, [&](auto tag) {
    using T = decltype(tag);
    const unsigned char* p = c.base;
    for (std::size_t i = 0; i < n; ++i, p += c.stride) {
      out[i * out_stride] = static_cast<Out>(Load<T>(p));
    }
  });
}

/// Integer ticks of 1/kDiv s to seconds, split into whole seconds and remainder so that uint64
/// nanoseconds since the epoch keep all the precision a double can hold.
template <std::uint64_t kDiv, typename T>
void DecodeIntegerTimes(const Column& c, std::size_t n, double* out) {
  using W = std::conditional_t<std::is_signed_v<T>, std::int64_t, std::uint64_t>;
  constexpr W kD = static_cast<W>(kDiv);
  const unsigned char* p = c.base;
  for (std::size_t i = 0; i < n; ++i, p += c.stride) {
    const W v = static_cast<W>(Load<T>(p));
    out[i] = static_cast<double>(v / kD) + static_cast<double>(v % kD) / static_cast<double>(kD);
  }
}

template <typename T>
void DecodeTimesTyped(const Column& c, std::size_t n, TimeUnit unit, double* out) {
  if constexpr (std::is_floating_point_v<T>) {
    const double div = unit == TimeUnit::kMilliseconds   ? 1e3
                       : unit == TimeUnit::kMicroseconds ? 1e6
                       : unit == TimeUnit::kNanoseconds  ? 1e9
                                                         : 1.0;
    const unsigned char* p = c.base;
    for (std::size_t i = 0; i < n; ++i, p += c.stride) {
      out[i] = static_cast<double>(Load<T>(p)) / div;
    }
  } else if (unit == TimeUnit::kMilliseconds) {
    DecodeIntegerTimes<1000, T>(c, n, out);
  } else if (unit == TimeUnit::kMicroseconds) {
    DecodeIntegerTimes<1000000, T>(c, n, out);
  } else if (unit == TimeUnit::kNanoseconds) {
    DecodeIntegerTimes<1000000000, T>(c, n, out);
  } else {
    DecodeIntegerTimes<1, T>(c, n, out);
  }
}

const char* UnitName(TimeUnit u) {
  switch (u) {
    case TimeUnit::kMilliseconds:
      return "ms";
    case TimeUnit::kMicroseconds:
      return "us";
    case TimeUnit::kNanoseconds:
      return "ns";
    case TimeUnit::kSeconds:
    case TimeUnit::kAuto:
      break;
  }
  return "s";
}

/// Decodes the time column to seconds; resolves kAuto. Returns the unit applied.
TimeUnit DecodeTimes(const Column& c, std::size_t n, TimeUnit unit, double* out) {
  const bool is_float = IsFloat(c.type);
  if (unit == TimeUnit::kAuto && !is_float) unit = TimeUnit::kNanoseconds;
  const TimeUnit first = unit == TimeUnit::kAuto ? TimeUnit::kSeconds : unit;
  DispatchScalar(c.type, [&](auto tag) { DecodeTimesTyped<decltype(tag)>(c, n, first, out); });
  if (unit != TimeUnit::kAuto) return unit;
  double max_abs = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(out[i])) max_abs = std::max(max_abs, std::abs(out[i]));
  }
  if (max_abs <= 1e12) return TimeUnit::kSeconds;
  for (std::size_t i = 0; i < n; ++i) out[i] /= 1e9;
  return TimeUnit::kNanoseconds;
}

int FindField(const std::vector<FieldDecl>& fields, std::string_view name) {
  for (std::size_t i = 0; i < fields.size(); ++i) {
    if (fields[i].name == name) return static_cast<int>(i);
  }
  return -1;
}

int FindFirst(const std::vector<FieldDecl>& fields, std::initializer_list<std::string_view> names) {
  for (std::string_view name : names) {
    const int idx = FindField(fields, name);
    if (idx >= 0) return idx;
  }
  return -1;
}

/// Keeps points that are neither (0,0,0) placeholders (if asked) nor non-finite.
void FilterPoints(Scan* scan, bool drop_zero, PointReadInfo* info) {
  const std::size_t n = scan->points.size();
  const bool has_t = !scan->times.empty();
  const bool has_i = !scan->intensity.empty();
  std::size_t kept = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d& p = scan->points[i];
    if (drop_zero && p.x() == 0.0 && p.y() == 0.0 && p.z() == 0.0) {
      ++info->dropped_zero;
      continue;
    }
    if (!p.allFinite() || (has_t && !std::isfinite(scan->times[i]))) {
      ++info->dropped_nonfinite;
      continue;
    }
    if (kept != i) {
      scan->points[kept] = p;
      if (has_t) scan->times[kept] = scan->times[i];
      if (has_i) scan->intensity[kept] = scan->intensity[i];
    }
    ++kept;
  }
  scan->points.resize(kept);
  if (has_t) scan->times.resize(kept);
  if (has_i) scan->intensity.resize(kept);
}

bool IsBlank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

Scalar Widen(Scalar s) {
  if (s == Scalar::kInvalid) return s;
  if (IsFloat(s)) return Scalar::kF64;
  const bool is_unsigned =
      s == Scalar::kU8 || s == Scalar::kU16 || s == Scalar::kU32 || s == Scalar::kU64;
  return is_unsigned ? Scalar::kU64 : Scalar::kI64;
}

template <typename T>
bool ParseFloating(std::string_view token, T* value) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  const auto r = std::from_chars(token.data(), end, *value);
  return r.ec == std::errc() && r.ptr == end;
}

bool ParseFloat(std::string_view token, float* value) { return ParseFloating(token, value); }

template <typename T>
bool ParseInteger(std::string_view token, T* value) {
  if (token.size() > 1 && token[0] == '+' && token[1] != '-') token.remove_prefix(1);
  const char* end = token.data() + token.size();
  const auto r = std::from_chars(token.data(), end, *value);
  return r.ec == std::errc() && r.ptr == end;
}

/// Parses one token into the 8-byte slot `out`: a double (float fields are parsed as float
/// first, so that shortest float text gives back the float), an int64 or a uint64.
bool ParseSlotValue(std::string_view token, Scalar declared, Scalar widened, std::uint64_t* out) {
  if (widened == Scalar::kF64) {
    double v = 0.0;
    if (declared == Scalar::kF32) {
      float f = 0.0f;
      if (!ParseFloat(token, &f)) return false;
      v = f;
    } else if (!ParseDouble(token, &v)) {
      return false;
    }
    std::memcpy(out, &v, sizeof(v));
    return true;
  }
  if (widened == Scalar::kI64) {
    std::int64_t v = 0;
    if (!ParseInteger(token, &v)) return false;
    std::memcpy(out, &v, sizeof(v));
    return true;
  }
  return ParseInteger(token, out);
}

/// Parses one ascii row into column `row`. Returns false for a blank line.
bool ParseAsciiRow(const std::string& path,
                   std::string_view text,
                   std::size_t line,
                   std::size_t row,
                   const AsciiLayout& layout,
                   AsciiColumns* cols) {
  std::size_t token = 0;
  std::size_t i = 0;
  const std::size_t len = text.size();
  while (true) {
    while (i < len && IsBlank(text[i])) ++i;
    if (i >= len) break;
    std::size_t j = i;
    while (j < len && !IsBlank(text[j])) ++j;
    const int slot = token < layout.tokens_per_row ? layout.slot_of_token[token] : -1;
    if (slot >= 0) {
      const std::string_view tok = text.substr(i, j - i);
      const Scalar w = cols->type[slot];
      if (!ParseSlotValue(tok, layout.slot_type[slot], w, &cols->values[slot][row])) {
        ThrowParse(path,
                   "line " + std::to_string(line) + ", field '" + layout.slot_name[slot] +
                       "': cannot parse '" + Printable(tok) + "' as " +
                       (w == Scalar::kF64 ? "a number" : "an integer"));
      }
    }
    ++token;
    i = j;
  }
  if (token == 0) return false;
  if (token != layout.tokens_per_row) {
    ThrowParse(path,
               "line " + std::to_string(line) + ": expected " +
                   std::to_string(layout.tokens_per_row) + " values, found " +
                   std::to_string(token));
  }
  return true;
}

/// Throws if a non-blank line follows `pos`.
void CheckNoTrailingRows(const std::string& path,
                         std::string_view bytes,
                         std::size_t pos,
                         std::size_t line,
                         std::size_t n) {
  for (; pos < bytes.size(); ++pos) {
    const char c = bytes[pos];
    if (c == '\n') {
      ++line;
    } else if (!IsBlank(c)) {
      ThrowParse(path,
                 "line " + std::to_string(line) + ": more data rows than the " + std::to_string(n) +
                     " points the header declares");
    }
  }
}

template <typename T>
char* PutNumber(char* p, char* end, T v) {
  return std::to_chars(p, end, v).ptr;
}

template <typename T>
void PutRaw(unsigned char* dst, T v) {
  std::memcpy(dst, &v, sizeof(T));
}

bool IsPcdMagic(std::string_view b) {
  // Optional comment lines ("# .PCD v0.7 ..."), then VERSION (or FIELDS in headerless 0.6 files).
  std::size_t pos = 0;
  while (pos < b.size() && b[pos] == '#') {
    pos = b.find('\n', pos);
    if (pos == std::string_view::npos) return false;
    ++pos;
  }
  const std::string_view rest = b.substr(pos);
  return rest.rfind("VERSION", 0) == 0 || rest.rfind("FIELDS", 0) == 0;
}

bool IsPlyMagic(std::string_view b) {
  return b.size() >= 4 && b.substr(0, 3) == "ply" && (b[3] == '\n' || b[3] == '\r');
}

/// The explicitly named time field, else the first of t, time, timestamp, offset_time.
int ChooseTimeField(const std::string& path,
                    const std::vector<FieldDecl>& fields,
                    const PointReadOptions& options) {
  if (!options.time_field.empty()) {
    const int f = FindField(fields, options.time_field);
    if (f < 0) {
      throw Error(ErrorCode::kInvalidInput,
                  path + ": time field '" + options.time_field +
                      "' (--time-field) not found; fields present: " + JoinNames(fields));
    }
    return f;
  }
  const int f = FindFirst(fields, {"t", "time", "timestamp", "offset_time"});
  if (f < 0 && options.require_time) {
    throw Error(ErrorCode::kInvalidInput,
                path + ": no per-point time field (looked for t, time, timestamp, offset_time; " +
                    "fields present: " + JoinNames(fields) +
                    "); name the time field with --time-field");
  }
  return f;
}

}  // namespace

FieldChoice ChooseFields(const std::string& path,
                         const std::vector<FieldDecl>& fields,
                         const PointReadOptions& options) {
  FieldChoice c;
  static const char* const kXyz[] = {"x", "y", "z"};
  for (int s = kX; s <= kZ; ++s) {
    c.field[s] = FindField(fields, kXyz[s]);
    if (c.field[s] < 0) {
      throw Error(ErrorCode::kInvalidInput,
                  path + ": required field '" + kXyz[s] +
                      "' is missing (fields present: " + JoinNames(fields) + ")");
    }
  }
  c.field[kIntensity] = FindFirst(fields, {"intensity", "reflectivity", "i"});
  c.field[kTime] = ChooseTimeField(path, fields, options);
  for (int s = 0; s < kNumSlots; ++s) {
    const int f = c.field[s];
    if (f >= 0 && fields[f].type == Scalar::kInvalid) {
      ThrowParse(path, "field '" + fields[f].name + "' has an unsupported type/size");
    }
  }
  return c;
}

Scan AssembleScan(std::size_t n,
                  const Columns& columns,
                  const std::string& time_name,
                  const PointReadOptions& options,
                  PointReadInfo* info) {
  Scan scan;
  ResizeFresh(&scan.points, n);
  if (n > 0) {
    double* xyz = scan.points[0].data();
    for (int s = kX; s <= kZ; ++s) DecodeColumn(columns[s], n, xyz + s, 3);
  }
  const bool has_time = columns[kTime].type != Scalar::kInvalid;
  info->time_field = has_time ? time_name : std::string();
  info->time_unit.clear();
  if (has_time) {
    ResizeFresh(&scan.times, n);
    info->time_unit =
        UnitName(DecodeTimes(columns[kTime], n, options.time_unit, scan.times.data()));
  }
  if (columns[kIntensity].type != Scalar::kInvalid) {
    ResizeFresh(&scan.intensity, n);
    DecodeColumn(columns[kIntensity], n, scan.intensity.data(), 1);
  }
  info->points_in_file = n;
  FilterPoints(&scan, options.drop_zero_points, info);
  if (n > 0 && static_cast<double>(info->dropped_nonfinite) >
                   options.max_nonfinite_fraction * static_cast<double>(n)) {
    char buf[200];
    std::snprintf(buf,
                  sizeof(buf),
                  "%zu of %zu points (%.1f %%) have NaN or infinite coordinates or times; more "
                  "than %.0f %% means the file or its time field is broken",
                  info->dropped_nonfinite,
                  n,
                  100.0 * static_cast<double>(info->dropped_nonfinite) / static_cast<double>(n),
                  100.0 * options.max_nonfinite_fraction);
    throw Error(ErrorCode::kInvalidInput, buf);
  }
  return scan;
}

Columns AsciiColumns::View() const {
  Columns cols;
  for (int s = 0; s < kNumSlots; ++s) {
    if (type[s] == Scalar::kInvalid) continue;
    cols[s].base = reinterpret_cast<const unsigned char*>(values[s].data());
    cols[s].stride = sizeof(std::uint64_t);
    cols[s].type = type[s];
  }
  return cols;
}

AsciiColumns ParseAsciiRows(const std::string& path,
                            std::string_view bytes,
                            std::size_t offset,
                            std::size_t first_line,
                            std::size_t n,
                            const AsciiLayout& layout) {
  // A row takes at least 2 bytes per value: check before allocating from a corrupt count.
  const std::size_t remaining = bytes.size() - std::min(offset, bytes.size());
  const std::size_t min_row = 2 * std::max<std::size_t>(layout.tokens_per_row, 1);
  if (n > (remaining + 1) / min_row) {
    ThrowParse(path,
               "the header declares " + std::to_string(n) + " points but only " +
                   std::to_string(remaining) + " bytes of ascii data follow (from line " +
                   std::to_string(first_line) + ")");
  }
  AsciiColumns cols;
  for (int s = 0; s < kNumSlots; ++s) {
    cols.type[s] = Widen(layout.slot_type[s]);
    if (cols.type[s] != Scalar::kInvalid) ResizeFresh(&cols.values[s], n);
  }
  std::size_t pos = offset;
  std::size_t line = first_line;
  std::size_t row = 0;
  while (row < n) {
    if (pos >= bytes.size()) {
      ThrowParse(path,
                 "line " + std::to_string(line) + ": unexpected end of file after " +
                     std::to_string(row) + " of " + std::to_string(n) + " points");
    }
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    if (ParseAsciiRow(path, bytes.substr(pos, eol - pos), line, row, layout, &cols)) ++row;
    pos = eol + 1;
    ++line;
  }
  if (!layout.allow_trailing) CheckNoTrailingRows(path, bytes, pos, line, n);
  return cols;
}

std::vector<std::string_view> SplitWords(std::string_view line) {
  std::vector<std::string_view> words;
  std::size_t i = 0;
  while (i < line.size()) {
    while (i < line.size() && IsBlank(line[i])) ++i;
    std::size_t j = i;
    while (j < line.size() && !IsBlank(line[j])) ++j;
    if (j > i) words.push_back(line.substr(i, j - i));
    i = j;
  }
  return words;
}

bool ParseUint(std::string_view token, std::uint64_t* value) { return ParseInteger(token, value); }

bool ParseDouble(std::string_view token, double* value) { return ParseFloating(token, value); }

std::string_view Trim(std::string_view s) {
  while (!s.empty() && (IsBlank(s.front()) || s.front() == '\n')) s.remove_prefix(1);
  while (!s.empty() && (IsBlank(s.back()) || s.back() == '\n')) s.remove_suffix(1);
  return s;
}

std::string JoinNames(const std::vector<FieldDecl>& fields) {
  std::string out;
  for (const FieldDecl& f : fields) {
    if (!out.empty()) out += ' ';
    out += Printable(f.name);
  }
  return out.empty() ? "none" : out;
}

std::string Printable(std::string_view s) {
  static constexpr std::size_t kMax = 40;
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < kMax; ++i) {
    const unsigned char c = static_cast<unsigned char>(s[i]);
    if (std::isprint(c)) {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", c);
      out += buf;
    }
  }
  if (s.size() > kMax) out += "...";
  return out;
}

void ThrowParse(const std::string& path, const std::string& what) {
  throw Error(ErrorCode::kParse, path + ": " + what);
}

void CheckScanForWrite(const std::string& path, const Scan& scan) {
  const std::size_t n = scan.points.size();
  if (!scan.intensity.empty() && scan.intensity.size() != n) {
    throw Error(ErrorCode::kInvalidInput,
                path + ": scan has " + std::to_string(n) + " points but " +
                    std::to_string(scan.intensity.size()) + " intensities");
  }
  if (!scan.times.empty() && scan.times.size() != n) {
    throw Error(ErrorCode::kInvalidInput,
                path + ": scan has " + std::to_string(n) + " points but " +
                    std::to_string(scan.times.size()) + " times");
  }
}

void AppendAsciiRows(const Scan& scan, std::string* out) {
  const bool has_i = !scan.intensity.empty();
  const bool has_t = !scan.times.empty();
  char buf[160];
  char* const end = buf + sizeof(buf);
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    char* p = buf;
    for (int k = 0; k < 3; ++k) {
      if (k > 0) *p++ = ' ';
      p = PutNumber(p, end, static_cast<float>(scan.points[i][k]));
    }
    if (has_i) {
      *p++ = ' ';
      p = PutNumber(p, end, scan.intensity[i]);
    }
    if (has_t) {
      *p++ = ' ';
      p = PutNumber(p, end, scan.times[i]);
    }
    *p++ = '\n';
    out->append(buf, static_cast<std::size_t>(p - buf));
  }
}

void AppendBinaryRecords(const Scan& scan, std::string* out) {
  const bool has_i = !scan.intensity.empty();
  const bool has_t = !scan.times.empty();
  const std::size_t rec = 12 + (has_i ? 4 : 0) + (has_t ? 8 : 0);
  const std::size_t start = out->size();
  out->resize(start + rec * scan.points.size());
  unsigned char* p = reinterpret_cast<unsigned char*>(out->data()) + start;
  for (std::size_t i = 0; i < scan.points.size(); ++i) {
    for (int k = 0; k < 3; ++k) PutRaw(p + 4 * k, static_cast<float>(scan.points[i][k]));
    std::size_t off = 12;
    if (has_i) {
      PutRaw(p + off, scan.intensity[i]);
      off += 4;
    }
    if (has_t) PutRaw(p + off, scan.times[i]);
    p += rec;
  }
}

}  // namespace detail

Scan ReadPointCloud(const std::string& path, const PointReadOptions& options, PointReadInfo* info) {
  const std::string bytes = ReadWholeFile(path);
  const std::string_view view(bytes);
  PointReadInfo local;
  Scan scan;
  if (detail::IsPcdMagic(view)) {
    scan = detail::ReadPcd(path, view, options, &local);
  } else if (detail::IsPlyMagic(view)) {
    scan = detail::ReadPly(path, view, options, &local);
  } else if (view.empty()) {
    detail::ThrowParse(path, "empty file");
  } else {
    detail::ThrowParse(
        path,
        "not a PCD or PLY file (starts with \"" + detail::Printable(view.substr(0, 16)) + "\")");
  }
  if (info) *info = local;
  return scan;
}

CloudFormat CloudFormatFromString(const std::string& s) {
  std::string key;
  for (char c : s) {
    key += c == '_' ? '-' : static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  }
  for (CloudFormat f : {CloudFormat::kPcdAscii,
                        CloudFormat::kPcdBinary,
                        CloudFormat::kPcdBinaryCompressed,
                        CloudFormat::kPlyAscii,
                        CloudFormat::kPlyBinary}) {
    if (key == ToString(f)) return f;
  }
  throw Error(ErrorCode::kInvalidConfig,
              "unknown point cloud format '" + s +
                  "' (expected pcd-ascii, pcd-binary, pcd-binary-compressed, ply-ascii or "
                  "ply-binary)");
}

const char* ToString(CloudFormat f) {
  switch (f) {
    case CloudFormat::kPcdAscii:
      return "pcd-ascii";
    case CloudFormat::kPcdBinary:
      return "pcd-binary";
    case CloudFormat::kPcdBinaryCompressed:
      return "pcd-binary-compressed";
    case CloudFormat::kPlyAscii:
      return "ply-ascii";
    case CloudFormat::kPlyBinary:
      return "ply-binary";
  }
  return "unknown";
}

void WritePointCloud(const std::string& path, const Scan& scan, CloudFormat format) {
  detail::CheckScanForWrite(path, scan);
  const bool pcd = format == CloudFormat::kPcdAscii || format == CloudFormat::kPcdBinary ||
                   format == CloudFormat::kPcdBinaryCompressed;
  const std::string bytes =
      pcd ? detail::EncodePcd(path, scan, format) : detail::EncodePly(path, scan, format);
  WriteFileAtomic(path, bytes);
}

}  // namespace limo
