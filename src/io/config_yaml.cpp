// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The config YAML: one table per section (the Fields overloads, section = struct, key = field),
// walked by the dump, the parse and the key check; defaults come only from the structs'
// initialisers. To add a field, add one line: v(key, member) for a number, bool, string or
// fixed list of numbers, v.Choice for an enum (by name), v.Section for a struct, v.List for a
// list of structs.

#include "limo/io/config_yaml.hpp"

#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "io/yaml.hpp"
#include "limo/core/error.hpp"

namespace limo {
namespace detail {
namespace {

// ---------------------------------------------------------------------------------------------
// The tables: the document's first, then its sections' in the order they are written.
// ---------------------------------------------------------------------------------------------

template <class S, class T>
using IfIs = std::enable_if_t<std::is_same_v<std::remove_const_t<S>, T>>;

template <class V, class S>
IfIs<S, CalibrationConfig> Fields(V& v, S& c) {
  v("method", c.method);
  v("seed", c.seed);
  v.Section("input", c.input);
  v.Section("preprocess", c.preprocess);
  v.Section("kernels", c.kernels);
  v.Section("neighbors", c.neighbors);
  v.Section("plane", c.plane);
  v.Section("homogenize", c.homogenize);
  v.Section("correspondences", c.correspondences);
  v.Section("solver", c.solver);
  v.Section("outer", c.outer);
  v.Section("starts", c.starts);
  v.Section("observability", c.observability);
}

template <class V, class S>
IfIs<S, InputConfig> Fields(V& v, S& c) {
  v("start_s", c.start_s);
  v("duration_s", c.duration_s);
  v("max_points", c.max_points);
  v("max_uncovered_fraction", c.max_uncovered_fraction);
}

template <class V, class S>
IfIs<S, CropBox> Fields(V& v, S& c) {
  v.Choice("frame", c.frame);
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
  v.List("crop_boxes", c.crop_boxes);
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
  v.Choice("spectrum", c.spectrum);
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
  v.Choice("pairing", c.pairing);
  v("pairs_per_point", c.pairs_per_point);
  v("max_pairs_per_plane", c.max_pairs_per_plane);
}

template <class V, class S>
IfIs<S, SolverConfig> Fields(V& v, S& c) {
  v("huber_m", c.huber_m);
  v("max_iterations", c.max_iterations);
  v("function_tolerance", c.function_tolerance);
  v("step_sigma_tolerance", c.step_sigma_tolerance);
  v("threads", c.threads);
  v.Choice("time_offset", c.time_offset);
  v("min_speed_variation", c.min_speed_variation);
  v("max_time_offset_step_s", c.max_time_offset_step_s);
  v.Choice("refine_solver", c.refine_solver);
  v.Choice("pair_solver", c.pair_solver);
  v("score_bin_deg", c.score_bin_deg);
}

template <class V, class S>
IfIs<S, LevelConfig> Fields(V& v, S& c) {
  v("voxel_size_m", c.voxel_size_m);
  v("sample_fraction", c.sample_fraction);
  v("max_outer_iterations", c.max_outer_iterations);
  v.Choice("residual", c.residual);
  v.Choice("neighborhood", c.neighborhood);
  v("homogenize", c.homogenize);
  v("sigma_tolerance", c.sigma_tolerance);
}

template <class V, class S>
IfIs<S, OuterLoopConfig> Fields(V& v, S& c) {
  v.List("levels", c.levels);
  v("relative_cost_tolerance", c.relative_cost_tolerance);
  v("rotation_tolerance_deg", c.rotation_tolerance_deg);
  v("translation_tolerance_m", c.translation_tolerance_m);
}

template <class V, class S>
IfIs<S, StartsConfig> Fields(V& v, S& c) {
  v("count", c.count);
  v("spread_deg", c.spread_deg);
  v("spread_m", c.spread_m);
  v("agree_deg", c.agree_deg);
  v("agree_m", c.agree_m);
  v("confirm_sigmas", c.confirm_sigmas);
}

template <class V, class S>
IfIs<S, ObservabilityConfig> Fields(V& v, S& c) {
  v.Choice("covariance", c.covariance);
  v("cluster_size_m", c.cluster_size_m);
  v("sigma_scale", c.sigma_scale);
  v("weak_rotation_deg", c.weak_rotation_deg);
  v("weak_translation_m", c.weak_translation_m);
  v("weak_time_offset_s", c.weak_time_offset_s);
  v("unconstrained_factor", c.unconstrained_factor);
  v("min_translation_sensitivity", c.min_translation_sensitivity);
  v("min_rotation_sensitivity", c.min_rotation_sensitivity);
  v("min_rotation_deg", c.min_rotation_deg);
}

/// A fixed-size list of scalars, e.g. a 3-vector (`min_m: [x, y, z]`).
template <class T>
struct IsArray : std::false_type {};
template <class T, std::size_t N>
struct IsArray<std::array<T, N>> : std::true_type {};

/// List items small enough to be written on one line: `[{frame: base, min_m: [...], ...}]`.
template <class T>
constexpr bool kFlowItems = std::is_same_v<T, CropBox>;

// ---------------------------------------------------------------------------------------------
// Dump.
// ---------------------------------------------------------------------------------------------

/// A scalar, or a fixed array as `[a, b, c]`.
template <class T>
std::string ValueText(const T& value) {
  if constexpr (IsArray<T>::value) {
    return FlowList(value);
  } else {
    return ToYaml(value);
  }
}

/// One table as a flow map, `{key: value, ...}` (scalars and fixed arrays only).
class FlowMapVisitor {
 public:
  template <class T>
  void operator()(const char* name, const T& value) {
    Add(name, ValueText(value));
  }
  template <class E>
  void Choice(const char* name, E value) {
    Add(name, ToYaml(value));
  }
  std::string Take() { return text_.empty() ? "{}" : text_ + "}"; }

 private:
  void Add(const char* name, const std::string& text) {
    text_ += std::string(text_.empty() ? "{" : ", ") + name + ": " + text;
  }
  std::string text_;
};

class DumpVisitor {
 public:
  explicit DumpVisitor(Writer* w) : w_(w) {}
  template <class T>
  void operator()(const char* name, const T& value) {
    w_->Value(name, ValueText(value));
  }
  template <class E>
  void Choice(const char* name, E value) {
    w_->Value(name, ToYaml(value));
  }
  template <class S>
  void Section(const char* name, const S& s) {
    w_->Open(name);
    Fields(*this, s);
    w_->Close();
  }
  template <class T>
  void List(const char* name, const std::vector<T>& list) {
    if constexpr (kFlowItems<T>) {
      std::string text = "[";
      for (std::size_t i = 0; i < list.size(); ++i) {
        FlowMapVisitor item;
        Fields(item, list[i]);
        text += (i ? ", " : "") + item.Take();
      }
      w_->Value(name, text + "]");
    } else {
      w_->List(name, list, "", [this](const T& item) { Fields(*this, item); });
    }
  }

 private:
  Writer* w_;
};

// ---------------------------------------------------------------------------------------------
// Parse: walks the same tables as the dump.
// ---------------------------------------------------------------------------------------------

struct NameVisitor {
  std::vector<std::string> names;
  template <class... A>
  void operator()(const char* name, A&&...) {
    names.emplace_back(name);
  }
  template <class... A>
  void Choice(const char* name, A&&...) {
    names.emplace_back(name);
  }
  template <class... A>
  void Section(const char* name, A&&...) {
    names.emplace_back(name);
  }
  template <class... A>
  void List(const char* name, A&&...) {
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

/// A value found under its key: the node, the key's position and its path, for messages.
struct Located {
  YAML::Node node;
  YAML::Mark mark;
  std::string path;
};

template <class T>
void ParseScalar(const Located& at, T* out) {
  static_assert(!std::is_enum_v<T>, "an enum is a v.Choice entry");
  Decode(at.node, at.mark, at.path, ErrorCode::kInvalidConfig, out);
}

/// Exactly N scalars, `[a, b, c]`.
template <class T, std::size_t N>
void ParseArray(const Located& at, std::array<T, N>* out) {
  const std::string expected = "a list of " + std::to_string(N) + " numbers";
  if (!at.node.IsSequence()) {
    throw WrongType(ErrorCode::kInvalidConfig, at.path, at.mark, at.node, expected);
  }
  if (at.node.size() != N) {
    throw Error(ErrorCode::kInvalidConfig,
                "wrong length of '" + at.path + "'" + AtLine(at.mark) + ": expected " + expected +
                    ", got " + std::to_string(at.node.size()));
  }
  std::array<T, N> parsed{};
  for (std::size_t i = 0; i < N; ++i) {
    const YAML::Node entry = at.node[i];
    ParseScalar({entry, entry.Mark(), at.path + "[" + std::to_string(i) + "]"}, &parsed[i]);
  }
  *out = parsed;
}

template <class T>
void ParseValue(const Located& at, T* out) {
  if constexpr (IsArray<T>::value) {
    ParseArray(at, out);
  } else {
    ParseScalar(at, out);
  }
}

/// An enum by the name its FromString reads.
template <class E>
void ParseChoice(const Located& at, E* out) {
  std::string name;
  ParseScalar(at, &name);
  try {
    FromString(name, out);
  } catch (const Error& e) {
    throw Error(ErrorCode::kInvalidConfig, "'" + at.path + "'" + AtLine(at.mark) + ": " + e.what());
  }
}

template <class S>
void ParseSection(const Located& at, S* s);
template <class T>
void ParseList(const Located& at, std::vector<T>* list);

class ParseVisitor {
 public:
  ParseVisitor(const YAML::Node& map, std::string path) : map_(map), path_(std::move(path)) {}
  template <class T>
  void operator()(const char* name, T& value) {
    if (const auto at = Get(name)) ParseValue(*at, &value);
  }
  template <class E>
  void Choice(const char* name, E& value) {
    if (const auto at = Get(name)) ParseChoice(*at, &value);
  }
  template <class S>
  void Section(const char* name, S& s) {
    if (const auto at = Get(name)) ParseSection(*at, &s);
  }
  template <class T>
  void List(const char* name, std::vector<T>& list) {
    if (const auto at = Get(name)) ParseList(*at, &list);
  }

 private:
  /// The value under `name`; nothing when absent (absent keys keep the base value).
  std::optional<Located> Get(const char* name) const {
    const Lookup found = Find(map_, name);
    if (!found.present) return std::nullopt;
    return Located{found.value, found.mark, Join(path_, name)};
  }
  YAML::Node map_;
  std::string path_;
};

template <class S>
void ParseSection(const Located& at, S* s) {
  if (at.node.IsNull()) return;  // "solver:" with every key commented out
  if (!at.node.IsMap())
    throw WrongType(ErrorCode::kInvalidConfig, at.path, at.mark, at.node, "a map");
  RejectUnknownKeys(at.node, at.path, FieldNames<S>());
  ParseVisitor v(at.node, at.path);
  Fields(v, *s);
}

/// A list replaces the base list; each entry (a map) starts from the item type's defaults.
template <class T>
void ParseList(const Located& at, std::vector<T>* list) {
  if (!at.node.IsSequence()) {
    throw WrongType(ErrorCode::kInvalidConfig, at.path, at.mark, at.node, "a list");
  }
  std::vector<T> parsed;
  for (const auto& entry : at.node) {
    const Located item_at{entry, entry.Mark(), at.path + "[" + std::to_string(parsed.size()) + "]"};
    if (!entry.IsMap()) {
      throw WrongType(ErrorCode::kInvalidConfig, item_at.path, item_at.mark, entry, "a map");
    }
    T item{};
    ParseSection(item_at, &item);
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
  ParseSection({root, root.Mark(), ""}, &config);
  Validate(config);
  return config;
}

}  // namespace
}  // namespace detail

CalibrationConfig LoadConfig(const std::string& path, CalibrationConfig base) {
  return ParseConfig(detail::ReadText(path), std::move(base), path);
}

CalibrationConfig ParseConfig(const std::string& yaml_text,
                              CalibrationConfig base,
                              const std::string& source_name) {
  return detail::WithSource(source_name,
                            [&] { return detail::ParseConfigText(yaml_text, std::move(base)); });
}

std::string DumpConfig(const CalibrationConfig& config) {
  detail::Writer w;
  detail::DumpVisitor v(&w);
  detail::Fields(v, config);
  return w.Take();
}

}  // namespace limo
