// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Converts any message between ROS 1 serialisation and ROS 2 CDR (XCDR1), driven by the message
// definitions the bags carry: a parser of ROS 1 / ROS 2 .msg definitions with their `MSG:`
// dependency sections, a walker that reads one encoding and writes the other field by field
// (bounds-checked, counts checked before allocating), the definition texts of the converted
// topics in the other dialect, and the ROS 1 md5sum of a definition (genmsg's algorithm, with an
// RFC 1321 MD5 of our own: no new dependency).

#include "limo/bag/transcode.hpp"

#include <algorithm>
#include <array>
#include <cctype>
#include <cstring>
#include <limits>
#include <map>
#include <sstream>
#include <utility>

#include "limo/core/error.hpp"

namespace limo::bag {

// ---------------------------------------------------------------------------------------------
// MD5 (RFC 1321).
// ---------------------------------------------------------------------------------------------

namespace {

class Md5 {
 public:
  void Update(const std::uint8_t* p, std::size_t n) {
    bytes_ += n;
    while (n > 0) {
      const std::size_t take = std::min(n, std::size_t{64} - fill_);
      std::memcpy(block_.data() + fill_, p, take);
      fill_ += take;
      p += take;
      n -= take;
      if (fill_ == 64) {
        Block(block_.data());
        fill_ = 0;
      }
    }
  }

  std::string HexDigest() {
    const std::uint64_t bits = bytes_ * 8u;
    static const std::uint8_t kPad[64] = {0x80};
    const std::size_t pad = fill_ < 56 ? 56 - fill_ : 120 - fill_;
    Update(kPad, pad);
    std::uint8_t len[8];
    for (int i = 0; i < 8; ++i) len[i] = static_cast<std::uint8_t>(bits >> (8 * i));
    Update(len, 8);
    static const char kHex[] = "0123456789abcdef";
    std::string out;
    for (std::uint32_t v : state_) {
      for (int i = 0; i < 4; ++i) {
        const auto b = static_cast<std::uint8_t>(v >> (8 * i));
        out += kHex[b >> 4];
        out += kHex[b & 15];
      }
    }
    return out;
  }

 private:
  static std::uint32_t Rotl(std::uint32_t x, int c) { return (x << c) | (x >> (32 - c)); }

  void Block(const std::uint8_t* p) {
    static const int kShift[64] = {7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22, 7, 12, 17, 22,
                                   5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20, 5, 9,  14, 20,
                                   4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23, 4, 11, 16, 23,
                                   6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21, 6, 10, 15, 21};
    static const std::uint32_t kK[64] = {
        0xd76aa478, 0xe8c7b756, 0x242070db, 0xc1bdceee, 0xf57c0faf, 0x4787c62a, 0xa8304613,
        0xfd469501, 0x698098d8, 0x8b44f7af, 0xffff5bb1, 0x895cd7be, 0x6b901122, 0xfd987193,
        0xa679438e, 0x49b40821, 0xf61e2562, 0xc040b340, 0x265e5a51, 0xe9b6c7aa, 0xd62f105d,
        0x02441453, 0xd8a1e681, 0xe7d3fbc8, 0x21e1cde6, 0xc33707d6, 0xf4d50d87, 0x455a14ed,
        0xa9e3e905, 0xfcefa3f8, 0x676f02d9, 0x8d2a4c8a, 0xfffa3942, 0x8771f681, 0x6d9d6122,
        0xfde5380c, 0xa4beea44, 0x4bdecfa9, 0xf6bb4b60, 0xbebfbc70, 0x289b7ec6, 0xeaa127fa,
        0xd4ef3085, 0x04881d05, 0xd9d4d039, 0xe6db99e5, 0x1fa27cf8, 0xc4ac5665, 0xf4292244,
        0x432aff97, 0xab9423a7, 0xfc93a039, 0x655b59c3, 0x8f0ccc92, 0xffeff47d, 0x85845dd1,
        0x6fa87e4f, 0xfe2ce6e0, 0xa3014314, 0x4e0811a1, 0xf7537e82, 0xbd3af235, 0x2ad7d2bb,
        0xeb86d391};
    std::uint32_t m[16];
    for (int i = 0; i < 16; ++i) {
      m[i] = static_cast<std::uint32_t>(p[4 * i]) | static_cast<std::uint32_t>(p[4 * i + 1]) << 8 |
             static_cast<std::uint32_t>(p[4 * i + 2]) << 16 |
             static_cast<std::uint32_t>(p[4 * i + 3]) << 24;
    }
    std::uint32_t a = state_[0], b = state_[1], c = state_[2], d = state_[3];
    for (int i = 0; i < 64; ++i) {
      std::uint32_t f;
      int g;
      if (i < 16) {
        f = (b & c) | (~b & d);
        g = i;
      } else if (i < 32) {
        f = (d & b) | (~d & c);
        g = (5 * i + 1) % 16;
      } else if (i < 48) {
        f = b ^ c ^ d;
        g = (3 * i + 5) % 16;
      } else {
        f = c ^ (b | ~d);
        g = (7 * i) % 16;
      }
      const std::uint32_t tmp = d;
      d = c;
      c = b;
      b = b + Rotl(a + f + kK[i] + m[g], kShift[i]);
      a = tmp;
    }
    state_[0] += a;
    state_[1] += b;
    state_[2] += c;
    state_[3] += d;
  }

  std::array<std::uint32_t, 4> state_ = {0x67452301, 0xefcdab89, 0x98badcfe, 0x10325476};
  std::array<std::uint8_t, 64> block_{};
  std::size_t fill_ = 0;
  std::uint64_t bytes_ = 0;
};

}  // namespace

std::string Md5Hex(const void* data, std::size_t size) {
  Md5 md5;
  md5.Update(static_cast<const std::uint8_t*>(data), size);
  return md5.HexDigest();
}

// ---------------------------------------------------------------------------------------------
// Type names.
// ---------------------------------------------------------------------------------------------

std::string Ros2TypeName(const std::string& ros1_type) {
  const std::size_t slash = ros1_type.find('/');
  if (slash == std::string::npos || ros1_type.find('/', slash + 1) != std::string::npos) {
    return ros1_type;
  }
  return ros1_type.substr(0, slash) + "/msg/" + ros1_type.substr(slash + 1);
}

std::string Ros1TypeName(const std::string& ros2_type) {
  const std::size_t a = ros2_type.find('/');
  if (a == std::string::npos) return ros2_type;
  const std::size_t b = ros2_type.find('/', a + 1);
  if (b == std::string::npos || ros2_type.find('/', b + 1) != std::string::npos) return ros2_type;
  if (ros2_type.compare(a + 1, b - a - 1, "msg") != 0) return ros2_type;
  return ros2_type.substr(0, a) + ros2_type.substr(b);
}

// ---------------------------------------------------------------------------------------------
// Definition parser.
// ---------------------------------------------------------------------------------------------

namespace {

constexpr int kMaxDepth = 64;
constexpr std::size_t kSaturated = std::numeric_limits<std::size_t>::max() / 4;
const std::string kSeparator(80, '=');

bool IsSpace(char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\v' || c == '\f'; }

std::string Trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && IsSpace(s[a])) ++a;
  while (b > a && IsSpace(s[b - 1])) --b;
  return s.substr(a, b - a);
}

bool IsIdentifier(const std::string& s) {
  if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
  return std::all_of(s.begin(), s.end(), [](char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_';
  });
}

std::size_t SatAdd(std::size_t a, std::size_t b) { return std::min(kSaturated, a + b); }
std::size_t SatMul(std::size_t a, std::size_t b) {
  if (a == 0 || b == 0) return 0;
  return a > kSaturated / b ? kSaturated : a * b;
}

struct PrimitiveInfo {
  const char* name;
  FieldKind kind;
  bool ros1;
  bool ros2;
};

constexpr PrimitiveInfo kPrimitives[] = {
    {"bool", FieldKind::kBool, true, true},
    {"byte", FieldKind::kInt8, true, false},   // ROS 1: int8 (deprecated alias)
    {"byte", FieldKind::kUint8, false, true},  // ROS 2: an octet
    {"char", FieldKind::kUint8, true, true},
    {"int8", FieldKind::kInt8, true, true},
    {"uint8", FieldKind::kUint8, true, true},
    {"int16", FieldKind::kInt16, true, true},
    {"uint16", FieldKind::kUint16, true, true},
    {"int32", FieldKind::kInt32, true, true},
    {"uint32", FieldKind::kUint32, true, true},
    {"int64", FieldKind::kInt64, true, true},
    {"uint64", FieldKind::kUint64, true, true},
    {"float32", FieldKind::kFloat32, true, true},
    {"float64", FieldKind::kFloat64, true, true},
    {"string", FieldKind::kString, true, true},
    {"time", FieldKind::kTime, true, false},
    {"duration", FieldKind::kDuration, true, false},
};

bool FindPrimitive(const std::string& name, Dialect d, FieldKind* kind) {
  for (const PrimitiveInfo& p : kPrimitives) {
    if (name == p.name && (d == Dialect::kRos1 ? p.ros1 : p.ros2)) {
      *kind = p.kind;
      return true;
    }
  }
  return false;
}

/// Bytes of one element of a primitive kind (time and duration: 8); 0 for strings and messages.
std::size_t PrimitiveSize(FieldKind k) {
  switch (k) {
    case FieldKind::kBool:
    case FieldKind::kInt8:
    case FieldKind::kUint8:
      return 1;
    case FieldKind::kInt16:
    case FieldKind::kUint16:
      return 2;
    case FieldKind::kInt32:
    case FieldKind::kUint32:
    case FieldKind::kFloat32:
      return 4;
    case FieldKind::kInt64:
    case FieldKind::kUint64:
    case FieldKind::kFloat64:
    case FieldKind::kTime:
    case FieldKind::kDuration:
      return 8;
    default:
      return 0;
  }
}

std::string PackageOf(const std::string& type) {
  const std::size_t slash = type.find('/');
  return slash == std::string::npos ? std::string() : type.substr(0, slash);
}

std::string ShortName(const std::string& type) {
  const std::size_t slash = type.rfind('/');
  return slash == std::string::npos ? type : type.substr(slash + 1);
}

struct Line {
  int number;  // 1-based, in the whole text
  std::string text;
};

struct Section {
  std::string name;  // "pkg/Type"
  std::vector<Line> lines;
};

class DefinitionParser {
 public:
  DefinitionParser(const std::string& type, const std::string& text, Dialect dialect)
      : top_(Ros1TypeName(Trim(type))), dialect_(dialect) {
    Split(text);
  }

  MessageSchema Parse() {
    if (top_.empty()) Fail(0, "", "the message type has no name");
    MessageSchema schema;
    schema.dialect = dialect_;
    schema.types.push_back(ParseSection(sections_.front(), top_));
    index_[top_] = 0;
    std::vector<std::string> unknown;
    for (std::size_t i = 0; i < schema.types.size(); ++i) {
      for (std::size_t f = 0; f < schema.types[i].fields.size(); ++f) {
        if (schema.types[i].fields[f].kind != FieldKind::kMessage) continue;
        const std::string want = schema.types[i].fields[f].type;
        const int at = Resolve(want, PackageOf(schema.types[i].name), &schema, &unknown);
        schema.types[i].fields[f].message = at;
        if (at >= 0) schema.types[i].fields[f].type = schema.types[at].name;
      }
    }
    if (!unknown.empty()) {
      std::string list;
      for (const std::string& u : unknown) list += (list.empty() ? "" : ", ") + u;
      throw Error(ErrorCode::kParse,
                  "message definition of " + top_ + ": unknown nested type" +
                      (unknown.size() > 1 ? "s " : " ") + list +
                      " (the definition has no 'MSG: " + unknown.front() + "' section)");
    }
    for (MessageType& t : schema.types) t.role = RoleOf(t, schema);
    std::vector<int> state(schema.types.size(), 0);  // 0 new, 1 on the stack, 2 done
    std::vector<std::string> stack;
    Visit(&schema, 0, &state, &stack);
    return schema;
  }

 private:
  [[noreturn]] void Fail(int line, const std::string& text, const std::string& what) const {
    std::string msg = "message definition of " + top_;
    if (line > 0) msg += ", line " + std::to_string(line);
    if (!text.empty()) msg += " ('" + Trim(text).substr(0, 120) + "')";
    throw Error(ErrorCode::kParse, msg + ": " + what);
  }

  void Split(const std::string& text) {
    sections_.push_back(Section{top_, {}});
    std::size_t pos = 0;
    int number = 0;
    bool expect_msg = false;
    while (pos <= text.size()) {
      std::size_t end = text.find('\n', pos);
      if (end == std::string::npos) end = text.size();
      std::string line = text.substr(pos, end - pos);
      ++number;
      pos = end + 1;
      const std::string t = Trim(line);
      if (t.size() >= 3 && t.find_first_not_of('=') == std::string::npos) {
        expect_msg = true;
        continue;
      }
      if (expect_msg) {
        if (t.empty()) continue;
        if (t.compare(0, 4, "MSG:") != 0) {
          Fail(number, line, "a line of '=' must be followed by 'MSG: pkg/Type'");
        }
        const std::string name = Ros1TypeName(Trim(t.substr(4)));
        const std::size_t slash = name.find('/');
        if (!IsIdentifier(name.substr(0, slash)) ||
            (slash != std::string::npos && !IsIdentifier(name.substr(slash + 1)))) {
          Fail(number, line, "'MSG:' must name a type as pkg/Type");
        }
        sections_.push_back(Section{name, {}});
        expect_msg = false;
        continue;
      }
      sections_.back().lines.push_back(Line{number, std::move(line)});
    }
    // A line of '=' that ends the text (no MSG: after it) is ignored.
    for (std::size_t i = 1; i < sections_.size(); ++i) {
      section_index_.emplace(sections_[i].name, i);  // the first of duplicates wins
    }
  }

  // Parses `tok` (a field's type as written) into `f`; a bare type name stays bare (Resolve
  // finds it in the package of the type that uses it).
  void ParseType(const std::string& tok, const Line& l, MessageField* f) const {
    std::string base = tok;
    const std::size_t open = tok.find('[');
    if (open != std::string::npos) {
      if (tok.back() != ']') Fail(l.number, l.text, "'" + tok + "' is not a valid array type");
      base = tok.substr(0, open);
      std::string inside = tok.substr(open + 1, tok.size() - open - 2);
      if (inside.empty()) {
        f->array = ArrayKind::kUnbounded;
      } else {
        f->array = ArrayKind::kFixed;
        if (inside.compare(0, 2, "<=") == 0) {
          if (dialect_ == Dialect::kRos1) {
            Fail(l.number, l.text, "bounded arrays ('[<=N]') are not ROS 1 syntax");
          }
          f->array = ArrayKind::kBounded;
          inside = inside.substr(2);
        }
        f->array_size = Number(inside, l);
      }
    }
    if (base.compare(0, 7, "wstring") == 0) {
      Fail(l.number, l.text, "wstring (UTF-16 text) fields are not supported");
    }
    if (base.compare(0, 8, "string<=") == 0 && dialect_ == Dialect::kRos2) {
      f->string_bound = Number(base.substr(8), l);
      base = "string";
    }
    if (FindPrimitive(base, dialect_, &f->kind)) {
      f->type = base;
      return;
    }
    f->kind = FieldKind::kMessage;
    std::vector<std::string> parts;
    std::size_t a = 0;
    while (true) {
      const std::size_t b = base.find('/', a);
      parts.push_back(base.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    if (parts.size() == 3 && parts[1] == "msg") parts.erase(parts.begin() + 1);
    if (parts.size() > 2 || !std::all_of(parts.begin(), parts.end(), IsIdentifier)) {
      Fail(l.number, l.text, "'" + base + "' is not a valid type name");
    }
    if (parts.size() == 2) {
      f->type = parts[0] + "/" + parts[1];
    } else if (dialect_ == Dialect::kRos1 && base == "Header") {
      f->type = "std_msgs/Header";
    } else {
      f->type = base;  // bare: resolved in `package` by Resolve
    }
  }

  std::uint32_t Number(const std::string& s, const Line& l) const {
    if (s.empty() || s.size() > 10 || s.find_first_not_of("0123456789") != std::string::npos) {
      Fail(l.number, l.text, "'" + s + "' is not a valid array size or bound");
    }
    const unsigned long long v = std::stoull(s);
    if (v > std::numeric_limits<std::uint32_t>::max()) {
      Fail(l.number, l.text, "the size " + s + " is too large");
    }
    return static_cast<std::uint32_t>(v);
  }

  MessageType ParseSection(const Section& s, const std::string& name) const {
    MessageType t;
    t.name = name;
    for (const Line& l : s.lines) {
      const std::string& x = l.text;
      std::size_t i = 0;
      while (i < x.size() && IsSpace(x[i])) ++i;
      if (i == x.size() || x[i] == '#') continue;
      std::size_t j = i;
      while (j < x.size() && !IsSpace(x[j]) && x[j] != '#') ++j;
      const std::string type_tok = x.substr(i, j - i);
      while (j < x.size() && IsSpace(x[j])) ++j;
      std::size_t k = j;
      while (k < x.size() && !IsSpace(x[k]) && x[k] != '=' && x[k] != '#') ++k;
      const std::string name_tok = x.substr(j, k - j);
      if (name_tok.empty()) Fail(l.number, x, "a field or constant with no name");
      if (!IsIdentifier(name_tok)) Fail(l.number, x, "'" + name_tok + "' is not a valid name");
      while (k < x.size() && IsSpace(x[k])) ++k;
      if (k < x.size() && x[k] == '=') {
        MessageConstant c;
        c.type = type_tok;
        c.name = name_tok;
        if (type_tok.compare(0, 6, "string") == 0) {
          c.value = Trim(x.substr(k + 1));  // everything after '=', '#' and '=' included
        } else {
          const std::size_t hash = x.find('#', k + 1);
          c.value = Trim(x.substr(k + 1, hash == std::string::npos ? hash : hash - k - 1));
        }
        FieldKind kind;
        const std::string base =
            dialect_ == Dialect::kRos2 && type_tok.compare(0, 8, "string<=") == 0
                ? std::string("string")
                : type_tok;
        if (!FindPrimitive(base, dialect_, &kind) || kind == FieldKind::kTime ||
            kind == FieldKind::kDuration) {
          Fail(l.number, x, "a constant must be of a primitive type, not '" + type_tok + "'");
        }
        if (c.value.empty() && base != "string") {
          Fail(l.number, x, "the constant " + name_tok + " has no value");
        }
        t.constants.push_back(std::move(c));
        continue;
      }
      if (k < x.size() && x[k] != '#' && dialect_ == Dialect::kRos1) {
        Fail(l.number,
             x,
             "unexpected '" + Trim(x.substr(k)) +
                 "' after the field name (ROS 1 fields have no default values)");
      }
      MessageField f;
      f.name = name_tok;
      ParseType(type_tok, l, &f);
      t.fields.push_back(std::move(f));
    }
    return t;
  }

  // The index of type `name` (bare: in `package`) in the schema, parsing its section on first
  // use; -1 (and the name added to `unknown`) if there is none.
  int Resolve(const std::string& name,
              const std::string& package,
              MessageSchema* schema,
              std::vector<std::string>* unknown) {
    const bool bare = name.find('/') == std::string::npos;
    const std::string want = bare && !package.empty() ? package + "/" + name : name;
    auto known = index_.find(want);
    if (known != index_.end()) return known->second;
    const Section* section = nullptr;
    auto s = section_index_.find(want);
    if (s != section_index_.end()) {
      section = &sections_[s->second];
    } else if (bare) {
      // A bare name of another package (ROS 2 `Header`, a dependency's own bare names as
      // rosbag2 copies them): the one section of that short name.
      const std::string& short_name = name;
      const Section* unique = nullptr;
      int matches = 0;
      for (std::size_t i = 1; i < sections_.size(); ++i) {
        if (ShortName(sections_[i].name) == short_name) {
          if (unique == nullptr || unique->name != sections_[i].name) ++matches;
          unique = &sections_[i];
        }
      }
      if (matches == 1) section = unique;
    }
    static const Section kRos1Header{
        "std_msgs/Header", {{0, "uint32 seq"}, {0, "time stamp"}, {0, "string frame_id"}}};
    static const Section kRos2Time{"builtin_interfaces/Time",
                                   {{0, "int32 sec"}, {0, "uint32 nanosec"}}};
    static const Section kRos2Duration{"builtin_interfaces/Duration",
                                       {{0, "int32 sec"}, {0, "uint32 nanosec"}}};
    if (section == nullptr) {
      if (dialect_ == Dialect::kRos1 && want == "std_msgs/Header") {
        section = &kRos1Header;
      } else if (dialect_ == Dialect::kRos2 && want == "builtin_interfaces/Time") {
        section = &kRos2Time;
      } else if (dialect_ == Dialect::kRos2 && want == "builtin_interfaces/Duration") {
        section = &kRos2Duration;
      }
    }
    if (section == nullptr) {
      if (std::find(unknown->begin(), unknown->end(), want) == unknown->end()) {
        unknown->push_back(want);
      }
      return -1;
    }
    auto again = index_.find(section->name);
    if (again != index_.end()) {
      index_[want] = again->second;
      return again->second;
    }
    const int at = static_cast<int>(schema->types.size());
    schema->types.push_back(ParseSection(*section, section->name));
    index_[section->name] = at;
    index_[want] = at;
    return at;
  }

  static bool Plain(const MessageField& f, FieldKind kind) {
    return f.kind == kind && f.array == ArrayKind::kNone;
  }

  TypeRole RoleOf(const MessageType& t, const MessageSchema& s) const {
    const auto& f = t.fields;
    if (dialect_ == Dialect::kRos1) {
      if (t.name == "std_msgs/Header" && f.size() == 3 && Plain(f[0], FieldKind::kUint32) &&
          Plain(f[1], FieldKind::kTime) && Plain(f[2], FieldKind::kString)) {
        return TypeRole::kRos1Header;
      }
      return TypeRole::kPlain;
    }
    if ((t.name == "builtin_interfaces/Time" || t.name == "builtin_interfaces/Duration") &&
        f.size() == 2 && Plain(f[0], FieldKind::kInt32) && Plain(f[1], FieldKind::kUint32)) {
      return TypeRole::kRos2Time;
    }
    if (t.name == "std_msgs/Header" && f.size() == 2 && Plain(f[0], FieldKind::kMessage) &&
        f[0].message >= 0 && s.types[f[0].message].name == "builtin_interfaces/Time" &&
        Plain(f[1], FieldKind::kString)) {
      return TypeRole::kRos2Header;
    }
    return TypeRole::kPlain;
  }

  // Depth-first: rejects a type that contains itself and nesting deeper than kMaxDepth; sets
  // min_size after the nested types'.
  void Visit(MessageSchema* s, int t, std::vector<int>* state, std::vector<std::string>* stack) {
    stack->push_back(s->types[t].name);
    if (static_cast<int>(stack->size()) > kMaxDepth) {
      Fail(0, "", "message types nested deeper than " + std::to_string(kMaxDepth) + " levels");
    }
    (*state)[t] = 1;
    std::size_t size = 0;
    for (const MessageField& f : s->types[t].fields) {
      std::size_t element = PrimitiveSize(f.kind);
      if (f.kind == FieldKind::kString) element = 4;
      if (f.kind == FieldKind::kMessage) {
        if ((*state)[f.message] == 1) {
          std::string path;
          for (const std::string& n : *stack) path += n + " -> ";
          Fail(0,
               "",
               "the type " + s->types[f.message].name + " contains itself (" + path +
                   s->types[f.message].name + ")");
        }
        if ((*state)[f.message] == 0) Visit(s, f.message, state, stack);
        element = s->types[f.message].min_size;
      }
      switch (f.array) {
        case ArrayKind::kNone:
          size = SatAdd(size, element);
          break;
        case ArrayKind::kFixed:
          size = SatAdd(size, SatMul(element, f.array_size));
          break;
        default:
          size = SatAdd(size, 4);
      }
    }
    if (s->types[t].fields.empty() && dialect_ == Dialect::kRos2) size = 1;
    s->types[t].min_size = size;
    (*state)[t] = 2;
    stack->pop_back();
  }

  std::string top_;
  Dialect dialect_;
  std::vector<Section> sections_;
  std::map<std::string, std::size_t> section_index_;
  std::map<std::string, int> index_;
};

}  // namespace

MessageSchema ParseMessageDefinition(const std::string& type,
                                     const std::string& text,
                                     Dialect dialect) {
  return DefinitionParser(type, text, dialect).Parse();
}

// ---------------------------------------------------------------------------------------------
// Transcoding.
// ---------------------------------------------------------------------------------------------

namespace {

/// Elements of a type of no bytes (an empty ROS 1 message) a message may hold in all: their
/// count is not bounded by the bytes that remain.
constexpr std::size_t kMaxEmptyElements = std::size_t{1} << 20;

struct Where {
  const std::string* top = nullptr;
  const std::string* type = nullptr;
  const std::string* field = nullptr;
  std::size_t empty_elements = 0;

  std::string Describe() const {
    std::string s = *top;
    if (type != nullptr && field != nullptr) s += ", field " + *type + "." + *field;
    return s;
  }
  [[noreturn]] void Fail(const std::string& what) const {
    throw Error(ErrorCode::kParse, Describe() + ": " + what);
  }
};

/// Bounds-checked reader: ROS 1 (origin 0, no alignment) or CDR (alignment from `origin`, the
/// byte after the encapsulation header; big-endian input swapped).
class Reader {
 public:
  Reader(const std::uint8_t* data, std::size_t size, bool cdr, bool swap, const Where* where)
      : data_(data), size_(size), pos_(cdr ? 4 : 0), cdr_(cdr), swap_(swap), where_(where) {}

  void Align(std::size_t a) {
    if (!cdr_ || a <= 1) return;
    const std::size_t pad = (a - (pos_ - 4) % a) % a;
    Need(pad);
    pos_ += pad;
  }
  const std::uint8_t* Take(std::size_t n) {
    Need(n);
    const std::uint8_t* p = data_ + pos_;
    pos_ += n;
    return p;
  }
  std::uint32_t U32() {
    const std::uint8_t* p = Take(4);
    std::uint32_t v;
    if (swap_) {
      v = static_cast<std::uint32_t>(p[0]) << 24 | static_cast<std::uint32_t>(p[1]) << 16 |
          static_cast<std::uint32_t>(p[2]) << 8 | p[3];
    } else {
      std::memcpy(&v, p, 4);
    }
    return v;
  }
  std::size_t remaining() const { return size_ - pos_; }
  std::size_t offset() const { return pos_; }
  bool swap() const { return swap_; }
  bool cdr() const { return cdr_; }

 private:
  void Need(std::size_t n) const {
    if (n > size_ - pos_) {
      where_->Fail("message truncated: needs " + std::to_string(n) + " bytes at offset " +
                   std::to_string(pos_) + " of " + std::to_string(size_));
    }
  }
  const std::uint8_t* data_;
  std::size_t size_;
  std::size_t pos_;
  bool cdr_;
  bool swap_;
  const Where* where_;
};

/// Little-endian writer: ROS 1 (no alignment) or CDR (after the 4-byte encapsulation header).
class Writer {
 public:
  Writer(bool cdr, std::size_t reserve) : cdr_(cdr) {
    out_.reserve(reserve);
    if (cdr_) out_ = {0x00, 0x01, 0x00, 0x00};
  }
  void Align(std::size_t a) {
    if (!cdr_ || a <= 1) return;
    const std::size_t pad = (a - (out_.size() - 4) % a) % a;
    out_.insert(out_.end(), pad, 0);
  }
  void Put(const std::uint8_t* p, std::size_t n) { out_.insert(out_.end(), p, p + n); }
  // n elements of `unit` bytes, byte-swapped if `swap`.
  void PutElements(const std::uint8_t* p, std::size_t n, std::size_t unit, bool swap) {
    if (!swap || unit == 1) {
      Put(p, n * unit);
      return;
    }
    const std::size_t at = out_.size();
    out_.resize(at + n * unit);
    std::uint8_t* q = out_.data() + at;
    for (std::size_t i = 0; i < n; ++i, p += unit, q += unit) {
      for (std::size_t b = 0; b < unit; ++b) q[b] = p[unit - 1 - b];
    }
  }
  void U32(std::uint32_t v) {
    std::uint8_t b[4];
    std::memcpy(b, &v, 4);  // x86-64 and aarch64 are little-endian
    Put(b, 4);
  }
  void Byte(std::uint8_t v) { out_.push_back(v); }
  std::vector<std::uint8_t> Take() { return std::move(out_); }

 private:
  bool cdr_;
  std::vector<std::uint8_t> out_;
};

class Transcoder {
 public:
  Transcoder(const MessageSchema& s, Reader* in, Writer* out, Where* where)
      : s_(s), in_(*in), out_(*out), where_(*where), to_cdr_(s.dialect == Dialect::kRos1) {}

  void Type(int index) {
    const MessageType& t = s_.types[index];
    if (t.fields.empty()) {
      // ROS 2 gives an empty struct one uint8 member (rosidl's
      // structure_needs_at_least_one_member); ROS 1 has nothing.
      where_.type = &t.name;
      if (to_cdr_) {
        out_.Byte(0);
      } else {
        in_.Take(1);
      }
      return;
    }
    std::size_t first = 0;
    if (t.role == TypeRole::kRos1Header) {
      where_.type = &t.name;
      where_.field = &t.fields[0].name;
      in_.Take(4);  // seq: ROS 2 has none
      first = 1;
    } else if (t.role == TypeRole::kRos2Header) {
      out_.U32(0);  // seq
    }
    for (std::size_t i = first; i < t.fields.size(); ++i) Field(t, t.fields[i]);
  }

 private:
  void Field(const MessageType& t, const MessageField& f) {
    where_.type = &t.name;
    where_.field = &f.name;
    std::size_t count = 1;
    if (f.array == ArrayKind::kFixed) {
      count = f.array_size;
    } else if (f.array != ArrayKind::kNone) {
      in_.Align(4);
      count = in_.U32();
      out_.Align(4);
      out_.U32(static_cast<std::uint32_t>(count));
    }
    const std::size_t size = PrimitiveSize(f.kind);
    if (f.array != ArrayKind::kNone) {
      std::size_t element = size;
      if (f.kind == FieldKind::kString) element = 4;
      if (f.kind == FieldKind::kMessage) element = s_.types[f.message].min_size;
      if (element == 0) {
        where_.empty_elements += count;
        if (where_.empty_elements > kMaxEmptyElements) {
          where_.Fail("more than " + std::to_string(kMaxEmptyElements) +
                      " elements of a message type with no data");
        }
      } else if (count > in_.remaining() / element) {
        where_.Fail("message corrupt: an array of " + std::to_string(count) +
                    " elements at offset " + std::to_string(in_.offset()) + " needs at least " +
                    std::to_string(element) + " bytes each but only " +
                    std::to_string(in_.remaining()) + " bytes follow");
      }
    }
    if (size > 0) {
      if (count == 0) return;  // no alignment for an empty array (as Fast-CDR writes it)
      const bool pairs = f.kind == FieldKind::kTime || f.kind == FieldKind::kDuration;
      const std::size_t unit = pairs ? 4 : size;
      const std::size_t n = pairs ? 2 * count : count;
      in_.Align(unit);
      const std::uint8_t* p = in_.Take(n * unit);
      out_.Align(unit);
      out_.PutElements(p, n, unit, in_.swap());
      return;
    }
    if (f.kind == FieldKind::kString) {
      for (std::size_t i = 0; i < count; ++i) String();
      return;
    }
    for (std::size_t i = 0; i < count; ++i) {
      Type(f.message);
      where_.type = &t.name;
      where_.field = &f.name;
    }
  }

  void String() {
    in_.Align(4);
    const std::size_t at = in_.offset();
    std::size_t n = in_.U32();
    if (n > in_.remaining()) {
      where_.Fail("message corrupt: a string at offset " + std::to_string(at) + " claims " +
                  std::to_string(n) + " bytes but only " + std::to_string(in_.remaining()) +
                  " follow");
    }
    const std::uint8_t* p = in_.Take(n);
    if (to_cdr_) {
      if (n >= std::numeric_limits<std::uint32_t>::max()) where_.Fail("a string too long for CDR");
      out_.Align(4);
      out_.U32(static_cast<std::uint32_t>(n + 1));
      out_.Put(p, n);
      out_.Byte(0);
    } else {
      if (n > 0 && p[n - 1] == 0) --n;  // CDR counts the terminating NUL
      out_.U32(static_cast<std::uint32_t>(n));
      out_.Put(p, n);
    }
  }

  const MessageSchema& s_;
  Reader& in_;
  Writer& out_;
  Where& where_;
  bool to_cdr_;
};

void RequireDialect(const MessageSchema& s, Dialect d, const char* function) {
  if (s.types.empty()) {
    throw Error(ErrorCode::kInvalidInput, std::string(function) + ": an empty message schema");
  }
  if (s.dialect != d) {
    throw Error(ErrorCode::kInvalidInput,
                std::string(function) + ": the schema of " + s.root().name + " is a " +
                    (s.dialect == Dialect::kRos1 ? "ROS 1" : "ROS 2") + " definition, not a " +
                    (d == Dialect::kRos1 ? "ROS 1" : "ROS 2") + " one");
  }
}

}  // namespace

std::vector<std::uint8_t> Ros1ToCdr(const MessageSchema& ros1,
                                    const std::uint8_t* data,
                                    std::size_t size) {
  RequireDialect(ros1, Dialect::kRos1, "Ros1ToCdr");
  Where where;
  where.top = &ros1.root().name;
  Reader in(data, size, /*cdr=*/false, /*swap=*/false, &where);
  Writer out(/*cdr=*/true, size + size / 8 + 64);
  Transcoder(ros1, &in, &out, &where).Type(0);
  if (in.remaining() != 0) {
    where.field = nullptr;
    where.Fail(std::to_string(in.remaining()) +
               " bytes left over after the last field: the message does not match its "
               "definition");
  }
  return out.Take();
}

std::vector<std::uint8_t> CdrToRos1(const MessageSchema& ros2,
                                    const std::uint8_t* data,
                                    std::size_t size) {
  RequireDialect(ros2, Dialect::kRos2, "CdrToRos1");
  Where where;
  where.top = &ros2.root().name;
  if (size < 4) where.Fail("a CDR message of " + std::to_string(size) + " bytes has no header");
  const std::uint8_t kind = data[1];
  if (data[0] != 0 || kind > 0x0b) {
    where.Fail("not a CDR message (encapsulation " + std::to_string(data[0]) + " " +
               std::to_string(kind) + ")");
  }
  if (kind == 0x02 || kind == 0x03) {
    where.Fail("parameter-list CDR (PL_CDR) messages are not supported, only plain CDR");
  }
  if (kind >= 0x06) {
    where.Fail("XCDR2 (CDR version 2) messages are not supported, only XCDR1 (plain CDR)");
  }
  if (kind > 0x01) where.Fail("unknown CDR encapsulation kind " + std::to_string(kind));
  Reader in(data, size, /*cdr=*/true, /*swap=*/kind == 0x00, &where);
  Writer out(/*cdr=*/false, size + 64);
  Transcoder(ros2, &in, &out, &where).Type(0);
  const std::size_t left = in.remaining();
  if (left != 0) {
    const std::uint8_t* tail = data + in.offset();
    const bool zeros = std::all_of(tail, tail + left, [](std::uint8_t b) { return b == 0; });
    const bool padding = (left <= 3 && zeros && (size - 4) % 4 == 0) || left == (data[3] & 3u);
    if (!padding) {
      where.field = nullptr;
      where.Fail(std::to_string(left) +
                 " bytes left over after the last field: the message does not match its "
                 "definition");
    }
  }
  return out.Take();
}

// ---------------------------------------------------------------------------------------------
// Definition texts and the ROS 1 md5sum.
// ---------------------------------------------------------------------------------------------

namespace {

std::string ArraySuffix(const MessageField& f, bool bounds) {
  switch (f.array) {
    case ArrayKind::kFixed:
      return "[" + std::to_string(f.array_size) + "]";
    case ArrayKind::kUnbounded:
      return "[]";
    case ArrayKind::kBounded:
      return bounds ? "[<=" + std::to_string(f.array_size) + "]" : "[]";
    default:
      return "";
  }
}

// The nested types of `root` breadth first in the order first used, as rosbag2 lists them;
// `skip` says which are written inline (not as a section).
template <class Skip>
std::vector<int> Dependencies(const MessageSchema& s, Skip skip) {
  std::vector<int> order;
  std::vector<bool> seen(s.types.size(), false);
  seen[0] = true;
  std::vector<int> queue = {0};
  for (std::size_t q = 0; q < queue.size(); ++q) {
    for (const MessageField& f : s.types[queue[q]].fields) {
      if (f.kind != FieldKind::kMessage || seen[f.message]) continue;
      seen[f.message] = true;
      queue.push_back(f.message);
      if (!skip(s.types[f.message])) order.push_back(f.message);
    }
  }
  return order;
}

std::string Joined(const std::vector<std::pair<std::string, std::string>>& sections) {
  std::string out = sections.front().second;
  for (std::size_t i = 1; i < sections.size(); ++i) {
    out += kSeparator + "\nMSG: " + sections[i].first + "\n" + sections[i].second;
  }
  return out;
}

std::string Unquoted(const std::string& v) {
  if (v.size() >= 2 && (v.front() == '"' || v.front() == '\'') && v.back() == v.front()) {
    return v.substr(1, v.size() - 2);
  }
  return v;
}

std::string Ros2Body(const MessageSchema& s, const MessageType& t) {
  std::string out;
  for (const MessageConstant& c : t.constants) out += c.type + " " + c.name + "=" + c.value + "\n";
  const std::size_t first = t.role == TypeRole::kRos1Header ? 1 : 0;
  for (std::size_t i = first; i < t.fields.size(); ++i) {
    const MessageField& f = t.fields[i];
    std::string base = f.type;
    if (f.kind == FieldKind::kTime) base = "builtin_interfaces/Time";
    if (f.kind == FieldKind::kDuration) base = "builtin_interfaces/Duration";
    if (f.kind == FieldKind::kMessage) base = s.types[f.message].name;
    out += base + ArraySuffix(f, true) + " " + f.name + "\n";
  }
  return out;
}

std::string Ros1Body(const MessageSchema& s, const MessageType& t) {
  if (t.role == TypeRole::kRos2Header) return "uint32 seq\ntime stamp\nstring frame_id\n";
  std::string out;
  for (const MessageConstant& c : t.constants) {
    const bool text = c.type.compare(0, 6, "string") == 0;  // string or string<=N
    out += (text ? std::string("string") : c.type) + " " + c.name + "=" +
           (text ? Unquoted(c.value) : c.value) + "\n";
  }
  for (const MessageField& f : t.fields) {
    std::string base = f.type;
    if (f.kind == FieldKind::kMessage) {
      const MessageType& n = s.types[f.message];
      if (n.role == TypeRole::kRos2Time) {
        base = n.name == "builtin_interfaces/Time" ? "time" : "duration";
      } else if (n.role == TypeRole::kRos2Header) {
        base = "Header";
      } else {
        base = n.name;
      }
    }
    out += base + ArraySuffix(f, false) + " " + f.name + "\n";
  }
  return out;
}

std::string Md5Of(const MessageSchema& s, int t, std::vector<std::string>* memo) {
  if (!(*memo)[t].empty()) return (*memo)[t];
  const MessageType& type = s.types[t];
  std::string text;
  for (const MessageConstant& c : type.constants) {
    text += c.type + " " + c.name + "=" + c.value + "\n";
  }
  for (const MessageField& f : type.fields) {
    if (f.kind == FieldKind::kMessage) {
      text += Md5Of(s, f.message, memo) + " " + f.name + "\n";
    } else {
      text += f.type + ArraySuffix(f, false) + " " + f.name + "\n";
    }
  }
  text = Trim(text.substr(0, text.empty() ? 0 : text.size() - 1));
  (*memo)[t] = Md5Hex(text.data(), text.size());
  return (*memo)[t];
}

}  // namespace

std::string Ros2DefinitionFromRos1(const std::string& ros1_type, const std::string& ros1_text) {
  const MessageSchema s = ParseMessageDefinition(ros1_type, ros1_text, Dialect::kRos1);
  std::vector<std::pair<std::string, std::string>> sections;
  sections.emplace_back(s.root().name, Ros2Body(s, s.root()));
  // Sections in first-use order, with builtin_interfaces/Time and Duration where `time` and
  // `duration` fields (the ROS 1 header's stamp included) first appear.
  std::vector<bool> seen(s.types.size(), false);
  bool time_done = false, duration_done = false;
  seen[0] = true;
  std::vector<int> queue = {0};
  for (std::size_t q = 0; q < queue.size(); ++q) {
    const MessageType& t = s.types[queue[q]];
    for (const MessageField& f : t.fields) {
      if (f.kind == FieldKind::kTime && !time_done) {
        time_done = true;
        sections.emplace_back("builtin_interfaces/Time", "int32 sec\nuint32 nanosec\n");
      }
      if (f.kind == FieldKind::kDuration && !duration_done) {
        duration_done = true;
        sections.emplace_back("builtin_interfaces/Duration", "int32 sec\nuint32 nanosec\n");
      }
      if (f.kind != FieldKind::kMessage || seen[f.message]) continue;
      seen[f.message] = true;
      queue.push_back(f.message);
      sections.emplace_back(s.types[f.message].name, Ros2Body(s, s.types[f.message]));
    }
  }
  return Joined(sections);
}

std::string Ros1DefinitionFromRos2(const std::string& ros2_type, const std::string& ros2_text) {
  const MessageSchema s = ParseMessageDefinition(ros2_type, ros2_text, Dialect::kRos2);
  std::vector<std::pair<std::string, std::string>> sections;
  sections.emplace_back(s.root().name, Ros1Body(s, s.root()));
  for (int t :
       Dependencies(s, [](const MessageType& t) { return t.role == TypeRole::kRos2Time; })) {
    sections.emplace_back(s.types[t].name, Ros1Body(s, s.types[t]));
  }
  return Joined(sections);
}

std::string Ros1Md5Sum(const MessageSchema& ros1) {
  RequireDialect(ros1, Dialect::kRos1, "Ros1Md5Sum");
  std::vector<std::string> memo(ros1.types.size());
  return Md5Of(ros1, 0, &memo);
}

std::string Ros1Md5Sum(const std::string& ros1_type, const std::string& ros1_text) {
  return Ros1Md5Sum(ParseMessageDefinition(ros1_type, ros1_text, Dialect::kRos1));
}

}  // namespace limo::bag
