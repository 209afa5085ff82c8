// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The orchestrator: LiMo-Calib as the paper describes it (Sec. IV), in named steps:
//   Prepare    stages 0-1: the motor angle theta(t) of every point (eq. 1's Rz(theta(t))), the
//              range / coverage / crop filters, whether the time offset is observable
//   RunStarts  stage 9's first level (IV-A..D: kernels, eq. 6 neighbourhoods, eqs. 7-8 planes,
//              homogenization, eq. 4 correspondences, eqs. 9-12 solve) from several starts
//   RunLevels  the finer levels, coarse to fine, from the chosen start's end
//   MakeResult the calibrated rig, the counts and costs, the covariance (eq. 12's information)
//   Diagnose   the verdict, the parameters held, hints and warnings (diagnose.cpp)

#include "limo/pipeline/calibrate.hpp"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/pipeline/diagnose.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/pipeline/preprocess.hpp"
#include "limo/pipeline/uncertainty.hpp"
#include "pipeline/outer_loop.hpp"

namespace limo {

using detail::Clock;
using detail::ExtrinsicOf;
using detail::LevelContext;
using detail::LevelRun;
using detail::Workspace;

namespace {

// Fewer usable points than this cannot give enough primitives at any voxel size.
constexpr std::size_t kMinPoints = 1000;

void CheckScan(const Scan& scan) {
  if (scan.points.empty()) throw Error(ErrorCode::kInvalidInput, "scan: no points");
  if (scan.times.size() != scan.points.size())
    throw Error(ErrorCode::kInvalidInput,
                "scan: " + std::to_string(scan.points.size()) + " points but " +
                    std::to_string(scan.times.size()) + " times");
  if (!scan.intensity.empty() && scan.intensity.size() != scan.points.size())
    throw Error(ErrorCode::kInvalidInput, "scan: intensity count differs from point count");
}

// Data-dependent decision of SolverConfig::time_offset (auto: only when observable).
bool DecideTimeOffset(const PreparedScan& scan, const SolverConfig& c, std::string* note) {
  const SpeedProfile sp = MeasureSpeed(scan);
  const std::string speed = Format("motor speed %.3f rad/s, variation %.1f %%%s",
                                   sp.mean,
                                   100.0 * sp.variation,
                                   sp.both_directions ? ", both directions" : "");
  const bool observable = sp.variation >= c.min_speed_variation || sp.both_directions;
  switch (c.time_offset) {
    case TimeOffsetMode::kOff:
      *note = "held at the rig value (solver.time_offset: off); " + speed;
      return false;
    case TimeOffsetMode::kOn:
      *note = "estimated (solver.time_offset: on); " + speed +
              (observable ? "" : "; WARNING: constant speed makes it a yaw gauge, unobservable");
      return true;
    case TimeOffsetMode::kAuto:
      *note = observable ? "estimated: the speed varies enough to observe it; " + speed
                         : "held at the rig value: at constant speed a time offset is only a yaw "
                           "rotation (gauge), unobservable; " +
                               speed;
      return observable;
  }
  return false;
}

// Motor travel over the prepared points [deg].
double TravelDeg(const PreparedScan& prepared) {
  const auto [lo, hi] = std::minmax_element(prepared.theta.begin(), prepared.theta.end());
  return RadToDeg(*hi - *lo);
}

// Stages 0-1: what the outer loop needs, from the scan, the encoder and the initial rig.
struct Prepared {
  MotorTrajectory motor;  ///< theta(t) = sign * angle + offset, unwrapped
  PreparedScan scan;      ///< the usable points with their motor angles
  bool estimate_dt = false;
};

// Throws when the prepared points cannot calibrate anything: too few, or a motor that turned
// less than the pairing gap (eq. 4 pairs points seen at motor angles at least
// min_angle_gap_deg apart).
void CheckUsable(const Scan& scan,
                 const Prepared& p,
                 const PreprocessStats& pstats,
                 const CalibrationConfig& config) {
  if (p.scan.size() < kMinPoints) {
    throw Error(ErrorCode::kInvalidInput,
                Format("only %zu of %zu points are usable (%zu outside the range limits, %zu "
                       "without encoder coverage); check that point and encoder times share one "
                       "clock and unit (point times %.6f..%.6f s, encoder %.6f..%.6f s)",
                       pstats.kept,
                       pstats.input,
                       pstats.range,
                       pstats.no_encoder,
                       scan.times.front(),
                       scan.times.back(),
                       p.motor.start_time(),
                       p.motor.end_time()));
  }
  const double travel_deg = TravelDeg(p.scan);
  if (travel_deg < config.correspondences.min_angle_gap_deg) {
    throw Error(ErrorCode::kDegenerate,
                Format("the motor turned only %.1f deg over the %zu usable points (mean speed "
                       "%.3f rad/s): the calibration pairs points seen at least %.0f deg apart "
                       "(correspondences.min_angle_gap_deg); record while the motor turns, a "
                       "full turn at best",
                       travel_deg,
                       p.scan.size(),
                       p.scan.mean_omega,
                       config.correspondences.min_angle_gap_deg));
  }
}

Prepared Prepare(const Scan& scan,
                 const EncoderSamples& encoder,
                 const Rig& initial,
                 const CalibrationConfig& config,
                 Workspace* ws,
                 CalibrationResult* result) {
  const Clock clock;
  CheckScan(scan);
  // theta(t) = sign * angle + offset from the encoder, unwrapped, interpolated per point.
  Prepared p{MotorTrajectory(encoder, initial.motor), {}, false};
  CheckPlausibility(scan, p.motor, initial.motor, config.preprocess, config.input);
  CheckCoverage(scan, p.motor, initial.motor.time_offset_s, config.input.max_uncovered_fraction);
  PreprocessStats pstats;
  p.scan = Preprocess(scan,
                      p.motor,
                      initial.motor.time_offset_s,
                      config.solver.max_time_offset_step_s,
                      config.preprocess,
                      initial.extrinsic,  // base-frame crop boxes are placed with the initial guess
                      &pstats);
  ws->timings.Add("preprocess", clock.Seconds());
  result->input_points = scan.size();
  result->used_points = pstats.kept;
  result->dropped_range = pstats.range + pstats.nonfinite;
  result->dropped_no_encoder = pstats.no_encoder;
  result->dropped_speed = pstats.speed;
  result->dropped_crop = pstats.cropped;
  if (ws->log)
    ws->log(
        Format("preprocess: %zu points, kept %zu (range %zu, no encoder %zu, speed %zu, "
               "non-finite %zu) in %.3f s",
               pstats.input,
               pstats.kept,
               pstats.range,
               pstats.no_encoder,
               pstats.speed,
               pstats.nonfinite,
               clock.Seconds()));
  CheckUsable(scan, p, pstats, config);
  p.estimate_dt = DecideTimeOffset(p.scan, config.solver, &result->time_offset_note);
  result->time_offset_estimated = p.estimate_dt;
  if (ws->log) ws->log("time offset: " + result->time_offset_note);
  return p;
}

// The levels of the outer loop (coarse to fine); one level of the stage-2 voxel size when none
// is configured.
std::vector<LevelConfig> LevelsOf(const CalibrationConfig& config) {
  std::vector<LevelConfig> levels = config.outer.levels;
  if (levels.empty()) levels.push_back({config.kernels.voxel_size_m, 1.0, 5});
  return levels;
}

// Wide basin: the first level from the initial guess and from displaced guesses; the largest
// group of agreeing ends wins and goes on (StartsConfig). Returns the chosen start's run; the
// first start fills the diagnostics (Fig. 8's normals).
LevelRun RunStarts(const LevelConfig& level,
                   const SolveState& initial,
                   const LevelContext& lc,
                   Workspace* ws,
                   CalibrationResult* result) {
  const CalibrationConfig& config = *lc.config;
  const std::vector<SolveState> begins = detail::StartStates(initial, config.starts);
  std::vector<LevelRun> first(begins.size());
  std::vector<bool> ok(begins.size(), false);
  Error first_error(ErrorCode::kNotConverged, "");
  for (std::size_t si = 0; si < begins.size(); ++si) {
    if (ws->log && begins.size() > 1) ws->log(Format("start %zu of %zu", si + 1, begins.size()));
    // A displaced start that reaches the end of an earlier one has agreed: it stops there (its
    // further passes would only re-draw the re-extraction noise).
    const auto agrees_with_earlier = [&](const Extrinsic& e) {
      for (std::size_t j = 0; j < si; ++j)
        if (ok[j] && detail::Agree(e, ExtrinsicOf(first[j].state), config.starts)) return true;
      return false;
    };
    try {
      first[si] =
          detail::RunLevel(0,
                           level,
                           begins[si],
                           lc,
                           ws,
                           si == 0 ? &result->diagnostics : nullptr,
                           si == 0 ? detail::StopRule{} : detail::StopRule(agrees_with_earlier));
      ok[si] = true;
    } catch (const Error& e) {
      if (si == 0) first_error = e;  // a displaced start may fail where the initial guess holds
      if (ws->log) ws->log(Format("  start %zu failed: %s", si + 1, e.what()));
    }
  }
  result->starts = detail::GroupStarts(begins, first, ok, config.starts);
  if (result->starts.chosen < 0) throw first_error;  // every start failed
  LevelRun run = std::move(first[static_cast<std::size_t>(result->starts.chosen)]);
  if (begins.size() > 1) {
    if (ws->log)
      ws->log(Format("starts: %d of %d agreed; start %d goes on",
                     result->starts.agreed,
                     result->starts.total,
                     result->starts.chosen + 1));
    // Motor angles as the chosen start left them, so that it continues exactly as if alone.
    if (ws->prepared->time_offset_s != run.prepared_offset_s) {
      const Clock clock;
      UpdateMotorAngles(*lc.motor, run.prepared_offset_s, ws->prepared);
      ws->timings.Add("preprocess", clock.Seconds());
    }
  }
  return run;
}

// The finer levels from the first level's end (coarse to fine); their passes are appended.
void RunLevels(const std::vector<LevelConfig>& levels,
               const LevelContext& lc,
               Workspace* ws,
               LevelRun* run) {
  for (std::size_t li = 1; li < levels.size(); ++li) {
    LevelRun next = detail::RunLevel(li, levels[li], run->state, lc, ws);
    run->passes.insert(run->passes.end(), next.passes.begin(), next.passes.end());
    run->state = next.state;
    run->last_solve = next.last_solve;
    run->converged = next.converged;
  }
}

// The result of the final pass: calibrated roll, pitch, x, y (+ dt); yaw, z and the motor model
// as given; the covariance of the last solve.
void MakeResult(LevelRun run, const LevelContext& lc, CalibrationResult* result) {
  const Rig& initial = result->initial;
  result->passes = std::move(run.passes);
  result->converged = run.converged;
  for (const PassReport& rep : result->passes) result->solver_iterations += rep.solver_iterations;
  const PassReport& last = result->passes.back();
  result->rig = initial;
  result->rig.extrinsic = last.estimate;
  result->rig.extrinsic.yaw_rad = lc.yaw0;
  result->rig.extrinsic.translation.z() = initial.extrinsic.translation.z();
  result->rig.motor.time_offset_s = run.state.time_offset_s;
  result->outer_iterations = static_cast<int>(result->passes.size());
  // Costs of one residual model only: the first and last solve of the final level.
  std::size_t first_of_level = result->passes.size() - 1;
  while (first_of_level > 0 && result->passes[first_of_level - 1].level == last.level)
    --first_of_level;
  result->initial_cost = result->passes[first_of_level].cost_before;
  result->final_cost = last.cost_after;
  result->kernels = last.kernels;
  result->planes = last.planes;
  result->selected = last.selected;
  result->residuals = last.residuals;
  result->uncertainty = EstimateUncertainty(
      run.last_solve, run.state, lc.yaw0, lc.estimate_dt, lc.config->observability);
}

CalibrationResult CalibrateInArena(const Scan& scan,
                                   const EncoderSamples& encoder,
                                   const Rig& initial,
                                   const CalibrationConfig& config,
                                   const LogCallback& log) {
  const Clock total;
  CalibrationResult result;
  result.initial = initial;
  Workspace ws;
  ws.log = log;
  Prepared prepared = Prepare(scan, encoder, initial, config, &ws, &result);
  ws.prepared = &prepared.scan;
  const std::vector<LevelConfig> levels = LevelsOf(config);
  const LevelContext lc{&prepared.motor,
                        &config,
                        prepared.estimate_dt,
                        initial.motor.time_offset_s,
                        config.solver.max_time_offset_step_s,
                        initial.extrinsic.yaw_rad};
  LevelRun run = RunStarts(levels[0], detail::StateOf(initial), lc, &ws, &result);
  RunLevels(levels, lc, &ws, &run);
  MakeResult(std::move(run), lc, &result);
  Diagnose(config, TravelDeg(prepared.scan), &result);
  result.timings = ws.timings.list();
  result.runtime_s = total.Seconds();
  return result;
}

}  // namespace

CalibrationResult Calibrate(const Scan& scan,
                            const EncoderSamples& encoder,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log) {
  Validate(config);
  // Every parallel stage runs in this arena, so solver.threads bounds the whole calibration.
  const int threads =
      config.solver.threads > 0 ? config.solver.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  return arena.execute([&] { return CalibrateInArena(scan, encoder, initial, config, log); });
}

CalibrationResult Calibrate(const std::vector<const Recording*>& recordings,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log) {
  // TEMPORARY (joint solve in progress this session)
  if (recordings.size() != 1 || !recordings[0])
    throw Error(ErrorCode::kInvalidInput, "joint calibration: not yet available");
  return Calibrate(recordings[0]->scan, recordings[0]->encoder, initial, config, log);
}

CalibrationResult Calibrate(const std::vector<Recording>& recordings,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log) {
  std::vector<const Recording*> list;
  for (const Recording& r : recordings) list.push_back(&r);
  return Calibrate(list, initial, config, log);
}

}  // namespace limo
