// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// PCD v0.7 (and 0.6) reader and writer: DATA ascii, binary and binary_compressed (LZF).

#include <lzf.h>

#include <cerrno>
#include <cstring>
#include <memory>

#include "io/internal.hpp"

namespace limo::detail {
namespace {

/// LZF encodes at most 264 output bytes per 3 input bytes; anything claiming more is corrupt.
constexpr std::uint64_t kMaxLzfRatio = 100;
constexpr std::uint64_t kMaxCount = 1u << 20;

struct PcdField {
  std::string name;
  std::size_t size = 0;
  std::size_t count = 1;
  Scalar scalar = Scalar::kInvalid;
  std::size_t offset = 0;  ///< byte offset inside one binary record
};

struct PcdHeader {
  std::vector<PcdField> fields;
  std::uint64_t points = 0;
  std::size_t point_size = 0;  ///< bytes of one binary record
  std::string data;            ///< ascii, binary or binary_compressed
  std::size_t data_offset = 0;
  std::size_t lines = 0;  ///< header lines, the DATA line included
};

/// The raw header values before validation.
struct RawHeader {
  std::vector<std::string_view> fields, sizes, types, counts;
  std::uint64_t width = 0, height = 1, points = 0;
  bool has_width = false, has_points = false, has_data = false;
};

std::string At(std::size_t line) { return "line " + std::to_string(line) + ": "; }

std::uint64_t HeaderNumber(const std::string& path,
                           std::size_t line,
                           std::string_view key,
                           const std::vector<std::string_view>& args) {
  std::uint64_t v = 0;
  if (args.size() != 1 || !ParseUint(args[0], &v)) {
    ThrowParse(path,
               At(line) + std::string(key) + " needs one non-negative integer, got '" +
                   Printable(args.empty() ? std::string_view() : args[0]) + "'");
  }
  return v;
}

void CheckVersion(const std::string& path,
                  std::size_t line,
                  const std::vector<std::string_view>& args) {
  static const char* const kOk[] = {"0.7", ".7", "0.6", ".6", "0.7.0"};
  if (args.size() == 1) {
    for (const char* ok : kOk) {
      if (args[0] == ok) return;
    }
  }
  ThrowParse(path,
             At(line) + "unsupported PCD VERSION '" +
                 Printable(args.empty() ? std::string_view() : args[0]) + "' (0.6 or 0.7)");
}

/// Applies one header line; returns true on the DATA line.
bool ApplyHeaderLine(const std::string& path,
                     std::size_t line,
                     const std::vector<std::string_view>& words,
                     RawHeader* h,
                     std::string* data) {
  const std::string_view key = words[0];
  const std::vector<std::string_view> args(words.begin() + 1, words.end());
  if (key == "VERSION") {
    CheckVersion(path, line, args);
  } else if (key == "FIELDS" || key == "COLUMNS") {
    h->fields = args;
  } else if (key == "SIZE") {
    h->sizes = args;
  } else if (key == "TYPE") {
    h->types = args;
  } else if (key == "COUNT") {
    h->counts = args;
  } else if (key == "WIDTH") {
    h->width = HeaderNumber(path, line, key, args);
    h->has_width = true;
  } else if (key == "HEIGHT") {
    h->height = HeaderNumber(path, line, key, args);
  } else if (key == "POINTS") {
    h->points = HeaderNumber(path, line, key, args);
    h->has_points = true;
  } else if (key == "VIEWPOINT") {
    double v = 0.0;
    for (std::string_view a : args) {
      if (!ParseDouble(a, &v)) ThrowParse(path, At(line) + "VIEWPOINT value is not a number");
    }
  } else if (key == "DATA") {
    if (args.size() != 1) ThrowParse(path, At(line) + "DATA needs one value");
    *data = std::string(args[0]);
    return true;
  } else {
    ThrowParse(path, At(line) + "unknown PCD header keyword '" + Printable(key) + "'");
  }
  return false;
}

void CheckListLength(const std::string& path, const char* key, std::size_t got, std::size_t want) {
  if (got != want) {
    ThrowParse(path,
               std::string(key) + " has " + std::to_string(got) + " entries but FIELDS has " +
                   std::to_string(want));
  }
}

/// Builds and validates the field table (sizes, types, counts, record offsets).
void BuildFields(const std::string& path, const RawHeader& raw, PcdHeader* h) {
  const std::size_t nf = raw.fields.size();
  if (nf == 0) ThrowParse(path, "header has no FIELDS line (or it is empty)");
  CheckListLength(path, "SIZE", raw.sizes.size(), nf);
  CheckListLength(path, "TYPE", raw.types.size(), nf);
  if (!raw.counts.empty()) CheckListLength(path, "COUNT", raw.counts.size(), nf);
  std::size_t offset = 0;
  for (std::size_t i = 0; i < nf; ++i) {
    PcdField f;
    f.name = std::string(raw.fields[i]);
    std::uint64_t size = 0, count = 1;
    if (!ParseUint(raw.sizes[i], &size) || (size != 1 && size != 2 && size != 4 && size != 8)) {
      ThrowParse(path,
                 "field '" + Printable(f.name) + "': SIZE '" + Printable(raw.sizes[i]) +
                     "' is not 1, 2, 4 or 8");
    }
    const std::string_view type = raw.types[i];
    if (type.size() != 1 || (type[0] != 'F' && type[0] != 'U' && type[0] != 'I')) {
      ThrowParse(
          path,
          "field '" + Printable(f.name) + "': TYPE '" + Printable(type) + "' is not F, U or I");
    }
    if (!raw.counts.empty() &&
        (!ParseUint(raw.counts[i], &count) || count < 1 || count > kMaxCount)) {
      ThrowParse(path,
                 "field '" + Printable(f.name) + "': COUNT '" + Printable(raw.counts[i]) +
                     "' is not a positive integer");
    }
    f.size = static_cast<std::size_t>(size);
    f.count = static_cast<std::size_t>(count);
    f.scalar = PcdScalar(type[0], f.size);
    f.offset = offset;
    offset += f.size * f.count;
    h->fields.push_back(std::move(f));
  }
  h->point_size = offset;
}

void CheckPointCount(const std::string& path, const RawHeader& raw, PcdHeader* h) {
  if (!raw.has_width) ThrowParse(path, "header has no WIDTH line");
  std::uint64_t wh = 0;
  if (__builtin_mul_overflow(raw.width, raw.height, &wh)) {
    ThrowParse(path, "WIDTH x HEIGHT overflows");
  }
  if (raw.has_points && raw.points != wh) {
    ThrowParse(path,
               "WIDTH " + std::to_string(raw.width) + " x HEIGHT " + std::to_string(raw.height) +
                   " != POINTS " + std::to_string(raw.points));
  }
  h->points = wh;
}

PcdHeader ParseHeader(const std::string& path, std::string_view bytes) {
  RawHeader raw;
  PcdHeader h;
  std::size_t pos = 0;
  std::size_t line = 0;
  while (!raw.has_data) {
    if (pos >= bytes.size()) {
      ThrowParse(
          path,
          "header ends after line " + std::to_string(line) + " without a DATA line (truncated?)");
    }
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    ++line;
    const std::vector<std::string_view> words = SplitWords(bytes.substr(pos, eol - pos));
    pos = eol < bytes.size() ? eol + 1 : eol;
    if (words.empty() || words[0][0] == '#') continue;
    raw.has_data = ApplyHeaderLine(path, line, words, &raw, &h.data);
  }
  h.data_offset = pos;
  h.lines = line;
  if (h.data != "ascii" && h.data != "binary" && h.data != "binary_compressed") {
    ThrowParse(path,
               At(line) + "unsupported DATA '" + Printable(h.data) +
                   "' (ascii, binary or binary_compressed)");
  }
  BuildFields(path, raw, &h);
  CheckPointCount(path, raw, &h);
  return h;
}

/// Decoded storage that the columns point into.
struct PcdBody {
  Columns columns;
  AsciiColumns ascii;
  std::unique_ptr<unsigned char[]> raw;
};

void ReadAsciiBody(const std::string& path,
                   std::string_view bytes,
                   const PcdHeader& h,
                   const FieldChoice& choice,
                   PcdBody* body) {
  AsciiLayout layout;
  std::vector<std::size_t> first_token(h.fields.size());
  for (std::size_t i = 0; i < h.fields.size(); ++i) {
    first_token[i] = layout.tokens_per_row;
    layout.tokens_per_row += h.fields[i].count;
  }
  // A row takes at least 2 bytes per value and COUNT allows 2^20 values per field: check before
  // allocating the per-token table (a 4 KB header could ask for gigabytes), with the message of
  // ParseAsciiRows' own check. No row is read without points: no table then.
  const std::size_t remaining = bytes.size() - h.data_offset;
  if (h.points > 0 && layout.tokens_per_row > remaining / 2 + 1) {
    ThrowParse(path,
               "the header declares " + std::to_string(h.points) + " points but only " +
                   std::to_string(remaining) + " bytes of ascii data follow (from line " +
                   std::to_string(h.lines + 1) + ")");
  }
  if (h.points > 0) layout.slot_of_token.assign(layout.tokens_per_row, -1);
  for (int s = 0; s < kNumSlots; ++s) {
    const int f = choice.field[s];
    if (f < 0) continue;
    if (h.points > 0) layout.slot_of_token[first_token[f]] = s;
    layout.slot_type[s] = h.fields[f].scalar;
    layout.slot_name[s] = h.fields[f].name;
  }
  body->ascii = ParseAsciiRows(path, bytes, h.data_offset, h.lines + 1, h.points, layout);
  body->columns = body->ascii.View();
}

/// Columns for `n` records laid out as an array of structs (stride = point size) or as a
/// structure of arrays (each field's block after the previous one).
Columns RecordColumns(const unsigned char* data,
                      const PcdHeader& h,
                      const FieldChoice& choice,
                      bool soa) {
  Columns cols;
  for (int s = 0; s < kNumSlots; ++s) {
    const int f = choice.field[s];
    if (f < 0) continue;
    const PcdField& field = h.fields[f];
    cols[s].type = field.scalar;
    cols[s].stride = soa ? field.size * field.count : h.point_size;
    // No offset on a null `data` (binary_compressed before decompression): UB even if unused.
    if (data) cols[s].base = data + (soa ? field.offset * h.points : field.offset);
  }
  return cols;
}

/// Bytes of point data the header implies; throws on overflow.
std::size_t DataBytes(const std::string& path, const PcdHeader& h) {
  std::size_t total = 0;
  if (__builtin_mul_overflow(static_cast<std::size_t>(h.points), h.point_size, &total)) {
    ThrowParse(path,
               "POINTS " + std::to_string(h.points) + " x " + std::to_string(h.point_size) +
                   " bytes per point overflows");
  }
  return total;
}

void ReadBinaryBody(const std::string& path,
                    std::string_view bytes,
                    const PcdHeader& h,
                    const FieldChoice& choice,
                    PcdBody* body) {
  const std::size_t need = DataBytes(path, h);
  const std::size_t have = bytes.size() - h.data_offset;
  if (need > have) {
    ThrowParse(path,
               "truncated binary data: " + std::to_string(h.points) + " points x " +
                   std::to_string(h.point_size) + " bytes = " + std::to_string(need) +
                   " bytes expected from byte offset " + std::to_string(h.data_offset) +
                   ", the file has " + std::to_string(have));
  }
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data()) + h.data_offset;
  body->columns = RecordColumns(data, h, choice, false);
}

std::uint32_t LoadU32(std::string_view bytes, std::size_t offset) {
  std::uint32_t v = 0;
  std::memcpy(&v, bytes.data() + offset, sizeof(v));
  return v;
}

void CheckCompressedSizes(const std::string& path,
                          const PcdHeader& h,
                          std::size_t have,
                          std::uint64_t csize,
                          std::uint64_t usize) {
  const std::size_t off = h.data_offset;
  const std::size_t need = DataBytes(path, h);
  if (usize != need) {
    ThrowParse(path,
               "uncompressed size " + std::to_string(usize) + " (byte offset " +
                   std::to_string(off + 4) + ") != POINTS " + std::to_string(h.points) + " x " +
                   std::to_string(h.point_size) + " bytes = " + std::to_string(need));
  }
  if (csize > have - 8) {
    ThrowParse(path,
               "compressed size " + std::to_string(csize) + " (byte offset " + std::to_string(off) +
                   ") exceeds the " + std::to_string(have - 8) +
                   " bytes left in the file (truncated?)");
  }
  if (usize > csize * kMaxLzfRatio + 1024) {
    ThrowParse(path,
               "implausible binary_compressed sizes: " + std::to_string(csize) +
                   " LZF bytes cannot expand to " + std::to_string(usize));
  }
}

void ReadCompressedBody(const std::string& path,
                        std::string_view bytes,
                        const PcdHeader& h,
                        const FieldChoice& choice,
                        PcdBody* body) {
  const std::size_t off = h.data_offset;
  const std::size_t have = bytes.size() - off;
  if (have < 8) {
    body->columns = RecordColumns(nullptr, h, choice, true);
    if (h.points == 0) return;
    ThrowParse(path,
               "truncated binary_compressed data: the 8-byte size header at byte offset " +
                   std::to_string(off) + " is missing");
  }
  const std::uint32_t csize = LoadU32(bytes, off);
  const std::uint32_t usize = LoadU32(bytes, off + 4);
  CheckCompressedSizes(path, h, have, csize, usize);
  body->columns = RecordColumns(nullptr, h, choice, true);
  if (h.points == 0) return;
  body->raw.reset(new unsigned char[usize]);
  AdviseHugePages(body->raw.get(), usize);
  errno = 0;
  const unsigned got = lzf_decompress(bytes.data() + off + 8, csize, body->raw.get(), usize);
  if (got != usize) {
    const std::string why = got != 0         ? "produced " + std::to_string(got) + " bytes"
                            : errno == E2BIG ? "output exceeds the declared size"
                                             : "corrupt data";
    ThrowParse(path,
               "LZF decompression of " + std::to_string(csize) + " bytes at byte offset " +
                   std::to_string(off + 8) + " failed (" + why + ", expected " +
                   std::to_string(usize) + " bytes)");
  }
  body->columns = RecordColumns(body->raw.get(), h, choice, true);
}

}  // namespace

std::string PcdHeaderText(std::size_t points, bool has_i, bool has_t, const char* data) {
  const std::string n = std::to_string(points);
  std::string s = "# .PCD v0.7 - Point Cloud Data file format\nVERSION 0.7\n";
  s += std::string("FIELDS x y z") + (has_i ? " intensity" : "") + (has_t ? " t" : "") + "\n";
  s += std::string("SIZE 4 4 4") + (has_i ? " 4" : "") + (has_t ? " 8" : "") + "\n";
  s += std::string("TYPE F F F") + (has_i ? " F" : "") + (has_t ? " F" : "") + "\n";
  s += std::string("COUNT 1 1 1") + (has_i ? " 1" : "") + (has_t ? " 1" : "") + "\n";
  s += "WIDTH " + n + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " + n + "\n";
  s += std::string("DATA ") + data + "\n";
  return s;
}

namespace {

std::string HeaderText(const Scan& scan, const char* data) {
  return PcdHeaderText(scan.points.size(), !scan.intensity.empty(), !scan.times.empty(), data);
}

template <typename T>
unsigned char* PutBlock(unsigned char* p, const std::vector<T>& v) {
  if (v.empty()) return p;
  std::memcpy(p, v.data(), v.size() * sizeof(T));
  return p + v.size() * sizeof(T);
}

/// Structure-of-arrays payload: all x, all y, all z, [all intensity], [all t].
std::string SoaPayload(const Scan& scan) {
  const std::size_t n = scan.points.size();
  std::vector<float> coord(n);
  const std::size_t rec = 12 + (scan.intensity.empty() ? 0 : 4) + (scan.times.empty() ? 0 : 8);
  std::string out(n * rec, '\0');
  auto* p = reinterpret_cast<unsigned char*>(out.data());
  for (int k = 0; k < 3; ++k) {
    for (std::size_t i = 0; i < n; ++i) coord[i] = static_cast<float>(scan.points[i][k]);
    p = PutBlock(p, coord);
  }
  p = PutBlock(p, scan.intensity);
  PutBlock(p, scan.times);
  return out;
}

void AppendCompressed(const std::string& path, const Scan& scan, std::string* out) {
  const std::string soa = SoaPayload(scan);
  if (soa.size() > 0xffffffffu / 2) {
    throw Error(ErrorCode::kInvalidInput,
                path + ": " + std::to_string(soa.size()) +
                    " bytes are too many for binary_compressed; use pcd-binary");
  }
  // Incompressible data grows by about 1/32: leave room so that lzf_compress never gives up.
  const std::size_t cap = soa.size() + soa.size() / 16 + 64;
  const std::size_t start = out->size();
  out->resize(start + 8 + cap);
  unsigned csize = 0;
  if (!soa.empty()) {
    csize = lzf_compress(soa.data(),
                         static_cast<unsigned>(soa.size()),
                         out->data() + start + 8,
                         static_cast<unsigned>(cap));
    if (csize == 0) throw Error(ErrorCode::kIo, path + ": LZF compression failed");
  }
  const std::uint32_t sizes[2] = {static_cast<std::uint32_t>(csize),
                                  static_cast<std::uint32_t>(soa.size())};
  std::memcpy(out->data() + start, sizes, sizeof(sizes));
  out->resize(start + 8 + csize);
}

}  // namespace

Scan ReadPcd(const std::string& path,
             std::string_view bytes,
             const PointReadOptions& options,
             PointReadInfo* info) {
  const PcdHeader h = ParseHeader(path, bytes);
  std::vector<FieldDecl> decls;
  for (const PcdField& f : h.fields) decls.push_back({f.name, f.scalar});
  const FieldChoice choice = ChooseFields(path, decls, options);
  info->format = "pcd " + h.data;
  PcdBody body;
  if (h.data == "ascii") {
    ReadAsciiBody(path, bytes, h, choice, &body);
  } else if (h.data == "binary") {
    ReadBinaryBody(path, bytes, h, choice, &body);
  } else {
    ReadCompressedBody(path, bytes, h, choice, &body);
  }
  const int tf = choice.field[kTime];
  return AssembleScan(static_cast<std::size_t>(h.points),
                      body.columns,
                      tf >= 0 ? h.fields[tf].name : std::string(),
                      options,
                      info);
}

std::string EncodePcd(const std::string& path, const Scan& scan, CloudFormat format) {
  std::string out;
  if (format == CloudFormat::kPcdAscii) {
    out = HeaderText(scan, "ascii");
    AppendAsciiRows(scan, &out);
  } else if (format == CloudFormat::kPcdBinary) {
    out = HeaderText(scan, "binary");
    AppendBinaryRecords(scan, &out);
  } else {
    out = HeaderText(scan, "binary_compressed");
    AppendCompressed(path, scan, &out);
  }
  return out;
}

}  // namespace limo::detail
