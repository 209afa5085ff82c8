// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The verdict on a result and what to do about it (docs/trust.md).

#include "limo/pipeline/diagnose.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <string>

#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "pipeline/outer_loop.hpp"

namespace limo {
namespace {

// The uncertainty looked up by parameter (a parameter not estimated: ok, sigma 0).
struct ByParameter {
  const Uncertainty& u;
  ParameterVerdict Verdict(Parameter p) const {
    const int i = u.Find(p);
    return i >= 0 && static_cast<std::size_t>(i) < u.verdict.size() ? u.verdict[i]
                                                                    : ParameterVerdict::kOk;
  }
  double Stddev(Parameter p) const {
    const int i = u.Find(p);
    return i >= 0 && static_cast<std::size_t>(i) < u.stddev.size() ? u.stddev[i] : 0.0;
  }
  double Sensitivity(Parameter p) const {
    const int i = u.Find(p);
    return i >= 0 && static_cast<std::size_t>(i) < u.sensitivity.size() ? u.sensitivity[i] : 1.0;
  }
};

const char* Constrained(ParameterVerdict v) {
  return v == ParameterVerdict::kWeak ? "weakly constrained" : "not constrained";
}

Verdict Overall(const Uncertainty& u) {
  bool any_weak = false, any_unconstrained = u.verdict.empty();
  for (const ParameterVerdict v : u.verdict) {
    any_weak = any_weak || v == ParameterVerdict::kWeak;
    any_unconstrained = any_unconstrained || v == ParameterVerdict::kUnconstrained;
  }
  return any_unconstrained ? Verdict::kDegenerate : any_weak ? Verdict::kWeak : Verdict::kOk;
}

// Translation needs planes with a horizontal normal component (walls, boxes, pillars).
void TranslationHints(const ByParameter& by,
                      double rotation_deg,
                      const ObservabilityConfig& config,
                      std::vector<std::string>* hints) {
  const double tsens = std::min(by.Sensitivity(Parameter::kX), by.Sensitivity(Parameter::kY));
  if (tsens < 10.0 * config.min_translation_sensitivity) {
    if (rotation_deg < config.min_rotation_deg) {
      hints->push_back(
          Format("translation x and y barely constrained (sensitivity %.2g): over %.0f deg of "
                 "motor travel the offset sweeps too small an arc; record a full turn",
                 tsens,
                 rotation_deg));
    } else {
      hints->push_back(
          Format("translation x and y barely constrained (sensitivity %.2g): the planes the "
                 "scan sees face up or down only (a floor or ceiling); add walls or other "
                 "vertical planes in view",
                 tsens));
    }
    return;
  }
  for (const Parameter p : {Parameter::kX, Parameter::kY}) {
    const ParameterVerdict v = by.Verdict(p);
    if (v == ParameterVerdict::kOk) continue;
    hints->push_back(
        Format("translation %s %s (1-sigma %.2f mm): add vertical planes facing other "
               "directions within 10-20 m, or record a full motor turn",
               Label(p),
               Constrained(v),
               by.Stddev(p) * 1e3));
  }
}

// Holds each unconstrained extrinsic parameter at its initial value; returns the hint saying so.
std::string HoldUnconstrained(const Uncertainty& u, const Extrinsic& e0, Extrinsic* e) {
  std::string held;
  int n_held = 0;
  for (std::size_t i = 0; i < u.parameters.size() && i < u.verdict.size(); ++i) {
    if (u.verdict[i] != ParameterVerdict::kUnconstrained) continue;
    switch (u.parameters[i]) {
      case Parameter::kRoll:
        e->roll_rad = e0.roll_rad;
        break;
      case Parameter::kPitch:
        e->pitch_rad = e0.pitch_rad;
        break;
      case Parameter::kX:
        e->translation.x() = e0.translation.x();
        break;
      case Parameter::kY:
        e->translation.y() = e0.translation.y();
        break;
      case Parameter::kTimeOffset:
        continue;  // the time offset is reported, not held
    }
    held += (held.empty() ? "" : ", ") + std::string(Label(u.parameters[i]));
    ++n_held;
  }
  if (n_held == 0) return "";
  return held + (n_held > 1 ? " kept at their initial values" : " kept at its initial value") +
         ": the scene does not constrain " + (n_held > 1 ? "them" : "it") +
         ", so no estimate is given";
}

// A parameter the scene does not constrain stays wherever each start put it: the starts'
// agreement is judged on the others.
std::array<bool, 4> ConstrainedExtrinsics(const Uncertainty& u) {
  std::array<bool, 4> constrained = {true, true, true, true};
  for (std::size_t i = 0; i < 4 && i < u.verdict.size(); ++i)
    constrained[i] = u.verdict[i] != ParameterVerdict::kUnconstrained;
  return constrained;
}

void StartsWarnings(const StartsConfig& c,
                    const std::array<bool, 4>& constrained,
                    CalibrationResult* result) {
  StartsReport& st = result->starts;
  if (st.total > 1 && st.agreed < st.total) {
    const Extrinsic& chosen_end = st.end[static_cast<std::size_t>(st.chosen)];
    int agreed = 0;
    for (std::size_t i = 0; i < st.end.size(); ++i)
      agreed += std::isfinite(st.cost[i]) && detail::Agree(st.end[i], chosen_end, c, constrained);
    st.agreed = std::max(st.agreed, agreed);
  }
  if (st.total > 1 && st.agreed < st.total) {
    result->warnings.push_back(Format(
        "%d of %d starts agreed (at the end of the first level within %.3g deg and %.3g mm, or "
        "after the finer levels within %.3g of the result's 1-sigma; the others began %.3g deg "
        "and %.3g mm from the initial guess): the scene constrains the answer weakly (a flat "
        "cost, or several minima within the starts' spread); the largest agreeing group was "
        "taken (calibration.starts). Run again from the result to confirm",
        st.agreed,
        st.total,
        c.agree_deg,
        c.agree_m * 1e3,
        c.confirm_sigmas,
        c.spread_deg,
        c.spread_m * 1e3));
  }
  const Extrinsic& result_e = result->rig.extrinsic;
  if (st.chosen > 0 &&
      !detail::Agree(st.end[0], st.end[static_cast<std::size_t>(st.chosen)], c, constrained)) {
    result->warnings.push_back(Format(
        "the initial guess did not lead to the chosen solution, a displaced start did: the "
        "initial rig is probably far off (roll %+.2f, pitch %+.2f deg, x %+.1f, y %+.1f mm from "
        "the result); feed the result back in and run again to confirm",
        RadToDeg(st.begin[0].roll_rad - result_e.roll_rad),
        RadToDeg(st.begin[0].pitch_rad - result_e.pitch_rad),
        (st.begin[0].translation.x() - result_e.translation.x()) * 1e3,
        (st.begin[0].translation.y() - result_e.translation.y()) * 1e3));
  }
}

}  // namespace

Assessment Assess(const Uncertainty& u,
                  double rotation_deg,
                  bool time_offset_estimated,
                  const ObservabilityConfig& config) {
  Assessment a;
  const ByParameter by{u};
  a.verdict = Overall(u);
  if (u.verdict.empty()) {
    a.hints.push_back(
        "no uncertainty could be estimated (the information matrix is empty or singular): do "
        "not use this result");
  }
  TranslationHints(by, rotation_deg, config, &a.hints);
  for (const Parameter p : {Parameter::kRoll, Parameter::kPitch}) {
    const ParameterVerdict v = by.Verdict(p);
    if (v == ParameterVerdict::kOk) continue;
    a.hints.push_back(
        Format("%s %s (1-sigma %.4f deg): the scan needs planes at several orientations "
               "(floor, walls, ceiling) and distances",
               Label(p),
               Constrained(v),
               by.Stddev(p)));
  }
  const ParameterVerdict v_dt = by.Verdict(Parameter::kTimeOffset);
  if (time_offset_estimated && v_dt != ParameterVerdict::kOk) {
    a.hints.push_back(
        Format("time offset %s (1-sigma %.2f ms): it is only observable when the motor speed "
               "varies; hold it (--time-offset off) or vary the speed while recording",
               Constrained(v_dt),
               by.Stddev(Parameter::kTimeOffset) * 1e3));
  }
  if (rotation_deg < config.min_rotation_deg) {
    a.hints.push_back(
        Format("the motor turned %.0f deg over the points used: record at least one full turn "
               "(a panorama) for the best constraint",
               rotation_deg));
  }
  // The weakest combination of parameters, when the information is ill-conditioned.
  if (u.condition_number > 1e4 && u.information_eigenvalues.size() == u.parameters.size()) {
    a.hints.push_back(
        Format("the information matrix is ill-conditioned (condition number %.2g): some "
               "combination of the parameters is poorly determined",
               u.condition_number));
  }
  return a;
}

void Diagnose(const CalibrationConfig& config, double rotation_deg, CalibrationResult* result) {
  const Uncertainty& u = result->uncertainty;
  // Verdict and hints: the 1-sigma, the geometric sensitivity and the motor travel.
  Assessment assessment =
      Assess(u, rotation_deg, result->time_offset_estimated, config.observability);
  result->verdict = assessment.verdict;
  result->hints = std::move(assessment.hints);
  // A parameter the scene does not constrain is not estimated: it keeps its initial value.
  const std::string held = HoldUnconstrained(u, result->initial.extrinsic, &result->rig.extrinsic);
  if (!held.empty()) result->hints.push_back(held);
  for (std::size_t i = 0; i < u.verdict.size(); ++i) {
    if (u.verdict[i] != ParameterVerdict::kOk)
      result->warnings.push_back(std::string(ToString(u.parameters[i])) + " is " +
                                 ToString(u.verdict[i]) + " (1-sigma " +
                                 Format("%.3g", u.stddev[i]) + ")");
  }
  StartsWarnings(config.starts, ConstrainedExtrinsics(u), result);
  if (!result->converged)
    result->warnings.push_back(
        Format("the last level used all its %d passes and its last still moved a parameter by "
               "%.2f of its 1-sigma, more than the level's sigma_tolerance %.2f (see "
               "calibration.passes): the passes did not settle; the 1-sigma understates the error",
               config.outer.levels.empty() ? 0 : config.outer.levels.back().max_outer_iterations,
               result->passes.empty() ? 0.0 : result->passes.back().step_sigmas,
               config.outer.levels.empty() ? 0.0 : config.outer.levels.back().sigma_tolerance));
}

}  // namespace limo
