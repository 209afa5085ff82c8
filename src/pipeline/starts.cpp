// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// A wide basin (StartsConfig): the first level runs from the initial guess and from displaced
// guesses, and the largest group of starts whose ends agree wins.

#include <cmath>
#include <limits>
#include <vector>

#include "limo/core/units.hpp"
#include "pipeline/outer_loop.hpp"

namespace limo::detail {

// The initial guess and StartsConfig::count - 1 guesses displaced from it: roll/pitch by
// spread_deg and x/y by spread_m, in evenly spaced directions (the translation's a quarter turn
// from the rotation's, so that the starts do not probe one combination only).
std::vector<SolveState> StartStates(const SolveState& initial, const StartsConfig& c) {
  std::vector<SolveState> starts{initial};
  const Extrinsic e0 = ExtrinsicOf(initial);
  const int extra = c.count - 1;
  for (int k = 0; k < extra; ++k) {
    const double a = 2.0 * kPi * k / extra + 0.25 * kPi;  // roll and pitch both move
    const double b = a + 0.5 * kPi;
    Extrinsic e = e0;
    e.roll_rad += DegToRad(c.spread_deg) * std::cos(a);
    e.pitch_rad += DegToRad(c.spread_deg) * std::sin(a);
    e.translation.x() += c.spread_m * std::cos(b);
    e.translation.y() += c.spread_m * std::sin(b);
    SolveState s = initial;
    s.q_motor_lidar = Eigen::Quaterniond(e.Rotation());
    s.t_motor_lidar = e.translation;
    starts.push_back(s);
  }
  return starts;
}

// Two ends agree when roll, pitch, x and y (those `compared`) are within the tolerances.
bool Agree(const Extrinsic& a,
           const Extrinsic& b,
           const StartsConfig& c,
           const std::array<bool, 4>& compared) {
  const double deg = DegToRad(c.agree_deg);
  const double d[4] = {std::abs(a.roll_rad - b.roll_rad),
                       std::abs(a.pitch_rad - b.pitch_rad),
                       std::abs(a.translation.x() - b.translation.x()),
                       std::abs(a.translation.y() - b.translation.y())};
  for (int i = 0; i < 4; ++i)
    if (compared[i] && !(d[i] < (i < 2 ? deg : c.agree_m))) return false;
  return true;
}

// Groups the starts' ends: the start agreeing with the most others wins; in a tie the initial
// guess, else the lower cost per residual; chosen = -1 when every start failed.
StartsReport GroupStarts(const std::vector<SolveState>& begins,
                         const std::vector<LevelRun>& runs,
                         const std::vector<bool>& ok,
                         const StartsConfig& c) {
  StartsReport r;
  r.total = static_cast<int>(begins.size());
  r.chosen = -1;
  r.agreed = 0;
  for (std::size_t i = 0; i < begins.size(); ++i) {
    r.begin.push_back(ExtrinsicOf(begins[i]));
    r.end.push_back(ok[i] ? ExtrinsicOf(runs[i].state) : r.begin.back());
    const PassReport* last = ok[i] ? &runs[i].passes.back() : nullptr;
    r.cost.push_back(last && last->residuals > 0
                         ? last->cost_after / static_cast<double>(last->residuals)
                         : std::numeric_limits<double>::quiet_NaN());
  }
  for (std::size_t i = 0; i < begins.size(); ++i) {
    if (!ok[i]) continue;
    int agreed = 0;
    for (std::size_t j = 0; j < begins.size(); ++j) agreed += ok[j] && Agree(r.end[i], r.end[j], c);
    const bool better =
        agreed > r.agreed || (agreed == r.agreed && r.chosen != 0 &&
                              r.cost[i] < r.cost[static_cast<std::size_t>(r.chosen)]);
    if (r.chosen < 0 || better) {
      r.chosen = static_cast<int>(i);
      r.agreed = agreed;
    }
  }
  return r;
}

}  // namespace limo::detail
