// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/core/parameters.hpp"

#include "limo/core/enum_names.hpp"

namespace limo {
namespace {

using detail::NameOf;
using detail::ValueOf;

constexpr std::pair<const char*, Parameter> kParameterNames[] = {
    {"roll_deg", Parameter::kRoll},
    {"pitch_deg", Parameter::kPitch},
    {"x_m", Parameter::kX},
    {"y_m", Parameter::kY},
    {"time_offset_s", Parameter::kTimeOffset},
};
constexpr std::pair<const char*, Parameter> kParameterLabels[] = {
    {"roll", Parameter::kRoll},
    {"pitch", Parameter::kPitch},
    {"x", Parameter::kX},
    {"y", Parameter::kY},
    {"time offset", Parameter::kTimeOffset},
};
constexpr std::pair<const char*, ParameterVerdict> kParameterVerdictNames[] = {
    {"ok", ParameterVerdict::kOk},
    {"weak", ParameterVerdict::kWeak},
    {"unconstrained", ParameterVerdict::kUnconstrained},
};
constexpr std::pair<const char*, Verdict> kVerdictNames[] = {
    {"unknown", Verdict::kUnknown},
    {"ok", Verdict::kOk},
    {"weak", Verdict::kWeak},
    {"degenerate", Verdict::kDegenerate},
};

}  // namespace

const char* ToString(Parameter p) { return NameOf(kParameterNames, p); }
const char* Label(Parameter p) { return NameOf(kParameterLabels, p); }
const char* ToString(ParameterVerdict v) { return NameOf(kParameterVerdictNames, v); }
const char* ToString(Verdict v) { return NameOf(kVerdictNames, v); }
bool FromString(const std::string& s, Parameter* p) { return ValueOf(kParameterNames, s, p); }
bool FromString(const std::string& s, ParameterVerdict* v) {
  return ValueOf(kParameterVerdictNames, s, v);
}
bool FromString(const std::string& s, Verdict* v) { return ValueOf(kVerdictNames, s, v); }

}  // namespace limo
