// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The YAML toolkit shared by the config, rig and result documents (yaml.hpp).

#include "io/yaml.hpp"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numeric>
#include <set>
#include <system_error>

#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/io/files.hpp"

namespace limo::detail {
namespace {

std::string ToChars(double v, int precision) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof(buf), v, std::chars_format::general, precision);
  return std::string(buf, r.ptr);
}

double FromChars(const std::string& s) {
  double v = 0.0;
  std::from_chars(s.data(), s.data() + s.size(), v);
  return v;
}

/// "60" -> "60.0", "1e-06" -> "1.0e-06": a float also for YAML 1.1 readers (PyYAML).
std::string AsYamlFloat(std::string s) {
  if (s.find('.') != std::string::npos) return s;
  const std::size_t e = s.find('e');
  return e == std::string::npos ? s + ".0" : s.insert(e, ".0");
}

/// Fewest significant digits (at most 17) whose value satisfies `reproduces`, in fixed notation
/// for magnitudes in [1e-4, 1e16).
template <class Pred>
std::string ShortestReal(double v, const Pred& reproduces) {
  if (std::isnan(v)) return ".nan";
  if (std::isinf(v)) return v > 0 ? ".inf" : "-.inf";
  int p = 1;
  while (p < 17 && !reproduces(FromChars(ToChars(v, p)))) ++p;
  std::string s = ToChars(v, p);
  const std::size_t e = s.find('e');
  if (e != std::string::npos) {
    const int exponent = std::stoi(s.substr(e + 1));
    if (exponent >= 0 && exponent < 16) s = ToChars(FromChars(s), exponent + 1);
  }
  return AsYamlFloat(s);
}

/// One character as it stands inside double quotes.
std::string Escaped(char ch) {
  const auto u = static_cast<unsigned char>(ch);
  if (ch == '"' || ch == '\\') return std::string("\\") + ch;
  if (ch == '\n') return "\\n";
  if (ch == '\t') return "\\t";
  if (u < 0x20 || u == 0x7f) return Format("\\x%02x", static_cast<unsigned>(u));
  return std::string(1, ch);
}

bool IsReservedWord(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  static const char* const kWords[] = {"y", "n", "yes", "no", "true", "false", "on", "off", "null"};
  return std::any_of(std::begin(kWords), std::end(kWords), [&](const char* w) { return s == w; });
}

std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  std::iota(row.begin(), row.end(), std::size_t{0});
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] != b[j - 1] ? 1 : 0)});
      diagonal = above;
    }
  }
  return row.back();
}

/// "; did you mean 'k'?" for a close name, else (or also, with `list_names`) the valid names.
std::string Suggestion(const std::string& key,
                       const std::vector<std::string>& names,
                       bool list_names) {
  const std::size_t limit = std::max<std::size_t>(2, key.size() / 3);
  std::string best;
  std::size_t best_distance = limit + 1;
  for (const auto& name : names) {
    const std::size_t d = EditDistance(key, name);
    if (d < best_distance) {
      best = name;
      best_distance = d;
    }
  }
  std::string list;
  for (const auto& name : names) list += (list.empty() ? "" : ", ") + name;
  const std::string expected = " (expected one of: " + list + ")";
  if (!best.empty()) return "; did you mean '" + best + "'?" + (list_names ? expected : "");
  return expected;
}

/// The C library's reason for the last failed file operation, if it left one.
std::string Reason() { return errno != 0 ? std::string(": ") + std::strerror(errno) : ""; }

}  // namespace

std::string FormatDouble(double v) {
  return ShortestReal(v, [v](double r) { return r == v; });
}

std::string FormatDegrees(double rad) {
  const auto exact = [rad](double deg) { return DegToRad(deg) == rad; };
  double deg = RadToDeg(rad);
  if (std::isfinite(deg) && !exact(deg)) {
    constexpr double kInf = std::numeric_limits<double>::infinity();
    for (const double dir : {kInf, -kInf}) {
      double c = deg;
      for (int i = 0; i < 4 && !exact(c); ++i) c = std::nextafter(c, dir);
      if (exact(c)) {
        deg = c;
        break;
      }
    }
  }
  return ShortestReal(deg, exact);
}

std::string Quote(const std::string& s) {
  std::string out = "\"";
  for (const char ch : s) out += Escaped(ch);
  return out + "\"";
}

std::string PlainOrQuoted(const std::string& s) {
  const auto word_char = [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  };
  const bool plain = !s.empty() &&
                     (std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_') &&
                     std::all_of(s.begin(), s.end(), word_char) && !IsReservedWord(s);
  return plain ? s : Quote(s);
}

void Writer::Block(const std::string& text) {
  std::size_t begin = 0;
  while (begin < text.size()) {
    const std::size_t end = std::min(text.find('\n', begin), text.size());
    Line(text.substr(begin, end - begin), "");
    begin = end + 1;
  }
}

void Writer::Line(const std::string& body, const std::string& comment) {
  constexpr std::size_t kCommentColumn = 22;
  std::string line(indent_, ' ');
  if (dash_) line.replace(indent_ - 2, 2, "- ");
  dash_ = false;
  line += body;
  if (!comment.empty()) {
    line.resize(std::max(line.size() + 2, kCommentColumn), ' ');
    line += "# " + comment;
  }
  out_ += line + "\n";
}

std::string AtLine(const YAML::Mark& mark) {
  return mark.is_null() ? "" : " at line " + std::to_string(mark.line + 1);
}

std::string Describe(const YAML::Node& node) {
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  if (node.IsScalar()) return "'" + node.Scalar() + "'";
  return "nothing";
}

Error WrongType(ErrorCode code,
                const std::string& path,
                const YAML::Mark& mark,
                const YAML::Node& node,
                const std::string& expected) {
  return Error(code,
               "wrong type for '" + path + "'" + AtLine(mark) + ": expected " + expected +
                   ", got " + Describe(node));
}

std::string Join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

Lookup Find(const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) return {};
  for (const auto& kv : map) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return {true, kv.second, kv.first.Mark()};
  }
  return {};
}

YAML::Node LoadYaml(const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::kParse, "malformed YAML" + AtLine(e.mark) + ": " + e.msg);
  }
}

void RejectUnknownKeys(const YAML::Node& map,
                       const std::string& path,
                       const std::vector<std::string>& names,
                       ErrorCode code,
                       bool list_names) {
  std::set<std::string> seen;
  for (const auto& kv : map) {
    const std::string key =
        kv.first.IsScalar() ? kv.first.Scalar() : "<" + Describe(kv.first) + ">";
    const std::string at = Join(path, key);
    if (std::find(names.begin(), names.end(), key) == names.end()) {
      throw Error(code,
                  "unknown key '" + at + "'" + AtLine(kv.first.Mark()) +
                      Suggestion(key, names, list_names));
    }
    if (!seen.insert(key).second) {
      throw Error(code, "duplicate key '" + at + "'" + AtLine(kv.first.Mark()));
    }
  }
}

std::string ReadText(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) {
    throw Error(ErrorCode::kIo, "cannot read '" + path + "': is a directory");
  }
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw Error(ErrorCode::kIo, "cannot open '" + path + "' for reading" + Reason());
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw Error(ErrorCode::kIo, "error while reading '" + path + "'");
  return text;
}

void WriteText(const std::string& path, const std::string& text) { WriteFileAtomic(path, text); }

}  // namespace limo::detail
