// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/io/rig_yaml.hpp"
#include "limo/io/config_yaml.hpp"
#include "limo/io/result_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <limits>
#include <numeric>
#include <set>
#include <string>
#include <system_error>
#include <type_traits>
#include <utility>
#include <vector>

#include "io/internal.hpp"
#include "limo/core/error.hpp"
#include "limo/core/result.hpp"

namespace limo {
namespace {

// ---------------------------------------------------------------------------------------------
// Field tables: the single description of the config YAML. Dump, Parse and the key check all
// walk these; defaults come only from the structs' initialisers. To add a field, add one line.
// ---------------------------------------------------------------------------------------------

template <class S, class T>
using IfIs = std::enable_if_t<std::is_same_v<std::remove_const_t<S>, T>>;

template <class V, class S>
IfIs<S, InputConfig> Fields(V& v, S& c) {
  v("start_s", c.start_s);
  v("duration_s", c.duration_s);
  v("max_points", c.max_points);
  v("max_uncovered_fraction", c.max_uncovered_fraction);
}

template <class V, class S>
IfIs<S, CropBox> Fields(V& v, S& c) {
  v("frame", c.frame);
  v("min_m", c.min_m);
  v("max_m", c.max_m);
}

template <class V, class S>
IfIs<S, PreprocessConfig> Fields(V& v, S& c) {
  v("min_range_m", c.min_range_m);
  v("max_range_m", c.max_range_m);
  v("max_encoder_gap_s", c.max_encoder_gap_s);
  v("max_motor_speed_rad_s", c.max_motor_speed_rad_s);
  v("max_plausible_speed_rad_s", c.max_plausible_speed_rad_s);
  v("crop_boxes", c.crop_boxes);
}

template <class V, class S>
IfIs<S, KernelConfig> Fields(V& v, S& c) {
  v("voxel_size_m", c.voxel_size_m);
  v("min_points_per_voxel", c.min_points_per_voxel);
}

template <class V, class S>
IfIs<S, NeighborConfig> Fields(V& v, S& c) {
  v("k_max", c.k_max);
  v("gamma", c.gamma);
  v("k_min", c.k_min);
  v("radius_factor", c.radius_factor);
  v("max_radius_points", c.max_radius_points);
  v("max_voxel_points", c.max_voxel_points);
}

template <class V, class S>
IfIs<S, PlaneFitConfig> Fields(V& v, S& c) {
  v("distance_weighting", c.distance_weighting);
  v("spectrum", c.spectrum);
  v("min_planarity", c.min_planarity);
  v("max_condition", c.max_condition);
  v("max_linearity", c.max_linearity);
  v("max_thickness_m", c.max_thickness_m);
  v("trim_sigma", c.trim_sigma);
  v("trim_floor_m", c.trim_floor_m);
  v("max_trimmed_fraction", c.max_trimmed_fraction);
  v("max_relative_thickness", c.max_relative_thickness);
  v("planarity_weights", c.planarity_weights);
}

template <class V, class S>
IfIs<S, HomogenizeConfig> Fields(V& v, S& c) {
  v("enabled", c.enabled);
  v("bin_deg", c.bin_deg);
}

template <class V, class S>
IfIs<S, CorrespondenceConfig> Fields(V& v, S& c) {
  v("min_angle_gap_deg", c.min_angle_gap_deg);
  v("pairing", c.pairing);
  v("pairs_per_point", c.pairs_per_point);
  v("max_pairs_per_plane", c.max_pairs_per_plane);
}

template <class V, class S>
IfIs<S, SolverConfig> Fields(V& v, S& c) {
  v("huber_m", c.huber_m);
  v("max_iterations", c.max_iterations);
  v("function_tolerance", c.function_tolerance);
  v("threads", c.threads);
  v("time_offset", c.time_offset);
  v("min_speed_variation", c.min_speed_variation);
  v("max_time_offset_step_s", c.max_time_offset_step_s);
  v("refine_solver", c.refine_solver);
}

template <class V, class S>
IfIs<S, LevelConfig> Fields(V& v, S& c) {
  v("voxel_size_m", c.voxel_size_m);
  v("sample_fraction", c.sample_fraction);
  v("max_outer_iterations", c.max_outer_iterations);
  v("residual", c.residual);
  v("neighborhood", c.neighborhood);
  v("homogenize", c.homogenize);
}

template <class V, class S>
IfIs<S, OuterLoopConfig> Fields(V& v, S& c) {
  v("levels", c.levels);
  v("relative_cost_tolerance", c.relative_cost_tolerance);
  v("rotation_tolerance_deg", c.rotation_tolerance_deg);
  v("translation_tolerance_m", c.translation_tolerance_m);
  v("sigma_tolerance", c.sigma_tolerance);
}

template <class V, class S>
IfIs<S, StartsConfig> Fields(V& v, S& c) {
  v("count", c.count);
  v("spread_deg", c.spread_deg);
  v("spread_m", c.spread_m);
  v("agree_deg", c.agree_deg);
  v("agree_m", c.agree_m);
}

template <class V, class S>
IfIs<S, ObservabilityConfig> Fields(V& v, S& c) {
  v("weak_rotation_deg", c.weak_rotation_deg);
  v("weak_translation_m", c.weak_translation_m);
  v("weak_time_offset_s", c.weak_time_offset_s);
  v("unconstrained_factor", c.unconstrained_factor);
  v("min_translation_sensitivity", c.min_translation_sensitivity);
  v("min_rotation_sensitivity", c.min_rotation_sensitivity);
  v("min_rotation_deg", c.min_rotation_deg);
}

template <class V, class S>
IfIs<S, CalibrationConfig> Fields(V& v, S& c) {
  v("method", c.method);
  v("seed", c.seed);
  v("input", c.input);
  v("preprocess", c.preprocess);
  v("kernels", c.kernels);
  v("neighbors", c.neighbors);
  v("plane", c.plane);
  v("homogenize", c.homogenize);
  v("correspondences", c.correspondences);
  v("solver", c.solver);
  v("outer", c.outer);
  v("starts", c.starts);
  v("observability", c.observability);
}

template <class T>
struct IsVector : std::false_type {};
template <class T, class A>
struct IsVector<std::vector<T, A>> : std::true_type {};

/// A fixed-size list of scalars, e.g. a 3-vector (`min_m: [x, y, z]`).
template <class T>
struct IsArray : std::false_type {};
template <class T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};

/// A field that is itself a table (a struct with a Fields overload).
template <class T>
constexpr bool kIsSection = std::is_class_v<T> && !std::is_same_v<T, std::string> &&
                            !IsVector<T>::value && !IsArray<T>::value;

/// List items small enough to be written on one line: `[{frame: base, min_m: [...], ...}]`.
template <class T>
constexpr bool kFlowItems = std::is_same_v<T, CropBox>;

// ---------------------------------------------------------------------------------------------
// Scalars to text.
// ---------------------------------------------------------------------------------------------

constexpr double kPi = 3.14159265358979323846;

double DegToRad(double deg) { return deg * kPi / 180.0; }
double RadToDeg(double rad) { return rad * 180.0 / kPi; }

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

/// Shortest text that reads back as exactly `v`.
std::string FormatDouble(double v) {
  return ShortestReal(v, [v](double r) { return r == v; });
}

/// Degrees whose DegToRad gives back exactly `rad` (when one of the nearest doubles does).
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
  for (const char ch : s) {
    const auto u = static_cast<unsigned char>(ch);
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (ch == '\n') {
      out += "\\n";
    } else if (ch == '\t') {
      out += "\\t";
    } else if (u < 0x20 || u == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\x%02x", u);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

bool IsReservedWord(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return std::tolower(c); });
  static const char* const kWords[] = {"y", "n", "yes", "no", "true", "false", "on", "off", "null"};
  return std::any_of(std::begin(kWords), std::end(kWords), [&](const char* w) { return s == w; });
}

/// Identifiers stay plain; anything else (and YAML 1.1 booleans such as "off") is quoted.
std::string PlainOrQuoted(const std::string& s) {
  const auto word_char = [](unsigned char c) {
    return std::isalnum(c) || c == '_' || c == '-' || c == '.';
  };
  const bool plain = !s.empty() &&
                     (std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_') &&
                     std::all_of(s.begin(), s.end(), word_char) && !IsReservedWord(s);
  return plain ? s : Quote(s);
}

template <class T>
std::string ToYaml(const T& v) {
  if constexpr (std::is_same_v<T, bool>) {
    return v ? "true" : "false";
  } else if constexpr (std::is_enum_v<T>) {
    return PlainOrQuoted(ToString(v));
  } else if constexpr (std::is_integral_v<T>) {
    return std::to_string(v);
  } else if constexpr (std::is_floating_point_v<T>) {
    return FormatDouble(v);
  } else {
    return PlainOrQuoted(v);
  }
}

template <class List>
std::string FlowList(const List& values) {
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) out += (i ? ", " : "") + ToYaml(values[i]);
  return out + "]";
}

/// One table as a flow map, `{key: value, ...}` (scalars and fixed arrays only).
class FlowMapVisitor {
 public:
  template <class T>
  void operator()(const char* name, const T& value) {
    static_assert(!kIsSection<T> && !IsVector<T>::value, "flow maps hold scalars and arrays");
    text_ += std::string(text_.empty() ? "{" : ", ") + name + ": ";
    if constexpr (IsArray<T>::value) {
      text_ += FlowList(value);
    } else {
      text_ += ToYaml(value);
    }
  }
  std::string Take() { return text_.empty() ? "{}" : text_ + "}"; }

 private:
  std::string text_;
};

// ---------------------------------------------------------------------------------------------
// A minimal block-style YAML writer (full control over numbers and comments).
// ---------------------------------------------------------------------------------------------

class Writer {
 public:
  void Comment(const std::string& text) { out_ += "# " + text + "\n"; }
  void Open(const std::string& key, const std::string& comment = "") {
    Line(key + ":", comment);
    indent_ += 2;
  }
  void Close() { indent_ -= 2; }
  void Value(const std::string& key, const std::string& text, const std::string& comment = "") {
    Line(key + ": " + text, comment);
  }
  /// The next line starts a list item ("- "); the item's lines are indented under it.
  void BeginItem() {
    indent_ += 2;
    dash_ = true;
  }
  void EndItem() {
    indent_ -= 2;
    dash_ = false;
  }
  void Item(const std::string& text) {
    BeginItem();
    Line(text, "");
    EndItem();
  }
  std::string Take() { return std::move(out_); }

 private:
  static constexpr std::size_t kCommentColumn = 22;
  void Line(const std::string& body, const std::string& comment) {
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
  std::string out_;
  std::size_t indent_ = 0;
  bool dash_ = false;
};

class DumpVisitor {
 public:
  explicit DumpVisitor(Writer* w) : w_(w) {}
  template <class T>
  void operator()(const char* name, const T& value) {
    if constexpr (kIsSection<T>) {
      w_->Open(name);
      Fields(*this, value);
      w_->Close();
    } else if constexpr (IsVector<T>::value) {
      DumpList(name, value);
    } else if constexpr (IsArray<T>::value) {
      w_->Value(name, FlowList(value));
    } else {
      w_->Value(name, ToYaml(value));
    }
  }

 private:
  template <class T>
  void DumpList(const char* name, const std::vector<T>& list) {
    if constexpr (!kIsSection<T>) {
      w_->Value(name, FlowList(list));
    } else if constexpr (kFlowItems<T>) {
      std::string text = "[";
      for (std::size_t i = 0; i < list.size(); ++i) {
        FlowMapVisitor item;
        Fields(item, list[i]);
        text += (i ? ", " : "") + item.Take();
      }
      w_->Value(name, text + "]");
    } else if (list.empty()) {
      w_->Value(name, "[]");
    } else {
      w_->Open(name);
      for (const T& item : list) {
        w_->BeginItem();
        Fields(*this, item);
        w_->EndItem();
      }
      w_->Close();
    }
  }
  Writer* w_;
};

void DumpConfigTo(Writer* w, const CalibrationConfig& config) {
  DumpVisitor v(w);
  Fields(v, config);
}

// ---------------------------------------------------------------------------------------------
// Reading helpers shared by the rig and the config.
// ---------------------------------------------------------------------------------------------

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

/// A value looked up by key, with the key's position (a null value has none of its own).
struct Lookup {
  bool present = false;
  YAML::Node value;
  YAML::Mark mark = YAML::Mark::null_mark();
};

Lookup Find(const YAML::Node& map, const std::string& key) {
  if (!map.IsMap()) return {};
  for (const auto& kv : map) {
    if (kv.first.IsScalar() && kv.first.Scalar() == key) return {true, kv.second, kv.first.Mark()};
  }
  return {};
}

template <class T>
const char* Expected() {
  if constexpr (std::is_same_v<T, bool>) return "true or false";
  if constexpr (std::is_floating_point_v<T>) return "a number";
  if constexpr (std::is_integral_v<T> && std::is_unsigned_v<T>) return "a non-negative integer";
  if constexpr (std::is_integral_v<T>) return "an integer";
  return "a string";
}

template <class T>
void Decode(const YAML::Node& node,
            const YAML::Mark& mark,
            const std::string& path,
            ErrorCode code,
            T* out) {
  T value{};
  if (!node.IsScalar() || !YAML::convert<T>::decode(node, value)) {
    throw WrongType(code, path, mark, node, Expected<T>());
  }
  *out = value;
}

YAML::Node LoadYaml(const std::string& text) {
  try {
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw Error(ErrorCode::kParse, "malformed YAML" + AtLine(e.mark) + ": " + e.msg);
  }
}

/// The C library's reason for the last failed file operation, if it left one.
std::string Reason() { return errno != 0 ? std::string(": ") + std::strerror(errno) : ""; }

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

/// Written to a temporary file beside `path` and renamed over it: a failed write leaves neither a
/// half-written file nor a damaged previous one.
void WriteText(const std::string& path, const std::string& text) { WriteFileAtomic(path, text); }

/// Prefixes every message with the file (or source) it is about.
template <class F>
auto WithSource(const std::string& source, F&& body) {
  try {
    return body();
  } catch (const Error& e) {
    throw Error(e.code(), source + ": " + e.what());
  }
}

// ---------------------------------------------------------------------------------------------
// Config parsing: walks the same tables as the dump.
// ---------------------------------------------------------------------------------------------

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

std::string Join(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

/// Rejects keys not in `names` and duplicates (`code`: kInvalidConfig for the config,
/// kInvalidInput for a rig; `list_names`: list the valid keys even with a suggestion).
void RejectUnknownKeys(const YAML::Node& map,
                       const std::string& path,
                       const std::vector<std::string>& names,
                       ErrorCode code = ErrorCode::kInvalidConfig,
                       bool list_names = false) {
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

struct NameVisitor {
  std::vector<std::string> names;
  template <class T>
  void operator()(const char* name, const T&) {
    names.emplace_back(name);
  }
};

template <class S>
std::vector<std::string> FieldNames() {
  NameVisitor v;
  const S s{};
  Fields(v, s);
  return v.names;
}

template <class T>
void ParseScalar(const YAML::Node& node, const YAML::Mark& mark, const std::string& path, T* out) {
  if constexpr (std::is_enum_v<T>) {
    std::string name;
    Decode(node, mark, path, ErrorCode::kInvalidConfig, &name);
    try {
      FromString(name, out);
    } catch (const Error& e) {
      throw Error(ErrorCode::kInvalidConfig, "'" + path + "'" + AtLine(mark) + ": " + e.what());
    }
  } else {
    Decode(node, mark, path, ErrorCode::kInvalidConfig, out);
  }
}

/// Exactly N scalars, `[a, b, c]`.
template <class T, std::size_t N>
void ParseArray(const YAML::Node& node,
                const YAML::Mark& mark,
                const std::string& path,
                std::array<T, N>* out) {
  const std::string expected = "a list of " + std::to_string(N) + " numbers";
  if (!node.IsSequence()) throw WrongType(ErrorCode::kInvalidConfig, path, mark, node, expected);
  if (node.size() != N) {
    throw Error(ErrorCode::kInvalidConfig,
                "wrong length of '" + path + "'" + AtLine(mark) + ": expected " + expected +
                    ", got " + std::to_string(node.size()));
  }
  std::array<T, N> parsed{};
  for (std::size_t i = 0; i < N; ++i) {
    const YAML::Node entry = node[i];
    ParseScalar(entry, entry.Mark(), path + "[" + std::to_string(i) + "]", &parsed[i]);
  }
  *out = parsed;
}

template <class S>
void ParseSection(const YAML::Node& node, const YAML::Mark& mark, const std::string& path, S* s);
template <class T>
void ParseList(const YAML::Node& node,
               const YAML::Mark& mark,
               const std::string& path,
               std::vector<T>* list);

class ParseVisitor {
 public:
  ParseVisitor(const YAML::Node& map, std::string path) : map_(map), path_(std::move(path)) {}
  template <class T>
  void operator()(const char* name, T& value) {
    const Lookup found = Find(map_, name);
    if (!found.present) return;  // absent keys keep the base value
    const std::string path = Join(path_, name);
    if constexpr (kIsSection<T>) {
      ParseSection(found.value, found.mark, path, &value);
    } else if constexpr (IsVector<T>::value) {
      ParseList(found.value, found.mark, path, &value);
    } else if constexpr (IsArray<T>::value) {
      ParseArray(found.value, found.mark, path, &value);
    } else {
      ParseScalar(found.value, found.mark, path, &value);
    }
  }

 private:
  YAML::Node map_;
  std::string path_;
};

template <class S>
void ParseSection(const YAML::Node& node, const YAML::Mark& mark, const std::string& path, S* s) {
  if (node.IsNull()) return;  // "solver:" with every key commented out
  if (!node.IsMap()) throw WrongType(ErrorCode::kInvalidConfig, path, mark, node, "a map");
  RejectUnknownKeys(node, path, FieldNames<S>());
  ParseVisitor v(node, path);
  Fields(v, *s);
}

/// A list replaces the base list; each entry starts from the item type's defaults.
template <class T>
void ParseList(const YAML::Node& node,
               const YAML::Mark& mark,
               const std::string& path,
               std::vector<T>* list) {
  if (!node.IsSequence()) throw WrongType(ErrorCode::kInvalidConfig, path, mark, node, "a list");
  std::vector<T> parsed;
  for (const auto& entry : node) {
    const std::string at = path + "[" + std::to_string(parsed.size()) + "]";
    T item{};
    if constexpr (kIsSection<T>) {
      if (!entry.IsMap()) {
        throw WrongType(ErrorCode::kInvalidConfig, at, entry.Mark(), entry, "a map");
      }
      ParseSection(entry, entry.Mark(), at, &item);
    } else {
      ParseScalar(entry, entry.Mark(), at, &item);
    }
    parsed.push_back(item);
  }
  *list = std::move(parsed);
}

CalibrationConfig ParseConfigText(const std::string& text, CalibrationConfig config) {
  const YAML::Node root = LoadYaml(text);
  if (!root.IsNull() && !root.IsMap()) {
    throw Error(ErrorCode::kInvalidConfig,
                "expected a map of sections at the top level, got " + Describe(root));
  }
  ParseSection(root, root.Mark(), "", &config);
  Validate(config);
  return config;
}

// ---------------------------------------------------------------------------------------------
// Rig.
// ---------------------------------------------------------------------------------------------

const std::pair<const char*, AngleUnits> kUnitNames[] = {
    {"rad", AngleUnits::kRad}, {"deg", AngleUnits::kDeg}, {"counts", AngleUnits::kCounts}};

const char* UnitsName(AngleUnits units) {
  for (const auto& [name, value] : kUnitNames) {
    if (value == units) return name;
  }
  return "?";
}

/// A number of a rig section: its bound and what to tell a user who gets it wrong.
struct NumberKey {
  const char* key;
  const char* unit;        ///< "deg" (stored in radians), "m" or "s"
  double max_abs;          ///< |value| <= max_abs, in `unit`
  const char* range_hint;  ///< after an out-of-range value
  const char* write;       ///< after "is missing: write"; null: optional, default 0
};

constexpr char kAngleHint[] = "angles are in degrees: write the same angle within that range";
constexpr char kMetresHint[] = "metres, not millimetres?";

const NumberKey kExtrinsicKeys[] = {
    {"roll_deg", "deg", 180.0, kAngleHint, "the roll about x in degrees, e.g. roll_deg: 0.0"},
    {"pitch_deg", "deg", 180.0, kAngleHint, "the pitch about y in degrees, e.g. pitch_deg: -60.0"},
    {"yaw_deg", "deg", 360.0, kAngleHint, "the yaw about z in degrees (fixed), e.g. yaw_deg: 0.0"},
    {"x_m", "m", 2.0, kMetresHint, "the x offset in metres, e.g. x_m: 0.0"},
    {"y_m", "m", 2.0, kMetresHint, "the y offset in metres, e.g. y_m: 0.0"},
    {"z_m", "m", 2.0, kMetresHint, "the z offset in metres (fixed), e.g. z_m: 0.0"},
};
const NumberKey kOffsetKey{"offset_deg", "deg", 360.0, kAngleHint, nullptr};
const NumberKey kTimeOffsetKey{"time_offset_s", "s", 1.0, "seconds, not milliseconds?", nullptr};

const std::vector<std::string> kExtrinsicNames = {
    "roll_deg", "pitch_deg", "yaw_deg", "x_m", "y_m", "z_m"};
const std::vector<std::string> kMotorNames = {
    "sign", "offset_deg", "time_offset_s", "units", "counts_per_rev", "topic", "stamp", "joint"};
const std::vector<std::string> kLidarNames = {
    "topic", "time_field", "time_unit", "time_reference", "livox_time_base"};

/// A required key that is absent, and what to write for it.
struct MissingKey {
  std::string path;
  std::string write;
};

/// Reads `section`.k if present (false when absent); with `strict`, |value| <= k.max_abs.
bool ReadNumber(const YAML::Node& section,
                const std::string& name,
                const NumberKey& k,
                bool strict,
                double* out) {
  const std::string path = name + "." + k.key;
  const Lookup found = Find(section, k.key);
  if (!found.present) return false;
  const bool degrees = std::strcmp(k.unit, "deg") == 0;
  double value = 0.0;
  Decode(found.value, found.mark, path, ErrorCode::kParse, &value);
  if (!std::isfinite(value)) {
    throw Error(ErrorCode::kInvalidInput,
                "'" + path + "'" + AtLine(found.mark) + " must be finite");
  }
  if (strict && std::abs(value) > k.max_abs) {
    const std::string bound = ToChars(k.max_abs, 17);
    throw Error(ErrorCode::kInvalidInput,
                "'" + path + "'" + AtLine(found.mark) + " is " + found.value.Scalar() +
                    ", outside [-" + bound + ", " + bound + "] " + k.unit + ": " + k.range_hint);
  }
  *out = degrees ? DegToRad(value) : value;
  return true;
}

/// A top-level section: absent (present = false), or a map (null reads as an empty map).
Lookup RigSection(const YAML::Node& root, const std::string& name) {
  Lookup found = Find(root, name);
  if (!found.present) return found;
  if (found.value.IsNull()) found.value = YAML::Node(YAML::NodeType::Map);
  if (!found.value.IsMap()) {
    throw WrongType(ErrorCode::kParse, name, found.mark, found.value, "a map");
  }
  return found;
}

/// Throws for the required keys a section lacks: one names its key and what to write, several
/// are all named, followed by `write_all`.
void RejectMissing(const std::vector<MissingKey>& missing,
                   const std::string& write_all,
                   const std::string& name,
                   const YAML::Mark& mark) {
  if (missing.empty()) return;
  std::string text = "'" + missing[0].path + "'";
  for (std::size_t i = 1; i < missing.size(); ++i) {
    text += (i + 1 < missing.size() ? ", '" : " and '") + missing[i].path + "'";
  }
  text += missing.size() == 1 ? " is missing: write " + missing[0].write
                              : " are missing: write " + write_all;
  throw Error(ErrorCode::kInvalidInput, text + " (section '" + name + "'" + AtLine(mark) + ")");
}

/// The extrinsic's six numbers. `strict` (a rig): all six required, in range, no other keys;
/// otherwise (a result's initial rig and pass estimates) absent keys stay 0.
Extrinsic ParseExtrinsic(const YAML::Node& node, const YAML::Mark& mark, bool strict) {
  const std::string name = "extrinsic";
  if (strict) RejectUnknownKeys(node, name, kExtrinsicNames, ErrorCode::kInvalidInput, true);
  Extrinsic e;
  double* const values[] = {&e.roll_rad,
                            &e.pitch_rad,
                            &e.yaw_rad,
                            &e.translation.x(),
                            &e.translation.y(),
                            &e.translation.z()};
  std::vector<MissingKey> missing;
  for (std::size_t i = 0; i < std::size(kExtrinsicKeys); ++i) {
    const NumberKey& k = kExtrinsicKeys[i];
    if (!ReadNumber(node, name, k, strict, values[i])) {
      missing.push_back({name + "." + k.key, k.write});
    }
  }
  if (strict) {
    RejectMissing(missing,
                  "all six, roll_deg, pitch_deg, yaw_deg in degrees and x_m, y_m, z_m in metres "
                  "(0.0 where unknown)",
                  name,
                  mark);
  }
  return e;
}

Extrinsic ReadExtrinsicValues(const YAML::Node& node) {
  return ParseExtrinsic(node, YAML::Mark::null_mark(), false);
}

/// motor.sign (required): 1 or -1.
bool ParseSign(const YAML::Node& node, MotorModel* m) {
  const Lookup found = Find(node, "sign");
  if (!found.present) return false;
  double sign = 0.0;
  Decode(found.value, found.mark, "motor.sign", ErrorCode::kParse, &sign);
  if (sign != 1.0 && sign != -1.0) {
    throw Error(
        ErrorCode::kInvalidInput,
        "'motor.sign'" + AtLine(found.mark) + " must be 1 or -1, got " + found.value.Scalar());
  }
  m->sign = static_cast<int>(sign);
  return true;
}

/// motor.units (required): rad, deg or counts.
bool ParseUnits(const YAML::Node& node, MotorModel* m) {
  const Lookup found = Find(node, "units");
  if (!found.present) return false;
  std::string name;
  Decode(found.value, found.mark, "motor.units", ErrorCode::kParse, &name);
  for (const auto& [text, value] : kUnitNames) {
    if (name == text) {
      m->units = value;
      return true;
    }
  }
  throw Error(
      ErrorCode::kInvalidInput,
      "'motor.units'" + AtLine(found.mark) + " must be rad, deg or counts, got '" + name + "'");
}

/// motor.counts_per_rev: >= 0, and required (> 0) when the units are counts.
void ParseCounts(const YAML::Node& node, const YAML::Mark& section_mark, MotorModel* m) {
  const Lookup found = Find(node, "counts_per_rev");
  if (found.present) {
    Decode(found.value, found.mark, "motor.counts_per_rev", ErrorCode::kParse, &m->counts_per_rev);
  }
  if (m->counts_per_rev < 0) {
    throw Error(ErrorCode::kInvalidInput,
                "'motor.counts_per_rev'" + AtLine(found.mark) + " must be >= 0");
  }
  if (m->units != AngleUnits::kCounts) return;
  if (!found.present) {
    RejectMissing(
        {{"motor.counts_per_rev", "the encoder's counts per turn (units is counts), e.g. 65536"}},
        "",
        "motor",
        section_mark);
  }
  if (m->counts_per_rev <= 0) {
    throw Error(
        ErrorCode::kInvalidInput,
        "'motor.counts_per_rev'" + AtLine(found.mark) + " must be > 0 when motor.units is counts");
  }
}

void ReadText(const YAML::Node& section, const std::string& path, std::string* out) {
  const Lookup found = Find(section, path.substr(path.find('.') + 1));
  if (found.present && !found.value.IsNull())
    Decode(found.value, found.mark, path, ErrorCode::kParse, out);
}

/// Reads section.key naming an enum value (types.hpp's FromString); absent keeps *out.
template <class E>
void ReadChoice(const YAML::Node& section, const std::string& path, const char* choices, E* out) {
  const Lookup found = Find(section, path.substr(path.find('.') + 1));
  if (!found.present || found.value.IsNull()) return;
  std::string name;
  Decode(found.value, found.mark, path, ErrorCode::kParse, &name);
  if (!FromString(name, out)) {
    throw Error(
        ErrorCode::kInvalidInput,
        "'" + path + "'" + AtLine(found.mark) + " must be " + choices + ", got '" + name + "'");
  }
}

MotorStream ParseMotorStream(const YAML::Node& node) {
  MotorStream m;
  ReadText(node, "motor.topic", &m.topic);
  ReadChoice(node, "motor.stamp", "auto, header or receive", &m.stamp);
  ReadText(node, "motor.joint", &m.joint);
  return m;
}

LidarStream ParseLidarStream(const YAML::Node& node) {
  LidarStream l;
  ReadText(node, "lidar.topic", &l.topic);
  ReadText(node, "lidar.time_field", &l.time_field);
  ReadChoice(node, "lidar.time_unit", "auto, s, ms, us or ns", &l.time_unit);
  ReadChoice(node, "lidar.time_reference", "auto, absolute or relative", &l.time_reference);
  ReadChoice(node, "lidar.livox_time_base", "header or timebase", &l.livox_time_base);
  return l;
}

MotorModel ParseMotor(const YAML::Node& node, const YAML::Mark& mark) {
  MotorModel m;
  std::vector<MissingKey> missing;
  if (!ParseSign(node, &m)) {
    missing.push_back({"motor.sign", "1 or -1 (theta = sign * angle + offset)"});
  }
  ReadNumber(node, "motor", kOffsetKey, true, &m.offset_rad);
  ReadNumber(node, "motor", kTimeOffsetKey, true, &m.time_offset_s);
  if (!ParseUnits(node, &m)) missing.push_back({"motor.units", "rad, deg or counts"});
  RejectMissing(missing, "sign: 1 or -1 and units: rad, deg or counts", "motor", mark);
  ParseCounts(node, mark, &m);
  return m;
}

/// A rig: extrinsic and motor required, lidar optional, other top-level sections ignored (a
/// result file adds matrix, calibration, ...).
Rig ParseRigText(const std::string& text) {
  const YAML::Node root = LoadYaml(text);
  if (!root.IsNull() && !root.IsMap()) {
    throw Error(ErrorCode::kParse,
                "expected a map with 'extrinsic' and 'motor' sections, got " + Describe(root));
  }
  const Lookup extrinsic = RigSection(root, "extrinsic");
  if (!extrinsic.present) {
    throw Error(ErrorCode::kInvalidInput,
                "'extrinsic' is missing: write the initial guess, extrinsic: {roll_deg: 0.0, "
                "pitch_deg: -60.0, yaw_deg: 0.0, x_m: 0.0, y_m: 0.0, z_m: 0.0} (degrees, metres)");
  }
  Rig rig;
  rig.extrinsic = ParseExtrinsic(extrinsic.value, extrinsic.mark, true);
  const Lookup motor = RigSection(root, "motor");
  if (!motor.present) {
    throw Error(ErrorCode::kInvalidInput,
                "'motor' is missing: write the motor model, motor: {sign: 1, units: rad} (sign 1 "
                "or -1; units rad, deg or counts)");
  }
  RejectUnknownKeys(motor.value, "motor", kMotorNames, ErrorCode::kInvalidInput, true);
  rig.motor = ParseMotor(motor.value, motor.mark);
  rig.motor_stream = ParseMotorStream(motor.value);
  const Lookup lidar = RigSection(root, "lidar");
  if (lidar.present) {
    RejectUnknownKeys(lidar.value, "lidar", kLidarNames, ErrorCode::kInvalidInput, true);
    rig.lidar = ParseLidarStream(lidar.value);
  }
  return rig;
}

void WriteExtrinsicValues(Writer* w, const Extrinsic& e) {
  w->Value("roll_deg", FormatDegrees(e.roll_rad));
  w->Value("pitch_deg", FormatDegrees(e.pitch_rad));
  w->Value("yaw_deg", FormatDegrees(e.yaw_rad));
  w->Value("x_m", FormatDouble(e.translation.x()));
  w->Value("y_m", FormatDouble(e.translation.y()));
  w->Value("z_m", FormatDouble(e.translation.z()));
}

void WriteRigSections(Writer* w, const Rig& rig) {
  w->Open("extrinsic", "T_motor_lidar: p_M = R p_L + t, R = Rz(yaw) Ry(pitch) Rx(roll)");
  WriteExtrinsicValues(w, rig.extrinsic);
  w->Close();
  const MotorModel& m = rig.motor;
  w->Open("motor");
  w->Value("sign",
           std::to_string(m.sign),
           "theta = sign * angle + offset, counter-clockwise about +z of the base");
  w->Value("offset_deg", FormatDegrees(m.offset_rad));
  w->Value("time_offset_s",
           FormatDouble(m.time_offset_s),
           "added to LiDAR point times before the encoder is looked up");
  w->Value("units", UnitsName(m.units), "rad | deg | counts");
  w->Value("counts_per_rev", std::to_string(m.counts_per_rev), "for units: counts");
  const MotorStream& ms = rig.motor_stream;
  w->Value("topic", PlainOrQuoted(ms.topic), "bag topic; empty: the only motor topic");
  w->Value("stamp", ToString(ms.stamp), "auto | header | receive (bag input)");
  w->Value("joint", PlainOrQuoted(ms.joint), "JointState joint; empty: the first");
  w->Close();
  const LidarStream& l = rig.lidar;
  w->Open("lidar", "how the LiDAR stream is recorded");
  w->Value("topic", PlainOrQuoted(l.topic), "bag topic; empty: the only LiDAR topic");
  w->Value("time_field", PlainOrQuoted(l.time_field), "per-point time field; empty: detected");
  w->Value("time_unit", ToString(l.time_unit), "auto | s | ms | us | ns");
  w->Value("time_reference", ToString(l.time_reference), "auto | absolute | relative");
  w->Value("livox_time_base", ToString(l.livox_time_base), "CustomMsg: header | timebase");
  w->Close();
}

// ---------------------------------------------------------------------------------------------
// Result.
// ---------------------------------------------------------------------------------------------

void WriteMatrix(Writer* w, const Extrinsic& e) {
  const Eigen::Matrix4d T = e.Transform().matrix();
  w->Open("matrix", "T_motor_lidar, 4x4 row-major: p_M = T p_L");
  for (int r = 0; r < 4; ++r)
    w->Item(FlowList(std::vector<double>{T(r, 0), T(r, 1), T(r, 2), T(r, 3)}));
  w->Close();
}

void WriteCounts(Writer* w, const CalibrationResult& r) {
  w->Open("counts");
  w->Value("input_points", ToYaml(r.input_points));
  w->Value("used_points", ToYaml(r.used_points));
  w->Value("dropped_range", ToYaml(r.dropped_range));
  w->Value("dropped_no_encoder", ToYaml(r.dropped_no_encoder));
  w->Value("dropped_speed", ToYaml(r.dropped_speed));
  w->Value("dropped_crop", ToYaml(r.dropped_crop));
  w->Value("kernels", ToYaml(r.kernels));
  w->Value("planes", ToYaml(r.planes));
  w->Value("selected", ToYaml(r.selected));
  w->Value("residuals", ToYaml(r.residuals));
  w->Close();
}

void WriteTimings(Writer* w, const std::vector<StageTiming>& timings) {
  if (timings.empty()) {
    w->Value("timings", "{}", "[s] per stage");
    return;
  }
  w->Open("timings", "[s] per stage, summed over passes");
  for (const auto& t : timings) w->Value(PlainOrQuoted(t.name), FormatDouble(t.seconds));
  w->Close();
}

template <class T>
void WritePerName(Writer* w,
                  const std::string& key,
                  const std::vector<std::string>& names,
                  const std::vector<T>& values,
                  const std::string& comment) {
  const std::size_t n = std::min(names.size(), values.size());
  if (n == 0) {
    w->Value(key, "{}", comment);
    return;
  }
  w->Open(key, comment);
  for (std::size_t i = 0; i < n; ++i) w->Value(PlainOrQuoted(names[i]), ToYaml(values[i]));
  w->Close();
}

void WriteUncertainty(Writer* w, const Uncertainty& u) {
  std::vector<std::string> names, verdicts;
  for (const Parameter p : u.parameters) names.push_back(ToString(p));
  for (const ParameterVerdict v : u.verdict) verdicts.push_back(ToString(v));
  w->Open("uncertainty");
  WritePerName(w, "stddev", names, u.stddev, "1 sigma, in the unit of the name");
  w->Value("condition_number", FormatDouble(u.condition_number));
  w->Value("information_eigenvalues", FlowList(u.information_eigenvalues));
  WritePerName(w, "verdict", names, verdicts, "ok | weak | unconstrained");
  WritePerName(w, "sensitivity", names, u.sensitivity, "information per residual");
  w->Close();
}

void WriteStarts(Writer* w, const StartsReport& s) {
  w->Open("starts", "the first level from several guesses (starts.count)");
  w->Value("total", ToYaml(s.total));
  w->Value("agreed", ToYaml(s.agreed), "ends agreeing with the chosen one, itself included");
  w->Value("chosen", ToYaml(s.chosen), "went on to the next levels; 0 = the initial guess");
  if (s.begin.empty()) {
    w->Value("runs", "[]");
  } else {
    w->Open("runs", "[roll_deg, pitch_deg, x_m, y_m] where each began and ended");
    for (std::size_t i = 0; i < s.begin.size(); ++i) {
      // Rounded to 1e-9 (deg, m): for reading, not for feeding back.
      const auto values = [](const Extrinsic& e) {
        const auto r = [](double v) { return std::round(v * 1e9) / 1e9 + 0.0; };
        return FlowList(std::vector<double>{r(RadToDeg(e.roll_rad)),
                                            r(RadToDeg(e.pitch_rad)),
                                            r(e.translation.x()),
                                            r(e.translation.y())});
      };
      w->BeginItem();
      w->Value("begin", values(s.begin[i]));
      w->Value("end", values(s.end[i]));
      w->Value("cost_per_residual", FormatDouble(s.cost[i]), "NaN: the start failed");
      w->EndItem();
    }
    w->Close();
  }
  w->Close();
}

void WritePass(Writer* w, const PassReport& p) {
  w->BeginItem();
  w->Value("level", ToYaml(p.level));
  w->Value("voxel_size_m", FormatDouble(p.voxel_size_m));
  w->Value("points", ToYaml(p.points));
  w->Value("k", ToYaml(p.k));
  w->Value("kernels", ToYaml(p.kernels));
  w->Value("planes", ToYaml(p.planes));
  w->Value("selected", ToYaml(p.selected));
  w->Value("occupied_bins", ToYaml(p.occupied_bins));
  w->Value("residuals", ToYaml(p.residuals));
  w->Value("cost_before", FormatDouble(p.cost_before));
  w->Value("cost_after", FormatDouble(p.cost_after));
  w->Value("solver_iterations", ToYaml(p.solver_iterations));
  w->Open("estimate");
  w->Value("roll_deg", FormatDegrees(p.estimate.roll_rad));
  w->Value("pitch_deg", FormatDegrees(p.estimate.pitch_rad));
  w->Value("x_m", FormatDouble(p.estimate.translation.x()));
  w->Value("y_m", FormatDouble(p.estimate.translation.y()));
  w->Close();
  w->Value("time_offset_s", FormatDouble(p.time_offset_s));
  w->Value("seconds", FormatDouble(p.seconds));
  w->Value("iteration_costs", FlowList(p.iteration_costs), "at the start and after each");
  w->EndItem();
}

void WriteHistogram(Writer* w, const std::string& key, const NormalHistogram& h) {
  w->Open(key);
  w->Value("bin_deg", FormatDouble(h.bin_deg));
  w->Value("theta_bins", ToYaml(h.theta_bins), "theta = acos(|n_z|), 0..90 deg");
  w->Value("phi_bins", ToYaml(h.phi_bins), "phi = atan2(n_y, n_x), -180..180 deg");
  w->Value("total", ToYaml(h.total));
  w->Value("counts", FlowList(h.counts), "theta-major");
  w->Close();
}

void WriteDiagnostics(Writer* w, const Diagnostics& d) {
  w->Open("diagnostics", "first pass: primitive normals before/after homogenization (Fig. 8)");
  w->Value("kernels", ToYaml(d.kernels));
  WriteHistogram(w, "normals_before", HistogramOfNormals(d.normals_before, 10.0));
  WriteHistogram(w, "normals_after", HistogramOfNormals(d.normals_after, 10.0));
  w->Close();
}

void WritePasses(Writer* w, const std::vector<PassReport>& passes) {
  if (passes.empty()) {
    w->Value("passes", "[]");
    return;
  }
  w->Open("passes", "one entry per outer pass");
  for (const auto& p : passes) WritePass(w, p);
  w->Close();
}

void WriteStrings(Writer* w, const std::string& key, const std::vector<std::string>& items) {
  if (items.empty()) {
    w->Value(key, "[]");
    return;
  }
  w->Open(key);
  for (const auto& s : items) w->Item(Quote(s));
  w->Close();
}

void WriteInitial(Writer* w, const Rig& initial) {
  w->Open("initial", "the rig the run started from");
  WriteExtrinsicValues(w, initial.extrinsic);
  w->Value("time_offset_s", FormatDouble(initial.motor.time_offset_s));
  w->Close();
}

void WriteSummary(Writer* w, const CalibrationResult& r) {
  w->Value("converged", ToYaml(r.converged));
  WriteCounts(w, r);
  w->Value("initial_cost", FormatDouble(r.initial_cost));
  w->Value("final_cost", FormatDouble(r.final_cost));
  w->Value("outer_iterations", ToYaml(r.outer_iterations));
  w->Value("solver_iterations", ToYaml(r.solver_iterations));
  w->Value("runtime_s", FormatDouble(r.runtime_s));
}

void WriteCalibration(Writer* w, const CalibrationResult& r, const CalibrationConfig& config) {
  w->Open("calibration");
  w->Value("method", PlainOrQuoted(config.method));
  w->Value("gauge", Quote("yaw and z held at their initial values"));
  w->Value("time_offset_estimated", ToYaml(r.time_offset_estimated));
  w->Value("time_offset_note", Quote(r.time_offset_note));
  WriteInitial(w, r.initial);
  WriteSummary(w, r);
  WriteTimings(w, r.timings);
  w->Value("verdict",
           PlainOrQuoted(ToString(r.verdict)),
           "ok | weak | degenerate (some parameter unconstrained: do not use)");
  WriteStrings(w, "hints", r.hints);
  WriteUncertainty(w, r.uncertainty);
  WriteStarts(w, r.starts);
  WritePasses(w, r.passes);
  WriteDiagnostics(w, r.diagnostics);
  WriteStrings(w, "warnings", r.warnings);
  w->Open("parameters", "the full configuration of the run (loadable with --config)");
  DumpConfigTo(w, config);
  w->Close();
  w->Close();
}

}  // namespace

Rig ParseRig(const std::string& yaml_text, const std::string& source_name) {
  return WithSource(source_name, [&] { return ParseRigText(yaml_text); });
}

Rig ReadRig(const std::string& path) { return ParseRig(ReadText(path), path); }

void WriteRig(const std::string& path, const Rig& rig) {
  Writer w;
  WriteRigSections(&w, rig);
  WriteText(path, w.Take());
}

void WriteResult(const std::string& path,
                 const CalibrationResult& result,
                 const CalibrationConfig& config) {
  Writer w;
  w.Comment("limo-calib result; readable as a rig file (--rig)");
  WriteRigSections(&w, result.rig);
  WriteMatrix(&w, result.rig.extrinsic);
  WriteCalibration(&w, result, config);
  WriteText(path, w.Take());
}

CalibrationConfig LoadConfig(const std::string& path, CalibrationConfig base) {
  return ParseConfig(ReadText(path), std::move(base), path);
}

CalibrationConfig ParseConfig(const std::string& yaml_text,
                              CalibrationConfig base,
                              const std::string& source_name) {
  return WithSource(source_name, [&] { return ParseConfigText(yaml_text, std::move(base)); });
}

std::string DumpConfig(const CalibrationConfig& config) {
  Writer w;
  DumpConfigTo(&w, config);
  return w.Take();
}

namespace {

template <class T>
T Field(const YAML::Node& n, const char* key, T fallback = T{}) {
  const YAML::Node v = n ? n[key] : YAML::Node();
  if (!v || v.IsNull()) return fallback;
  try {
    return v.as<T>();
  } catch (const YAML::Exception&) {
    throw Error(ErrorCode::kParse, std::string("'") + key + "' has the wrong type");
  }
}

// An enum written by its ToString name; anything else is a parse error naming the key.
template <typename E>
E NamedValue(const YAML::Node& n, const char* what) {
  const std::string name = n.as<std::string>();
  E v{};
  if (!FromString(name, &v))
    throw Error(ErrorCode::kParse,
                std::string(what) + ": unknown value '" + name + "'" + AtLine(n.Mark()));
  return v;
}

std::vector<Eigen::Vector3f> NormalsFromHistogram(const YAML::Node& h) {
  std::vector<Eigen::Vector3f> out;
  if (!h) return out;
  const double bin = Field<double>(h, "bin_deg", 10.0);
  const int nt = Field<int>(h, "theta_bins"), np = Field<int>(h, "phi_bins");
  const auto counts = Field<std::vector<int>>(h, "counts");
  if (nt <= 0 || np <= 0 ||
      counts.size() != static_cast<std::size_t>(nt) * static_cast<std::size_t>(np))
    throw Error(ErrorCode::kParse, "diagnostics: a normal histogram does not fill its bins");
  // The counts come from the file: a few bytes must not ask for gigabytes of normals.
  constexpr std::size_t kMaxNormals = std::size_t{1} << 24;
  std::size_t total = 0;
  for (const int c : counts) total += static_cast<std::size_t>(std::max(0, c));
  if (total > kMaxNormals)
    throw Error(ErrorCode::kParse,
                "diagnostics: a normal histogram holds " + std::to_string(total) +
                    " normals (at most " + std::to_string(kMaxNormals) + ")");
  out.reserve(total);
  for (int t = 0; t < nt; ++t) {
    for (int p = 0; p < np; ++p) {
      const double theta = DegToRad((t + 0.5) * bin), phi = DegToRad(-180.0 + (p + 0.5) * bin);
      const Eigen::Vector3f n(static_cast<float>(std::sin(theta) * std::cos(phi)),
                              static_cast<float>(std::sin(theta) * std::sin(phi)),
                              static_cast<float>(std::cos(theta)));
      const int c = counts[static_cast<std::size_t>(t) * static_cast<std::size_t>(np) +
                           static_cast<std::size_t>(p)];
      out.insert(out.end(), static_cast<std::size_t>(std::max(0, c)), n);
    }
  }
  return out;
}

CalibrationResult ParseResultText(const std::string& text) {
  const YAML::Node root = LoadYaml(text);
  CalibrationResult r;
  r.rig = ParseRigText(text);
  const YAML::Node c = root["calibration"];
  if (!c || !c.IsMap())
    throw Error(ErrorCode::kParse, "no 'calibration' section: not a result file");
  r.initial = r.rig;
  if (const YAML::Node i = c["initial"]) {
    r.initial.extrinsic = ReadExtrinsicValues(i);
    r.initial.motor.time_offset_s = Field<double>(i, "time_offset_s");
  }
  r.time_offset_estimated = Field<bool>(c, "time_offset_estimated");
  r.time_offset_note = Field<std::string>(c, "time_offset_note");
  r.converged = Field<bool>(c, "converged");
  const YAML::Node k = c["counts"];
  r.input_points = Field<std::size_t>(k, "input_points");
  r.used_points = Field<std::size_t>(k, "used_points");
  r.dropped_range = Field<std::size_t>(k, "dropped_range");
  r.dropped_no_encoder = Field<std::size_t>(k, "dropped_no_encoder");
  r.dropped_speed = Field<std::size_t>(k, "dropped_speed");
  r.dropped_crop = Field<std::size_t>(k, "dropped_crop");
  r.kernels = Field<std::size_t>(k, "kernels");
  r.planes = Field<std::size_t>(k, "planes");
  r.selected = Field<std::size_t>(k, "selected");
  r.residuals = Field<std::size_t>(k, "residuals");
  r.initial_cost = Field<double>(c, "initial_cost");
  r.final_cost = Field<double>(c, "final_cost");
  r.outer_iterations = Field<int>(c, "outer_iterations");
  r.solver_iterations = Field<int>(c, "solver_iterations");
  r.runtime_s = Field<double>(c, "runtime_s");
  if (const YAML::Node t = c["timings"]; t && t.IsMap())
    for (const auto& kv : t)
      r.timings.push_back({kv.first.as<std::string>(), kv.second.as<double>()});
  if (const YAML::Node u = c["uncertainty"]) {
    if (const YAML::Node sd = u["stddev"]; sd && sd.IsMap()) {
      for (const auto& kv : sd) {
        r.uncertainty.parameters.push_back(
            NamedValue<Parameter>(kv.first, "calibration.uncertainty.stddev key"));
        r.uncertainty.stddev.push_back(kv.second.as<double>());
      }
    }
    if (const YAML::Node vd = u["verdict"]; vd && vd.IsMap())
      for (const auto& kv : vd)
        r.uncertainty.verdict.push_back(
            NamedValue<ParameterVerdict>(kv.second, "calibration.uncertainty.verdict"));
    r.uncertainty.condition_number = Field<double>(u, "condition_number");
  }
  if (const YAML::Node st = c["starts"]; st && st.IsMap()) {
    r.starts.total = Field<int>(st, "total");
    r.starts.agreed = Field<int>(st, "agreed");
    r.starts.chosen = Field<int>(st, "chosen");
  }
  if (const YAML::Node ps = c["passes"]; ps && ps.IsSequence()) {
    for (const YAML::Node& p : ps) {
      PassReport rep;
      rep.level = Field<int>(p, "level");
      rep.voxel_size_m = Field<double>(p, "voxel_size_m");
      rep.points = Field<std::size_t>(p, "points");
      rep.k = Field<int>(p, "k");
      rep.kernels = Field<std::size_t>(p, "kernels");
      rep.planes = Field<std::size_t>(p, "planes");
      rep.selected = Field<std::size_t>(p, "selected");
      rep.occupied_bins = Field<std::size_t>(p, "occupied_bins");
      rep.residuals = Field<std::size_t>(p, "residuals");
      rep.cost_before = Field<double>(p, "cost_before");
      rep.cost_after = Field<double>(p, "cost_after");
      rep.solver_iterations = Field<int>(p, "solver_iterations");
      if (const YAML::Node e = p["estimate"]) rep.estimate = ReadExtrinsicValues(e);
      rep.time_offset_s = Field<double>(p, "time_offset_s");
      rep.seconds = Field<double>(p, "seconds");
      rep.iteration_costs = Field<std::vector<double>>(p, "iteration_costs");
      r.passes.push_back(rep);
    }
  }
  if (const YAML::Node d = c["diagnostics"]) {
    r.diagnostics.kernels = Field<std::size_t>(d, "kernels");
    r.diagnostics.normals_before = NormalsFromHistogram(d["normals_before"]);
    r.diagnostics.normals_after = NormalsFromHistogram(d["normals_after"]);
  }
  if (c["verdict"]) r.verdict = NamedValue<Verdict>(c["verdict"], "calibration.verdict");
  if (const YAML::Node h = c["hints"]; h && h.IsSequence())
    for (const YAML::Node& item : h) r.hints.push_back(item.as<std::string>());
  if (const YAML::Node w = c["warnings"]; w && w.IsSequence())
    for (const YAML::Node& item : w) r.warnings.push_back(item.as<std::string>());
  return r;
}

}  // namespace

CalibrationResult ReadResult(const std::string& path) {
  return WithSource(path, [&] {
    const std::string text = ReadText(path);
    try {
      return ParseResultText(text);
    } catch (const YAML::Exception& e) {
      // A value of the wrong kind (as<>() of a map, a key that is a list, ...).
      throw Error(ErrorCode::kParse, "malformed result" + AtLine(e.mark) + ": " + e.msg);
    }
  });
}

}  // namespace limo
