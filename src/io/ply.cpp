// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// PLY reader (ascii, binary_little_endian; the vertex element's scalar properties) and writer.

#include "io/internal.hpp"

namespace limo::detail {
namespace {

struct PlyProperty {
  std::string name;
  Scalar type = Scalar::kInvalid;
  bool is_list = false;
};

struct PlyElement {
  std::string name;
  std::uint64_t count = 0;
  std::vector<PlyProperty> properties;
};

struct PlyHeader {
  std::string format;  ///< ascii or binary_little_endian
  std::vector<PlyElement> elements;
  std::size_t data_offset = 0;
  std::size_t lines = 0;  ///< header lines, end_header included
};

std::string At(std::size_t line) { return "line " + std::to_string(line) + ": "; }

Scalar PlyScalar(std::string_view t) {
  struct Entry {
    const char* a;
    const char* b;
    Scalar s;
  };
  static const Entry kTypes[] = {{"char", "int8", Scalar::kI8},
                                 {"uchar", "uint8", Scalar::kU8},
                                 {"short", "int16", Scalar::kI16},
                                 {"ushort", "uint16", Scalar::kU16},
                                 {"int", "int32", Scalar::kI32},
                                 {"uint", "uint32", Scalar::kU32},
                                 {"float", "float32", Scalar::kF32},
                                 {"double", "float64", Scalar::kF64}};
  for (const Entry& e : kTypes) {
    if (t == e.a || t == e.b) return e.s;
  }
  return Scalar::kInvalid;
}

Scalar CheckedScalar(const std::string& path, std::size_t line, std::string_view t) {
  const Scalar s = PlyScalar(t);
  if (s == Scalar::kInvalid) {
    ThrowParse(path, At(line) + "unsupported PLY property type '" + Printable(t) + "'");
  }
  return s;
}

void CheckFormat(const std::string& path,
                 std::size_t line,
                 const std::vector<std::string_view>& w,
                 PlyHeader* h) {
  if (w.size() != 3) ThrowParse(path, At(line) + "expected 'format <encoding> 1.0'");
  if (w[1] == "binary_big_endian") {
    ThrowParse(path,
               "PLY binary_big_endian is unsupported (convert to binary_little_endian or "
               "ascii)");
  }
  if (w[1] != "ascii" && w[1] != "binary_little_endian") {
    ThrowParse(path, At(line) + "unsupported PLY format '" + Printable(w[1]) + "'");
  }
  h->format = std::string(w[1]);
}

void AddProperty(const std::string& path,
                 std::size_t line,
                 const std::vector<std::string_view>& w,
                 PlyHeader* h) {
  if (h->elements.empty()) ThrowParse(path, At(line) + "property before any element");
  PlyProperty p;
  if (w.size() == 5 && w[1] == "list") {
    CheckedScalar(path, line, w[2]);
    CheckedScalar(path, line, w[3]);
    p.is_list = true;
    p.name = std::string(w[4]);
  } else if (w.size() == 3) {
    p.type = CheckedScalar(path, line, w[1]);
    p.name = std::string(w[2]);
  } else {
    ThrowParse(path, At(line) + "malformed property line");
  }
  h->elements.back().properties.push_back(std::move(p));
}

void AddElement(const std::string& path,
                std::size_t line,
                const std::vector<std::string_view>& w,
                PlyHeader* h) {
  PlyElement e;
  if (w.size() != 3 || !ParseUint(w[2], &e.count)) {
    ThrowParse(path, At(line) + "expected 'element <name> <count>'");
  }
  e.name = std::string(w[1]);
  h->elements.push_back(std::move(e));
}

/// Applies one header line; returns true on end_header.
bool ApplyHeaderLine(const std::string& path,
                     std::size_t line,
                     const std::vector<std::string_view>& w,
                     PlyHeader* h) {
  const std::string_view key = w[0];
  if (key == "end_header") {
    if (h->format.empty()) ThrowParse(path, At(line) + "end_header before a format line");
    return true;
  }
  if (key == "comment" || key == "obj_info") return false;
  if (key == "format") {
    CheckFormat(path, line, w, h);
  } else if (key == "element") {
    AddElement(path, line, w, h);
  } else if (key == "property") {
    AddProperty(path, line, w, h);
  } else {
    ThrowParse(path, At(line) + "unknown PLY header keyword '" + Printable(key) + "'");
  }
  return false;
}

PlyHeader ParseHeader(const std::string& path, std::string_view bytes) {
  PlyHeader h;
  std::size_t pos = 0;
  std::size_t line = 0;
  bool done = false;
  while (!done) {
    if (pos >= bytes.size()) {
      ThrowParse(
          path,
          "header ends after line " + std::to_string(line) + " without end_header (truncated?)");
    }
    std::size_t eol = bytes.find('\n', pos);
    if (eol == std::string_view::npos) eol = bytes.size();
    ++line;
    const std::vector<std::string_view> words = SplitWords(bytes.substr(pos, eol - pos));
    pos = eol < bytes.size() ? eol + 1 : eol;
    if (line == 1) {
      if (words.size() != 1 || words[0] != "ply") ThrowParse(path, "first line is not 'ply'");
      continue;
    }
    if (!words.empty()) done = ApplyHeaderLine(path, line, words, &h);
  }
  h.data_offset = pos;
  h.lines = line;
  return h;
}

/// Bytes of one binary record of `e`; throws for list properties.
std::size_t RecordSize(const std::string& path, const PlyElement& e) {
  std::size_t size = 0;
  for (const PlyProperty& p : e.properties) {
    if (p.is_list) {
      ThrowParse(path,
                 "element '" + Printable(e.name) + "' property '" + Printable(p.name) +
                     "' is a list: unsupported before or in the vertex element");
    }
    size += ScalarSize(p.type);
  }
  return size;
}

std::size_t Multiply(const std::string& path, std::uint64_t count, std::size_t size) {
  std::size_t total = 0;
  if (__builtin_mul_overflow(static_cast<std::size_t>(count), size, &total)) {
    ThrowParse(path,
               "element size " + std::to_string(count) + " x " + std::to_string(size) +
                   " bytes overflows");
  }
  return total;
}

/// Skips `rows` ascii lines starting at *pos (the line counter follows).
void SkipAsciiLines(const std::string& path,
                    std::string_view bytes,
                    std::uint64_t rows,
                    std::size_t* pos,
                    std::size_t* line) {
  for (std::uint64_t r = 0; r < rows; ++r) {
    const std::size_t eol = bytes.find('\n', *pos);
    if (eol == std::string_view::npos) {
      ThrowParse(path, "line " + std::to_string(*line) + ": unexpected end of file");
    }
    *pos = eol + 1;
    ++*line;
  }
}

/// Start of the vertex rows: skips the elements declared before `vertex`.
std::size_t VertexOffset(const std::string& path,
                         std::string_view bytes,
                         const PlyHeader& h,
                         std::size_t vertex,
                         std::size_t* line) {
  std::size_t pos = h.data_offset;
  *line = h.lines + 1;
  for (std::size_t e = 0; e < vertex; ++e) {
    const PlyElement& el = h.elements[e];
    if (h.format == "ascii") {
      SkipAsciiLines(path, bytes, el.count, &pos, line);
      continue;
    }
    const std::size_t skip = Multiply(path, el.count, RecordSize(path, el));
    if (skip > bytes.size() - pos) {
      ThrowParse(path, "truncated: element '" + Printable(el.name) + "' runs past the end");
    }
    pos += skip;
  }
  return pos;
}

Columns BinaryColumns(const std::string& path,
                      std::string_view bytes,
                      std::size_t offset,
                      const PlyElement& vertex,
                      const FieldChoice& choice) {
  const std::size_t stride = RecordSize(path, vertex);
  const std::size_t need = Multiply(path, vertex.count, stride);
  if (need > bytes.size() - offset) {
    ThrowParse(path,
               "truncated binary data: " + std::to_string(vertex.count) + " vertices x " +
                   std::to_string(stride) + " bytes = " + std::to_string(need) +
                   " bytes expected from byte offset " + std::to_string(offset) +
                   ", the file has " + std::to_string(bytes.size() - offset));
  }
  std::vector<std::size_t> prop_offset(vertex.properties.size());
  for (std::size_t i = 1; i < prop_offset.size(); ++i) {
    prop_offset[i] = prop_offset[i - 1] + ScalarSize(vertex.properties[i - 1].type);
  }
  const auto* data = reinterpret_cast<const unsigned char*>(bytes.data()) + offset;
  Columns cols;
  for (int s = 0; s < kNumSlots; ++s) {
    const int f = choice.field[s];
    if (f < 0) continue;
    cols[s] = Column{data + prop_offset[f], stride, vertex.properties[f].type};
  }
  return cols;
}

AsciiLayout MakeAsciiLayout(const PlyElement& vertex, const FieldChoice& choice) {
  AsciiLayout layout;
  layout.tokens_per_row = vertex.properties.size();
  layout.slot_of_token.assign(layout.tokens_per_row, -1);
  layout.allow_trailing = true;  // other elements (faces, ...) may follow
  for (int s = 0; s < kNumSlots; ++s) {
    const int f = choice.field[s];
    if (f < 0) continue;
    layout.slot_of_token[f] = s;
    layout.slot_type[s] = vertex.properties[f].type;
    layout.slot_name[s] = vertex.properties[f].name;
  }
  return layout;
}

std::size_t FindVertex(const std::string& path, const PlyHeader& h) {
  for (std::size_t e = 0; e < h.elements.size(); ++e) {
    if (h.elements[e].name == "vertex") return e;
  }
  ThrowParse(path, "no 'element vertex' in the PLY header");
}

std::string HeaderText(const Scan& scan, const char* format) {
  return PlyHeaderText(scan.points.size(), !scan.intensity.empty(), !scan.times.empty(), format);
}

}  // namespace

std::string PlyHeaderText(std::size_t points, bool has_i, bool has_t, const char* format) {
  std::string s = std::string("ply\nformat ") + format + " 1.0\ncomment written by limo-calib\n";
  s += "element vertex " + std::to_string(points) + "\n";
  s += "property float x\nproperty float y\nproperty float z\n";
  if (has_i) s += "property float intensity\n";
  if (has_t) s += "property double t\n";
  s += "end_header\n";
  return s;
}

Scan ReadPly(const std::string& path,
             std::string_view bytes,
             const PointReadOptions& options,
             PointReadInfo* info) {
  const PlyHeader h = ParseHeader(path, bytes);
  const std::size_t v = FindVertex(path, h);
  const PlyElement& vertex = h.elements[v];
  RecordSize(path, vertex);  // rejects list properties
  std::vector<FieldDecl> decls;
  for (const PlyProperty& p : vertex.properties) decls.push_back({p.name, p.type});
  const FieldChoice choice = ChooseFields(path, decls, options);
  info->format = "ply " + h.format;
  std::size_t line = 0;
  const std::size_t offset = VertexOffset(path, bytes, h, v, &line);
  const std::size_t n = static_cast<std::size_t>(vertex.count);
  AsciiColumns ascii;
  Columns cols;
  if (h.format == "ascii") {
    ascii = ParseAsciiRows(path, bytes, offset, line, n, MakeAsciiLayout(vertex, choice));
    cols = ascii.View();
  } else {
    cols = BinaryColumns(path, bytes, offset, vertex, choice);
  }
  const int tf = choice.field[kTime];
  return AssembleScan(n, cols, tf >= 0 ? decls[tf].name : std::string(), options, info);
}

std::string EncodePly(const std::string& /*path*/, const Scan& scan, CloudFormat format) {
  std::string out;
  if (format == CloudFormat::kPlyAscii) {
    out = HeaderText(scan, "ascii");
    AppendAsciiRows(scan, &out);
  } else {
    out = HeaderText(scan, "binary_little_endian");
    AppendBinaryRecords(scan, &out);
  }
  return out;
}

}  // namespace limo::detail
