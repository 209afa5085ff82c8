// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The calibrated parameters and the verdicts on them, as enums. Strings exist only at
/// the edges (YAML, CLI, report, ROS status): ToString gives them, FromString reads them back.

#include <array>
#include <cstddef>
#include <string>

namespace limo {

/// @brief A parameter the calibration estimates, in the order of the solver's tangent space.
/// yaw and z are gauge freedoms and never estimated.
enum class Parameter {
  kRoll,        ///< roll of T_motor_lidar [rad] (YAML: roll_deg)
  kPitch,       ///< pitch [rad] (YAML: pitch_deg)
  kX,           ///< x of t_motor_lidar [m] (YAML: x_m)
  kY,           ///< y [m] (YAML: y_m)
  kTimeOffset,  ///< encoder-to-LiDAR time offset [s] (YAML: time_offset_s), when estimated
};

/// @brief The four extrinsic parameters, always estimated; kTimeOffset follows when estimated.
inline constexpr std::array<Parameter, 4> kExtrinsicParameters = {
    Parameter::kRoll, Parameter::kPitch, Parameter::kX, Parameter::kY};
inline constexpr std::size_t kNumParameters = 5;

/// @brief Position of a parameter in the solver's order (and in Uncertainty's vectors).
constexpr std::size_t IndexOf(Parameter p) { return static_cast<std::size_t>(p); }
constexpr bool IsRotation(Parameter p) { return p == Parameter::kRoll || p == Parameter::kPitch; }
constexpr bool IsTranslation(Parameter p) { return p == Parameter::kX || p == Parameter::kY; }

/// @brief How well the scene constrains one parameter.
enum class ParameterVerdict {
  kOk,             ///< 1-sigma within ObservabilityConfig's bound
  kWeak,           ///< 1-sigma above the bound: usable with care
  kUnconstrained,  ///< the scene does not constrain it: held at its initial value
};

/// @brief The verdict on a whole calibration.
enum class Verdict {
  kUnknown,     ///< not assessed (a result read from a file without one)
  kOk,          ///< every parameter ok
  kWeak,        ///< some parameter weak, none unconstrained
  kDegenerate,  ///< some parameter unconstrained: the result must not be used as it is
};

/// @brief "roll_deg", "pitch_deg", "x_m", "y_m", "time_offset_s": the YAML key, which names the
/// unit the value is given in at the edges.
const char* ToString(Parameter p);
/// @brief "roll", "pitch", "x", "y", "time offset": for sentences.
const char* Label(Parameter p);
/// @brief "ok", "weak", "unconstrained".
const char* ToString(ParameterVerdict v);
/// @brief "unknown", "ok", "weak", "degenerate".
const char* ToString(Verdict v);
/// @brief Parse the names ToString gives. @return false if unknown.
bool FromString(const std::string& s, Parameter* p);
bool FromString(const std::string& s, ParameterVerdict* v);
bool FromString(const std::string& s, Verdict* v);

}  // namespace limo
