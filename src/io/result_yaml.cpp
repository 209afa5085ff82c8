// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The result YAML: a rig file (the rig document's sections first, so that --rig reads it), the
// matrix, then the calibration section. The calibration is one table per struct (the Fields
// overloads, an entry per key: v(key, member[, comment]) for a number, bool or list of numbers,
// v.Choice for an enum (by name), a typed entry such as v.Section, v.List or v.PerParameter for the
// rest), walked by the writer (with the comments) and by ReadResult. To add a field, add one line.

#include "limo/io/result_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "io/rig_fields.hpp"
#include "io/yaml.hpp"
#include "limo/core/error.hpp"
#include "limo/core/units.hpp"
#include "limo/io/config_yaml.hpp"

namespace limo {
namespace detail {
namespace {

// ---------------------------------------------------------------------------------------------
// The tables.
// ---------------------------------------------------------------------------------------------

template <class S, class T>
using IfIs = std::enable_if_t<std::is_same_v<std::remove_const_t<S>, T>>;

constexpr double kNormalBinDeg = 10.0;  ///< bins of the written normal histograms

/// calibration.counts: the point and primitive counts of CalibrationResult, in a section.
template <class R>
struct Counts {
  R& r;
};

/// One start of the first level: a row of StartsReport's begin, end and cost lists.
struct StartRun {
  Extrinsic begin;
  Extrinsic end;
  double cost = 0.0;
};

template <class V, class S>
IfIs<S, CalibrationResult> Fields(V& v, S& r) {
  v.Method("method");
  v.Fixed("gauge", "yaw and z held at their initial values");
  v("time_offset_estimated", r.time_offset_estimated);
  v.Quoted("time_offset_note", r.time_offset_note);
  v.Section("initial", r.initial, "the rig the run started from");
  v("converged", r.converged);
  v.Section("counts", Counts<S>{r});
  v("initial_cost", r.initial_cost);
  v("final_cost", r.final_cost);
  v("outer_iterations", r.outer_iterations);
  v("solver_iterations", r.solver_iterations);
  v("runtime_s", r.runtime_s);
  v.Timings("timings", r.timings, "[s] per stage", "[s] per stage, summed over passes");
  v.Choice(
      "verdict", r.verdict, "ok | weak | degenerate (some parameter unconstrained: do not use)");
  v.List("hints", r.hints);
  v.Section("uncertainty", r.uncertainty);
  v.Section("starts", r.starts, "the first level from several guesses (starts.count)");
  v.Recordings("recordings",
               r.recordings,
               "a joint calibration: what each recording contributes (information_share: its "
               "share of the information per parameter; stddev_alone: the 1-sigma it would give "
               "alone)");
  v.List("passes", r.passes, "one entry per outer pass");
  v.Section("diagnostics",
            r.diagnostics,
            "first pass: primitive normals before/after homogenization (Fig. 8)");
  v.List("warnings", r.warnings);
  v.Config("parameters", "the full configuration of the run (loadable with --config)");
}

/// calibration.initial: the rig's extrinsic (its six numbers) and time offset.
template <class V, class S>
IfIs<S, Rig> Fields(V& v, S& rig) {
  ExtrinsicFields(v, rig.extrinsic);
  v("time_offset_s", rig.motor.time_offset_s);
}

template <class V, class R>
void Fields(V& v, const Counts<R>& c) {
  v("input_points", c.r.input_points);
  v("used_points", c.r.used_points);
  v("dropped_range", c.r.dropped_range);
  v("dropped_no_encoder", c.r.dropped_no_encoder);
  v("dropped_speed", c.r.dropped_speed);
  v("dropped_crop", c.r.dropped_crop);
  v("kernels", c.r.kernels);
  v("planes", c.r.planes);
  v("selected", c.r.selected);
  v("residuals", c.r.residuals);
}

/// Per-parameter maps are keyed by the parameters' names.
template <class V, class S>
IfIs<S, Uncertainty> Fields(V& v, S& u) {
  v.PerParameter("stddev", u.parameters, u.stddev, "1 sigma, in the unit of the name");
  v.Quoted("covariance_model", u.covariance_model);
  v("clusters", u.clusters, "primitives' clusters of the cluster-robust covariance");
  v("bins", u.bins, "its motor-angle bins (two-way clustering; 0: none)");
  v.PerParameter("stddev_independent",
                 u.parameters,
                 u.stddev_independent,
                 "1 sigma if every residual were independent (smaller)");
  v("condition_number", u.condition_number);
  v("information_eigenvalues", u.information_eigenvalues);
  v.PerParameter("verdict", u.parameters, u.verdict, "ok | weak | unconstrained");
  v.PerParameter("sensitivity", u.parameters, u.sensitivity, "information per residual");
}

template <class V, class S>
IfIs<S, RecordingReport> Fields(V& v, S& r) {
  v.Quoted("name", r.name);
  v("input_points", r.input_points);
  v("used_points", r.used_points);
  v("rotation_deg", r.rotation_deg, "motor travel over the points used");
  v.Quoted("speed", r.speed);
  v("planes", r.planes, "final pass");
  v("selected", r.selected, "final pass");
  v("residuals", r.residuals, "final pass");
  v("noise_m", r.noise_m, "1 sigma of its residuals");
  v("weight", r.weight, "of its residuals in the joint solve (pooled variance / its own)");
  v("translation_held",
    r.translation_held,
    "its scene cannot see x and y: it constrains the rest only");
  v.PerParameter("information_share",
                 r.parameters,
                 r.information_share,
                 "of the joint information, per parameter (the recordings sum to 1)");
  v.PerParameter("sensitivity", r.parameters, r.sensitivity, "information per residual");
  v.PerParameter("stddev_alone", r.parameters, r.stddev_alone, "1 sigma from this one alone");
  v.PerParameter("verdict_alone", r.parameters, r.verdict_alone, "ok | weak | unconstrained");
}

template <class V, class S>
IfIs<S, StartsReport> Fields(V& v, S& s) {
  v("total", s.total);
  v("agreed", s.agreed, "ends agreeing with the chosen one, itself included");
  v("confirmed", s.confirmed, "of those: agreeing only at the final level");
  v("chosen", s.chosen, "went on to the next levels; 0 = the initial guess");
  v.Runs("runs", s, "[roll_deg, pitch_deg, x_m, y_m] where each began and ended");
}

/// Rounded to 1e-9 (deg, m): for reading, not for feeding back.
template <class V, class S>
IfIs<S, StartRun> Fields(V& v, S& run) {
  v.Rounded("begin", run.begin);
  v.Rounded("end", run.end);
  v("cost_per_residual", run.cost, "NaN: the start failed");
}

template <class V, class S>
IfIs<S, PassReport> Fields(V& v, S& p) {
  v("level", p.level);
  v("voxel_size_m", p.voxel_size_m);
  v("points", p.points);
  v("k", p.k);
  v("kernels", p.kernels);
  v("planes", p.planes);
  v("selected", p.selected);
  v("occupied_bins", p.occupied_bins);
  v("residuals", p.residuals);
  v("cost_before", p.cost_before);
  v("cost_after", p.cost_after);
  v("solver_iterations", p.solver_iterations);
  v.Section("estimate", p.estimate);
  v("time_offset_s", p.time_offset_s);
  v("seconds", p.seconds);
  v("step_sigmas", p.step_sigmas, "largest parameter change in its 1-sigma");
  v("unchanged", p.unchanged, "the primitives of the pass before: not solved again");
  v("iteration_costs", p.iteration_costs, "at the start and after each");
}

/// A pass's estimate: the four estimated numbers (yaw and z are held).
template <class V, class S>
IfIs<S, Extrinsic> Fields(V& v, S& e) {
  ExtrinsicFields(v, e, /*with_gauge=*/false);
}

template <class V, class S>
IfIs<S, Diagnostics> Fields(V& v, S& d) {
  v("kernels", d.kernels);
  v.Normals("normals_before", d.normals_before);
  v.Normals("normals_after", d.normals_after);
}

template <class V, class S>
IfIs<S, NormalHistogram> Fields(V& v, S& h) {
  v("bin_deg", h.bin_deg);
  v("theta_bins", h.theta_bins, "theta = acos(|n_z|), 0..90 deg");
  v("phi_bins", h.phi_bins, "phi = atan2(n_y, n_x), -180..180 deg");
  v("total", h.total);
  v("counts", h.counts, "theta-major");
}

template <class T>
constexpr bool kIsList = false;
template <class T>
constexpr bool kIsList<std::vector<T>> = true;

// ---------------------------------------------------------------------------------------------
// Writing.
// ---------------------------------------------------------------------------------------------

class ResultWriter {
 public:
  ResultWriter(Writer* w, const CalibrationConfig& config) : w_(w), config_(config) {}

  /// A scalar, or a list of scalars on one line.
  template <class T>
  void operator()(const char* key, const T& value, const char* comment = "") {
    if constexpr (kIsList<T>) {
      w_->Value(key, FlowList(value), comment);
    } else {
      w_->Value(key, ToYaml(value), comment);
    }
  }
  void operator()(const NumberKey& k, double value) { w_->Value(k.key, NumberText(k, value)); }
  template <class E>
  void Choice(const char* key, E value, const char* comment = "") {
    w_->Value(key, ToYaml(value), comment);
  }
  /// A string always quoted (free text).
  void Quoted(const char* key, const std::string& text) { w_->Value(key, Quote(text)); }
  /// Written only, not read back: a constant, the config's method and the whole config.
  void Fixed(const char* key, const char* text) { w_->Value(key, Quote(text)); }
  void Method(const char* key) { w_->Value(key, PlainOrQuoted(config_.method)); }
  void Config(const char* key, const char* comment) {
    w_->Open(key, comment);
    w_->Block(DumpConfig(config_));
    w_->Close();
  }
  template <class S>
  void Section(const char* key, const S& s, const char* comment = "") {
    w_->Open(key, comment);
    Fields(*this, s);
    w_->Close();
  }
  /// Items that are tables, or strings (quoted); `[]` when empty.
  template <class T>
  void List(const char* key, const std::vector<T>& items, const char* comment = "") {
    w_->List(key, items, comment, [this](const T& item) { Item(item); });
  }
  /// Written for a joint calibration only (one recording: the result says it all already).
  void Recordings(const char* key,
                  const std::vector<RecordingReport>& recordings,
                  const char* comment) {
    if (recordings.size() > 1) List(key, recordings, comment);
  }
  void Timings(const char* key,
               const std::vector<StageTiming>& timings,
               const char* empty_comment,
               const char* comment) {
    std::vector<std::pair<std::string, std::string>> entries;
    for (const auto& t : timings) entries.emplace_back(PlainOrQuoted(t.name), ToYaml(t.seconds));
    Map(key, entries, timings.empty() ? empty_comment : comment);
  }
  template <class T>
  void PerParameter(const char* key,
                    const std::vector<Parameter>& names,
                    const std::vector<T>& values,
                    const char* comment) {
    std::vector<std::pair<std::string, std::string>> entries;
    for (std::size_t i = 0; i < std::min(names.size(), values.size()); ++i) {
      entries.emplace_back(ToYaml(names[i]), ToYaml(values[i]));
    }
    Map(key, entries, comment);
  }
  void Normals(const char* key, const std::vector<Eigen::Vector3f>& normals) {
    Section(key, HistogramOfNormals(normals, kNormalBinDeg));
  }
  void Runs(const char* key, const StartsReport& s, const char* comment) {
    std::vector<StartRun> runs;
    const std::size_t n = std::min({s.begin.size(), s.end.size(), s.cost.size()});
    for (std::size_t i = 0; i < n; ++i) runs.push_back({s.begin[i], s.end[i], s.cost[i]});
    List(key, runs, comment);
  }
  void Rounded(const char* key, const Extrinsic& e) {
    const auto r = [](double v) { return std::round(v * 1e9) / 1e9 + 0.0; };
    w_->Value(key,
              FlowList(std::vector<double>{r(RadToDeg(e.roll_rad)),
                                           r(RadToDeg(e.pitch_rad)),
                                           r(e.translation.x()),
                                           r(e.translation.y())}));
  }

 private:
  void Item(const std::string& text) { w_->Scalar(Quote(text)); }
  template <class S>
  void Item(const S& s) {
    Fields(*this, s);
  }
  /// `key: {}` when empty, else one `name: value` line per entry.
  void Map(const char* key,
           const std::vector<std::pair<std::string, std::string>>& entries,
           const char* comment) {
    if (entries.empty()) {
      w_->Value(key, "{}", comment);
      return;
    }
    w_->Open(key, comment);
    for (const auto& [name, value] : entries) w_->Value(name, value);
    w_->Close();
  }

  Writer* w_;
  const CalibrationConfig& config_;
};

void WriteMatrix(Writer* w, const Extrinsic& e) {
  const Eigen::Matrix4d T = e.Transform().matrix();
  w->Open("matrix", "T_motor_lidar, 4x4 row-major: p_M = T p_L");
  for (int r = 0; r < 4; ++r)
    w->Item(FlowList(std::vector<double>{T(r, 0), T(r, 1), T(r, 2), T(r, 3)}));
  w->Close();
}

// ---------------------------------------------------------------------------------------------
// Reading.
// ---------------------------------------------------------------------------------------------

/// `key` of `n` as a T; absent or null: `fallback`.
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

/// An enum written by its ToString name; anything else is a parse error naming the key.
template <typename E>
E NamedValue(const YAML::Node& n, const std::string& what) {
  const std::string name = n.as<std::string>();
  E v{};
  if (!FromString(name, &v))
    throw Error(ErrorCode::kParse, what + ": unknown value '" + name + "'" + AtLine(n.Mark()));
  return v;
}

/// A count of a histogram read from a file (negative counts are none).
std::size_t CountOf(int c) { return static_cast<std::size_t>(std::max(0, c)); }

/// The normals a histogram holds; throws unless its counts fill its bins and hold a sane number
/// of normals (the counts come from the file: a few bytes must not ask for gigabytes of normals).
std::size_t CheckedTotal(const NormalHistogram& h) {
  const std::size_t nt = CountOf(h.theta_bins), np = CountOf(h.phi_bins);
  if (nt == 0 || np == 0 || h.counts.size() != nt * np)
    throw Error(ErrorCode::kParse, "diagnostics: a normal histogram does not fill its bins");
  constexpr std::size_t kMaxNormals = std::size_t{1} << 24;
  std::size_t total = 0;
  for (const int c : h.counts) total += CountOf(c);
  if (total > kMaxNormals)
    throw Error(ErrorCode::kParse,
                "diagnostics: a normal histogram holds " + std::to_string(total) +
                    " normals (at most " + std::to_string(kMaxNormals) + ")");
  return total;
}

/// The normals of a histogram, one per count at its bin's centre.
std::vector<Eigen::Vector3f> NormalsOf(const NormalHistogram& h) {
  std::vector<Eigen::Vector3f> out;
  out.reserve(CheckedTotal(h));
  const std::size_t nt = CountOf(h.theta_bins), np = CountOf(h.phi_bins);
  for (std::size_t t = 0; t < nt; ++t) {
    for (std::size_t p = 0; p < np; ++p) {
      const double theta = DegToRad((static_cast<double>(t) + 0.5) * h.bin_deg);
      const double phi = DegToRad(-180.0 + (static_cast<double>(p) + 0.5) * h.bin_deg);
      const Eigen::Vector3f n(static_cast<float>(std::sin(theta) * std::cos(phi)),
                              static_cast<float>(std::sin(theta) * std::sin(phi)),
                              static_cast<float>(std::cos(theta)));
      out.insert(out.end(), CountOf(h.counts[t * np + p]), n);
    }
  }
  return out;
}

/// Reads one map of the calibration section. Absent or null keys keep the member's value; a
/// section or list of the wrong kind is a parse error naming it.
class ResultReader {
 public:
  ResultReader(const YAML::Node& map, std::string path) : map_(map), path_(std::move(path)) {}

  template <class T>
  void operator()(const char* key, T& value, const char* /*comment*/ = "") {
    static_assert(!std::is_enum_v<T>, "an enum is a v.Choice entry");
    value = Field<T>(map_, key, value);
  }
  void operator()(const NumberKey& k, double& value) { ReadNumber(map_, path_, k, false, &value); }
  template <class E>
  void Choice(const char* key, E& value, const char* /*comment*/ = "") {
    const YAML::Node n = map_[key];
    if (n && !n.IsNull()) value = NamedValue<E>(n, Join(path_, key));
  }
  void Quoted(const char* key, std::string& text) { text = Field<std::string>(map_, key, text); }
  void Fixed(const char* /*key*/, const char* /*text*/) {}
  void Method(const char* /*key*/) {}
  void Config(const char* /*key*/, const char* /*comment*/) {}
  /// @return whether the section is there.
  template <class S>
  bool Section(const char* key, S&& s, const char* /*comment*/ = "") {
    YAML::Node n;
    if (!Child(key, YAML::NodeType::Map, "a map", &n)) return false;
    ResultReader r(n, Join(path_, key));
    Fields(r, s);
    return true;
  }
  template <class T>
  void List(const char* key, std::vector<T>& items, const char* /*comment*/ = "") {
    YAML::Node n;
    if (!Child(key, YAML::NodeType::Sequence, "a list", &n)) return;
    std::vector<T> parsed;
    for (const YAML::Node& item : n) {
      parsed.push_back(Item<T>(item, Join(path_, key) + "[" + std::to_string(parsed.size()) + "]"));
    }
    items = std::move(parsed);
  }
  void Recordings(const char* key, std::vector<RecordingReport>& recordings, const char* c) {
    List(key, recordings, c);
  }
  void Timings(const char* key, std::vector<StageTiming>& timings, const char*, const char*) {
    YAML::Node n;
    if (!Child(key, YAML::NodeType::Map, "a map", &n)) return;
    timings.clear();
    for (const auto& kv : n)
      timings.push_back({kv.first.as<std::string>(), kv.second.as<double>()});
  }
  /// The first map read gives the names (when they are not known yet).
  template <class T>
  void PerParameter(const char* key,
                    std::vector<Parameter>& names,
                    std::vector<T>& values,
                    const char* /*comment*/) {
    YAML::Node n;
    if (!Child(key, YAML::NodeType::Map, "a map", &n)) return;
    const std::string path = Join(path_, key);
    std::vector<Parameter> keys;
    values.clear();
    for (const auto& kv : n) {
      keys.push_back(NamedValue<Parameter>(kv.first, path + " key"));
      values.push_back(Value<T>(kv.second, path));
    }
    if (names.empty()) names = keys;
  }
  void Normals(const char* key, std::vector<Eigen::Vector3f>& normals) {
    NormalHistogram h;
    if (Section(key, h)) normals = NormalsOf(h);
  }
  void Runs(const char* key, StartsReport& s, const char* comment) {
    std::vector<StartRun> runs;
    List(key, runs, comment);
    s.begin.clear();
    s.end.clear();
    s.cost.clear();
    for (const StartRun& run : runs) {
      s.begin.push_back(run.begin);
      s.end.push_back(run.end);
      s.cost.push_back(run.cost);
    }
  }
  void Rounded(const char* key, Extrinsic& e) {
    const auto v = Field<std::vector<double>>(map_, key);
    if (v.empty()) return;
    if (v.size() != 4) {
      throw Error(ErrorCode::kParse,
                  "'" + Join(path_, key) + "': expected [roll_deg, pitch_deg, x_m, y_m]");
    }
    e.roll_rad = DegToRad(v[0]);
    e.pitch_rad = DegToRad(v[1]);
    e.translation.x() = v[2];
    e.translation.y() = v[3];
  }

 private:
  /// map_[key] when present and not null; of another kind than `type`, a parse error.
  bool Child(const char* key,
             YAML::NodeType::value type,
             const char* expected,
             YAML::Node* out) const {
    const YAML::Node n = map_[key];
    if (!n || n.IsNull()) return false;
    if (n.Type() != type)
      throw WrongType(ErrorCode::kParse, Join(path_, key), n.Mark(), n, expected);
    *out = n;
    return true;
  }
  template <class T>
  static T Item(const YAML::Node& item, const std::string& path) {
    if constexpr (std::is_same_v<T, std::string>) {
      return item.as<std::string>();
    } else {
      if (!item.IsMap()) throw WrongType(ErrorCode::kParse, path, item.Mark(), item, "a map");
      T parsed{};
      ResultReader r(item, path);
      Fields(r, parsed);
      return parsed;
    }
  }
  template <class T>
  static T Value(const YAML::Node& n, const std::string& path) {
    if constexpr (std::is_enum_v<T>) {
      return NamedValue<T>(n, path);
    } else {
      return n.as<T>();
    }
  }

  const YAML::Node map_;  // const: operator[] must not add keys
  std::string path_;
};

CalibrationResult ParseResultText(const std::string& text) {
  const YAML::Node root = LoadYaml(text);
  CalibrationResult r;
  r.rig = ParseRigNode(root);
  const YAML::Node c = root["calibration"];
  if (!c || !c.IsMap())
    throw Error(ErrorCode::kParse, "no 'calibration' section: not a result file");
  r.initial = r.rig;
  ResultReader v(c, "calibration");
  Fields(v, r);
  return r;
}

}  // namespace
}  // namespace detail

std::string ResultText(const CalibrationResult& result, const CalibrationConfig& config) {
  detail::Writer w;
  w.Comment("limo-calib result; readable as a rig file (--rig)");
  detail::WriteRigSections(&w, result.rig);
  detail::WriteMatrix(&w, result.rig.extrinsic);
  detail::ResultWriter v(&w, config);
  v.Section("calibration", result);
  return w.Take();
}

void WriteResult(const std::string& path,
                 const CalibrationResult& result,
                 const CalibrationConfig& config) {
  detail::WriteText(path, ResultText(result, config));
}

CalibrationResult ReadResult(const std::string& path) {
  return detail::WithSource(path, [&] {
    const std::string text = detail::ReadText(path);
    try {
      return detail::ParseResultText(text);
    } catch (const YAML::Exception& e) {
      // A value of the wrong kind (as<>() of a map, a key that is a list, ...).
      throw Error(ErrorCode::kParse, "malformed result" + detail::AtLine(e.mark) + ": " + e.msg);
    }
  });
}

}  // namespace limo
