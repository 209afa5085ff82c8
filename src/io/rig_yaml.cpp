// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The rig YAML: one table per section (ExtrinsicFields, MotorFields, LidarFields), an entry per
// key, v(key and its rule, member, comment), walked by the writer (with the comments), by the
// reader (strictly: known keys only, required keys present, values in range) and for the list of
// known keys.

#include "limo/io/rig_yaml.hpp"

#include <cmath>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

#include "io/rig_fields.hpp"
#include "io/yaml.hpp"
#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"

namespace limo {
namespace detail {
namespace {

// ---------------------------------------------------------------------------------------------
// The table: a section per line of RigFields, a key per line of the section's fields.
// ---------------------------------------------------------------------------------------------

/// A top-level section of a rig.
struct RigSection {
  const char* name;
  const char* comment;    ///< on the section's line in a written rig
  const char* absent;     ///< the message when it is absent; null: optional
  const char* write_all;  ///< after "are missing: write" when several keys are
};

const RigSection kExtrinsicSection{
    "extrinsic",
    "T_motor_lidar: p_M = R p_L + t, R = Rz(yaw) Ry(pitch) Rx(roll)",
    "'extrinsic' is missing: write the initial guess, extrinsic: {roll_deg: 0.0, pitch_deg: "
    "-60.0, yaw_deg: 0.0, x_m: 0.0, y_m: 0.0, z_m: 0.0} (degrees, metres)",
    "all six, roll_deg, pitch_deg, yaw_deg in degrees and x_m, y_m, z_m in metres (0.0 where "
    "unknown)"};
const RigSection kMotorSection{"motor",
                               "",
                               "'motor' is missing: write the motor model, motor: {sign: 1, "
                               "units: rad} (sign 1 or -1; units rad, deg or counts)",
                               "sign: 1 or -1 and units: rad, deg or counts"};
const RigSection kLidarSection{"lidar", "how the LiDAR stream is recorded", nullptr, ""};

const NumberKey kOffsetKey{"offset_deg", "deg", 360.0, kAngleHint, nullptr};
const NumberKey kTimeOffsetKey{"time_offset_s", "s", 1.0, "seconds, not milliseconds?", nullptr};

/// Keys read by a rule of their own (ReadSign, ReadUnits, ReadCounts), a string, or an enum
/// value by name (`choices`: the names, for messages).
struct SignKey {
  const char* key;
};
struct UnitsKey {
  const char* key;
};
struct CountsKey {
  const char* key;
};
struct TextKey {
  const char* key;
};
struct ChoiceKey {
  const char* key;
  const char* choices;
};

/// motor: the motor model (MotorModel) and its bag stream (MotorStream).
template <class V, class R>
void MotorFields(V& v, R& rig) {
  v(SignKey{"sign"},
    rig.motor.sign,
    "theta = sign * angle + offset, counter-clockwise about +z of the base");
  v(kOffsetKey, rig.motor.offset_rad);
  v(kTimeOffsetKey,
    rig.motor.time_offset_s,
    "added to LiDAR point times before the encoder is looked up");
  v(UnitsKey{"units"}, rig.motor.units, "rad | deg | counts");
  v(CountsKey{"counts_per_rev"}, rig.motor, "for units: counts");
  v(TextKey{"topic"}, rig.motor_stream.topic, "bag topic; empty: the only motor topic");
  v(ChoiceKey{"stamp", "auto, header or receive"},
    rig.motor_stream.stamp,
    "auto | header | receive (bag input)");
  v(TextKey{"joint"}, rig.motor_stream.joint, "JointState joint; empty: the first");
}

/// lidar: how the LiDAR stream is recorded (LidarStream).
template <class V, class L>
void LidarFields(V& v, L& lidar) {
  v(TextKey{"topic"}, lidar.topic, "bag topic; empty: the only LiDAR topic");
  v(TextKey{"time_field"}, lidar.time_field, "per-point time field; empty: detected");
  v(ChoiceKey{"time_unit", "auto, s, ms, us or ns"}, lidar.time_unit, "auto | s | ms | us | ns");
  v(ChoiceKey{"time_reference", "auto, absolute or relative"},
    lidar.time_reference,
    "auto | absolute | relative");
  v(ChoiceKey{"livox_time_base", "header or timebase"},
    lidar.livox_time_base,
    "CustomMsg: header | timebase");
}

template <class V, class R>
void RigFields(V& v, R& rig) {
  v.Section(kExtrinsicSection, rig.extrinsic, [](auto& s, auto& e) { ExtrinsicFields(s, e); });
  v.Section(kMotorSection, rig, [](auto& s, auto& r) { MotorFields(s, r); });
  v.Section(kLidarSection, rig.lidar, [](auto& s, auto& l) { LidarFields(s, l); });
}

const std::pair<const char*, AngleUnits> kUnitNames[] = {
    {"rad", AngleUnits::kRad}, {"deg", AngleUnits::kDeg}, {"counts", AngleUnits::kCounts}};

const char* UnitsName(AngleUnits units) {
  for (const auto& [name, value] : kUnitNames) {
    if (value == units) return name;
  }
  return "?";
}

bool InDegrees(const NumberKey& k) { return std::strcmp(k.unit, "deg") == 0; }

// ---------------------------------------------------------------------------------------------
// Writing.
// ---------------------------------------------------------------------------------------------

class RigWriter {
 public:
  explicit RigWriter(Writer* w) : w_(w) {}
  template <class T, class F>
  void Section(const RigSection& s, const T& value, F fields) {
    w_->Open(s.name, s.comment);
    fields(*this, value);
    w_->Close();
  }
  void operator()(const NumberKey& k, double value, const char* comment = "") {
    w_->Value(k.key, NumberText(k, value), comment);
  }
  void operator()(const SignKey& k, int sign, const char* comment) {
    w_->Value(k.key, std::to_string(sign), comment);
  }
  void operator()(const UnitsKey& k, AngleUnits units, const char* comment) {
    w_->Value(k.key, UnitsName(units), comment);
  }
  void operator()(const CountsKey& k, const MotorModel& m, const char* comment) {
    w_->Value(k.key, std::to_string(m.counts_per_rev), comment);
  }
  void operator()(const TextKey& k, const std::string& text, const char* comment) {
    w_->Value(k.key, PlainOrQuoted(text), comment);
  }
  template <class E>
  void operator()(const ChoiceKey& k, E value, const char* comment) {
    w_->Value(k.key, ToString(value), comment);
  }

 private:
  Writer* w_;
};

// ---------------------------------------------------------------------------------------------
// Reading.
// ---------------------------------------------------------------------------------------------

/// The keys of a section's table, for the unknown-key check.
struct KeyNames {
  std::vector<std::string> names;
  template <class K, class... A>
  void operator()(const K& k, A&&...) {
    names.push_back(k.key);
  }
};

/// A required key that is absent, and what to write for it.
struct MissingKey {
  std::string path;
  std::string write;
};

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

/// motor.sign: 1 or -1 (false when absent).
bool ReadSign(const Lookup& found, const std::string& path, int* sign) {
  if (!found.present) return false;
  double value = 0.0;
  Decode(found.value, found.mark, path, ErrorCode::kParse, &value);
  if (value != 1.0 && value != -1.0) {
    throw Error(
        ErrorCode::kInvalidInput,
        "'" + path + "'" + AtLine(found.mark) + " must be 1 or -1, got " + found.value.Scalar());
  }
  *sign = static_cast<int>(value);
  return true;
}

/// motor.units: rad, deg or counts (false when absent).
bool ReadUnits(const Lookup& found, const std::string& path, AngleUnits* units) {
  if (!found.present) return false;
  std::string name;
  Decode(found.value, found.mark, path, ErrorCode::kParse, &name);
  for (const auto& [text, value] : kUnitNames) {
    if (name == text) {
      *units = value;
      return true;
    }
  }
  throw Error(
      ErrorCode::kInvalidInput,
      "'" + path + "'" + AtLine(found.mark) + " must be rad, deg or counts, got '" + name + "'");
}

/// motor.counts_per_rev: >= 0, and required (> 0) when the units are counts.
void ReadCounts(const Lookup& found,
                const std::string& path,
                const YAML::Mark& section_mark,
                MotorModel* m) {
  if (found.present) Decode(found.value, found.mark, path, ErrorCode::kParse, &m->counts_per_rev);
  if (m->counts_per_rev < 0) {
    throw Error(ErrorCode::kInvalidInput, "'" + path + "'" + AtLine(found.mark) + " must be >= 0");
  }
  if (m->units != AngleUnits::kCounts) return;
  if (!found.present) {
    RejectMissing({{path, "the encoder's counts per turn (units is counts), e.g. 65536"}},
                  "",
                  "motor",
                  section_mark);
  }
  if (m->counts_per_rev <= 0) {
    throw Error(ErrorCode::kInvalidInput,
                "'" + path + "'" + AtLine(found.mark) + " must be > 0 when motor.units is counts");
  }
}

/// One section, key by key; the required keys it lacks are reported together (Flush).
class SectionReader {
 public:
  SectionReader(const Lookup& section, const RigSection& spec)
      : node_(section.value), mark_(section.mark), spec_(spec) {}

  void operator()(const NumberKey& k, double& value, const char* = "") {
    if (!ReadNumber(node_, spec_.name, k, true, &value) && k.write) Missing(k.key, k.write);
  }
  void operator()(const SignKey& k, int& sign, const char*) {
    if (!ReadSign(Find(node_, k.key), Path(k.key), &sign)) {
      Missing(k.key, "1 or -1 (theta = sign * angle + offset)");
    }
  }
  void operator()(const UnitsKey& k, AngleUnits& units, const char*) {
    if (!ReadUnits(Find(node_, k.key), Path(k.key), &units)) Missing(k.key, "rad, deg or counts");
  }
  /// Depends on the units: the keys before it must be complete.
  void operator()(const CountsKey& k, MotorModel& m, const char*) {
    Flush();
    ReadCounts(Find(node_, k.key), Path(k.key), mark_, &m);
  }
  void operator()(const TextKey& k, std::string& text, const char*) {
    const Lookup found = Find(node_, k.key);
    if (found.present && !found.value.IsNull()) {
      Decode(found.value, found.mark, Path(k.key), ErrorCode::kParse, &text);
    }
  }
  /// An enum value named as its FromString reads it; absent keeps *value.
  template <class E>
  void operator()(const ChoiceKey& k, E& value, const char*) {
    const Lookup found = Find(node_, k.key);
    if (!found.present || found.value.IsNull()) return;
    std::string name;
    Decode(found.value, found.mark, Path(k.key), ErrorCode::kParse, &name);
    if (!FromString(name, &value)) {
      throw Error(ErrorCode::kInvalidInput,
                  "'" + Path(k.key) + "'" + AtLine(found.mark) + " must be " + k.choices +
                      ", got '" + name + "'");
    }
  }
  void Flush() {
    RejectMissing(missing_, spec_.write_all, spec_.name, mark_);
    missing_.clear();
  }

 private:
  std::string Path(const char* key) const { return Join(spec_.name, key); }
  void Missing(const char* key, const char* write) { missing_.push_back({Path(key), write}); }

  YAML::Node node_;
  YAML::Mark mark_;
  const RigSection& spec_;
  std::vector<MissingKey> missing_;
};

/// A top-level section: absent (present = false), or a map (null reads as an empty map).
Lookup FindSection(const YAML::Node& root, const std::string& name) {
  Lookup found = Find(root, name);
  if (!found.present) return found;
  if (found.value.IsNull()) found.value = YAML::Node(YAML::NodeType::Map);
  if (!found.value.IsMap()) {
    throw WrongType(ErrorCode::kParse, name, found.mark, found.value, "a map");
  }
  return found;
}

class RigReader {
 public:
  explicit RigReader(const YAML::Node& root) : root_(root) {}
  template <class T, class F>
  void Section(const RigSection& s, T& value, F fields) {
    const Lookup found = FindSection(root_, s.name);
    if (!found.present) {
      if (s.absent) throw Error(ErrorCode::kInvalidInput, s.absent);
      return;
    }
    KeyNames keys;
    fields(keys, value);
    RejectUnknownKeys(found.value, s.name, keys.names, ErrorCode::kInvalidInput, true);
    SectionReader reader(found, s);
    fields(reader, value);
    reader.Flush();
  }

 private:
  YAML::Node root_;
};

}  // namespace

std::string NumberText(const NumberKey& k, double value) {
  return InDegrees(k) ? FormatDegrees(value) : FormatDouble(value);
}

bool ReadNumber(const YAML::Node& section,
                const std::string& path,
                const NumberKey& k,
                bool strict,
                double* out) {
  const std::string at = Join(path, k.key);
  const Lookup found = Find(section, k.key);
  if (!found.present) return false;
  double value = 0.0;
  Decode(found.value, found.mark, at, ErrorCode::kParse, &value);
  if (!std::isfinite(value)) {
    throw Error(ErrorCode::kInvalidInput, "'" + at + "'" + AtLine(found.mark) + " must be finite");
  }
  if (strict && std::abs(value) > k.max_abs) {
    const std::string bound = Format("%.17g", k.max_abs);
    throw Error(ErrorCode::kInvalidInput,
                "'" + at + "'" + AtLine(found.mark) + " is " + found.value.Scalar() +
                    ", outside [-" + bound + ", " + bound + "] " + k.unit + ": " + k.range_hint);
  }
  *out = InDegrees(k) ? DegToRad(value) : value;
  return true;
}

void WriteRigSections(Writer* w, const Rig& rig) {
  RigWriter v(w);
  RigFields(v, rig);
}

Rig ParseRigNode(const YAML::Node& root) {
  if (!root.IsNull() && !root.IsMap()) {
    throw Error(ErrorCode::kParse,
                "expected a map with 'extrinsic' and 'motor' sections, got " + Describe(root));
  }
  Rig rig;
  RigReader v(root);
  RigFields(v, rig);
  return rig;
}

}  // namespace detail

Rig ParseRig(const std::string& yaml_text, const std::string& source_name) {
  return detail::WithSource(source_name,
                            [&] { return detail::ParseRigNode(detail::LoadYaml(yaml_text)); });
}

Rig ReadRig(const std::string& path) { return ParseRig(detail::ReadText(path), path); }

std::string RigText(const Rig& rig) {
  detail::Writer w;
  detail::WriteRigSections(&w, rig);
  return w.Take();
}

void WriteRig(const std::string& path, const Rig& rig) { detail::WriteText(path, RigText(rig)); }

}  // namespace limo
