// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Private to the io layer: what the rig document lends the result document. A result file is
// a rig file with more sections (WriteRigSections, ParseRigNode), and its initial rig and pass
// estimates are written with the rig's extrinsic table (ExtrinsicFields).

#include <string>

#include "io/yaml.hpp"
#include "limo/core/types.hpp"

namespace limo::detail {

/// A number of a rig section: its bound and what to tell a user who gets it wrong.
struct NumberKey {
  const char* key;
  const char* unit;        ///< "deg" (stored in radians), "m" or "s"
  double max_abs;          ///< |value| <= max_abs, in `unit`
  const char* range_hint;  ///< after an out-of-range value
  const char* write;       ///< after "is missing: write"; null: optional, default 0
};

inline constexpr char kAngleHint[] =
    "angles are in degrees: write the same angle within that range";
inline constexpr char kMetresHint[] = "metres, not millimetres?";

inline constexpr NumberKey kRollKey{
    "roll_deg", "deg", 180.0, kAngleHint, "the roll about x in degrees, e.g. roll_deg: 0.0"};
inline constexpr NumberKey kPitchKey{
    "pitch_deg", "deg", 180.0, kAngleHint, "the pitch about y in degrees, e.g. pitch_deg: -60.0"};
inline constexpr NumberKey kYawKey{
    "yaw_deg", "deg", 360.0, kAngleHint, "the yaw about z in degrees (fixed), e.g. yaw_deg: 0.0"};
inline constexpr NumberKey kXKey{
    "x_m", "m", 2.0, kMetresHint, "the x offset in metres, e.g. x_m: 0.0"};
inline constexpr NumberKey kYKey{
    "y_m", "m", 2.0, kMetresHint, "the y offset in metres, e.g. y_m: 0.0"};
inline constexpr NumberKey kZKey{
    "z_m", "m", 2.0, kMetresHint, "the z offset in metres (fixed), e.g. z_m: 0.0"};

/// The extrinsic, one entry per number: a rig's six, or (`with_gauge` false: yaw and z are
/// held) the four a calibration estimates. V is called as v(NumberKey, double member).
template <class V, class E>
void ExtrinsicFields(V& v, E& e, bool with_gauge = true) {
  v(kRollKey, e.roll_rad);
  v(kPitchKey, e.pitch_rad);
  if (with_gauge) v(kYawKey, e.yaw_rad);
  v(kXKey, e.translation.x());
  v(kYKey, e.translation.y());
  if (with_gauge) v(kZKey, e.translation.z());
}

/// The value as written: degrees (FormatDegrees) for a "deg" key, else FormatDouble.
std::string NumberText(const NumberKey& k, double value);

/// Reads `section`.k, named `path`.k in messages, into *out (radians for degrees); false when
/// absent. Throws kParse for a value that is not a number, kInvalidInput for one that is not
/// finite or (with `strict`) outside +-k.max_abs.
bool ReadNumber(const YAML::Node& section,
                const std::string& path,
                const NumberKey& k,
                bool strict,
                double* out);

/// The rig's sections (extrinsic, motor, lidar) with their comments.
void WriteRigSections(Writer* w, const Rig& rig);

/// A rig from a parsed document: extrinsic and motor required, lidar optional, other top-level
/// sections ignored (a result file adds matrix, calibration, ...).
Rig ParseRigNode(const YAML::Node& root);

}  // namespace limo::detail
