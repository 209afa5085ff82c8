// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The orchestrator: LiMo-Calib as the paper describes it (Sec. IV), in named steps, on one
// recording or jointly on several recordings of one rig:
//   Prepare    stages 0-1, per recording: the motor angle theta(t) of every point (eq. 1's
//              Rz(theta(t))), the range / coverage / crop filters; then whether the time offset
//              is observable (DecideTimeOffset)
//   RunStarts  stage 9's first level (IV-A..D: kernels, eq. 6 neighbourhoods, eqs. 7-8 planes,
//              homogenization, eq. 4 correspondences per recording; eqs. 9-12 one joint solve)
//              from several starts
//   RunLevels  the finer levels, coarse to fine, from the chosen start's end
//   MakeResult the calibrated rig, the counts and costs, the covariance (eq. 12's information),
//              what each recording contributes (its share of that information)
//   Diagnose   the verdict, the parameters held, hints and warnings (diagnose.cpp)

#include "limo/pipeline/calibrate.hpp"

#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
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
using detail::JointTuning;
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

// One recording as the calibration reads it (the caller's data, not copied).
struct Input {
  const Scan* scan;
  const EncoderSamples* encoder;
  std::string name;  ///< "" for a single scan
};

// "recording 2 (name): " before a message about one recording of several; "" for one.
std::string Prefix(const Input& in, std::size_t index, std::size_t count) {
  if (count <= 1) return "";
  return Format("recording %zu", index + 1) + (in.name.empty() ? "" : " (" + in.name + ")") + ": ";
}

// The motor speed of a recording in words, and whether it varies enough to observe a time
// offset (SolverConfig::min_speed_variation, or both directions).
struct Speed {
  std::string text;
  bool observable = false;
};
Speed DescribeSpeed(const PreparedScan& scan, const SolverConfig& c) {
  const SpeedProfile sp = MeasureSpeed(scan);
  return {Format("motor speed %.3f rad/s, variation %.1f %%%s",
                 sp.mean,
                 100.0 * sp.variation,
                 sp.both_directions ? ", both directions" : ""),
          sp.variation >= c.min_speed_variation || sp.both_directions};
}

// Data-dependent decision of SolverConfig::time_offset (auto: only when observable). One offset
// for all recordings (it belongs to the rig): observable when any recording's speed varies.
bool DecideTimeOffset(const std::vector<Speed>& speeds,
                      const std::vector<Input>& inputs,
                      const SolverConfig& c,
                      std::string* note) {
  std::string speed;
  bool observable = false;
  for (std::size_t r = 0; r < speeds.size(); ++r) {
    speed += (r ? "; " : "") + Prefix(inputs[r], r, speeds.size()) + speeds[r].text;
    observable = observable || speeds[r].observable;
  }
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

// Stages 0-1 of one recording: what the outer loop needs from its scan and encoder.
struct Prepared {
  MotorTrajectory motor;  ///< theta(t) = sign * angle + offset, unwrapped
  PreparedScan scan;      ///< the usable points with their motor angles
  PreprocessStats stats;
  Speed speed;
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

std::unique_ptr<Prepared> PrepareRecording(const Scan& scan,
                                           const EncoderSamples& encoder,
                                           const Rig& initial,
                                           const CalibrationConfig& config,
                                           Workspace* ws) {
  const Clock clock;
  CheckScan(scan);
  // theta(t) = sign * angle + offset from the encoder, unwrapped, interpolated per point.
  auto p =
      std::make_unique<Prepared>(Prepared{MotorTrajectory(encoder, initial.motor), {}, {}, {}});
  CheckPlausibility(scan, p->motor, initial.motor, config.preprocess, config.input);
  CheckCoverage(scan, p->motor, initial.motor.time_offset_s, config.input.max_uncovered_fraction);
  PreprocessStats& pstats = p->stats;
  p->scan =
      Preprocess(scan,
                 p->motor,
                 initial.motor.time_offset_s,
                 config.solver.max_time_offset_step_s,
                 config.preprocess,
                 initial.extrinsic,  // base-frame crop boxes are placed with the initial guess
                 &pstats);
  ws->timings.Add("preprocess", clock.Seconds());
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
  CheckUsable(scan, *p, pstats, config);
  p->speed = DescribeSpeed(p->scan, config.solver);
  return p;
}

// Stages 0-1 of every recording (an error names the recording it is about), the counts of the
// result (summed) and the time offset decision.
std::vector<std::unique_ptr<Prepared>> Prepare(const std::vector<Input>& inputs,
                                               const Rig& initial,
                                               const CalibrationConfig& config,
                                               Workspace* ws,
                                               CalibrationResult* result,
                                               bool* estimate_dt) {
  std::vector<std::unique_ptr<Prepared>> prepared;
  std::vector<Speed> speeds;
  for (std::size_t r = 0; r < inputs.size(); ++r) {
    const std::string prefix = Prefix(inputs[r], r, inputs.size());
    if (ws->log && !prefix.empty()) ws->log(prefix.substr(0, prefix.size() - 2));
    try {
      prepared.push_back(
          PrepareRecording(*inputs[r].scan, *inputs[r].encoder, initial, config, ws));
    } catch (const Error& e) {
      if (prefix.empty()) throw;
      throw Error(e.code(), prefix + e.what());
    }
    const PreprocessStats& st = prepared.back()->stats;
    result->input_points += inputs[r].scan->size();
    result->used_points += st.kept;
    result->dropped_range += st.range + st.nonfinite;
    result->dropped_no_encoder += st.no_encoder;
    result->dropped_speed += st.speed;
    result->dropped_crop += st.cropped;
    speeds.push_back(prepared.back()->speed);
    detail::RecordingWork rw;
    rw.motor = &prepared.back()->motor;
    rw.prepared = rw.full = &prepared.back()->scan;
    ws->recordings.push_back(std::move(rw));
  }
  *estimate_dt = DecideTimeOffset(speeds, inputs, config.solver, &result->time_offset_note);
  result->time_offset_estimated = *estimate_dt;
  if (ws->log) ws->log("time offset: " + result->time_offset_note);
  return prepared;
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
                   CalibrationResult* result,
                   std::vector<LevelRun>* others) {
  const CalibrationConfig& config = *lc.config;
  const std::vector<SolveState> begins = detail::StartStates(initial, config.starts);
  // The first level sees only its sample of the points: every start works on a copy of it.
  if (level.sample_fraction < 1.0)
    ws->UseSample(level.sample_fraction, detail::Mix(config.seed, 0));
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
    ws->ResetTuning();  // each start learns its recordings' weights and holds anew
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
  const auto chosen = static_cast<std::size_t>(result->starts.chosen);
  // The starts that did not agree at the first level (ok, outside the chosen group).
  for (std::size_t si = 0; si < begins.size(); ++si)
    if (ok[si] && si != chosen &&
        !detail::Agree(
            ExtrinsicOf(first[si].state), ExtrinsicOf(first[chosen].state), config.starts))
      others->push_back(first[si]);
  LevelRun run = std::move(first[chosen]);
  ws->SetTuning(run.tuning);  // the recordings' weights and holds as the chosen start left them
  if (ws->log && begins.size() > 1)
    ws->log(Format("starts: %d of %d agreed; start %d goes on",
                   result->starts.agreed,
                   result->starts.total,
                   result->starts.chosen + 1));
  // Every point again, with the motor angles as the chosen start left them, so that it
  // continues exactly as if alone.
  ws->UseFull(run.prepared_offset_s);
  return run;
}

// The finer levels from the first level's end (coarse to fine); their passes are appended.
// `stop`, when set, may end the last level early (ConfirmStarts).
void RunLevels(const std::vector<LevelConfig>& levels,
               const LevelContext& lc,
               Workspace* ws,
               LevelRun* run,
               const detail::StopRule& stop = {}) {
  for (std::size_t li = 1; li < levels.size(); ++li) {
    LevelRun next = detail::RunLevel(li,
                                     levels[li],
                                     run->state,
                                     lc,
                                     ws,
                                     nullptr,
                                     li + 1 == levels.size() ? stop : detail::StopRule{});
    run->passes.insert(run->passes.end(), next.passes.begin(), next.passes.end());
    run->state = next.state;
    run->last_solve = next.last_solve;
    run->last_uncertainty = next.last_uncertainty;
    run->last_counts = next.last_counts;
    run->converged = next.converged;
  }
}

// The scores of part r's primitives of a joint solve (its own cluster-robust covariance).
void PartScores(const SolveReport& joint, std::size_t r, SolveReport* alone) {
  std::vector<Eigen::Index> columns;
  for (std::size_t p = 0; p < joint.score_parts.size(); ++p)
    if (joint.score_parts[p] == r) columns.push_back(static_cast<Eigen::Index>(p));
  const auto count = static_cast<Eigen::Index>(columns.size());
  const bool infos = joint.score_information.cols() == joint.scores.cols();
  alone->scores.resize(joint.scores.rows(), count);
  if (infos) alone->score_information.resize(joint.score_information.rows(), count);
  for (std::size_t k = 0; k < columns.size(); ++k) {
    alone->scores.col(static_cast<Eigen::Index>(k)) = joint.scores.col(columns[k]);
    if (infos)
      alone->score_information.col(static_cast<Eigen::Index>(k)) =
          joint.score_information.col(columns[k]);
    alone->score_centroids.push_back(joint.score_centroids[static_cast<std::size_t>(columns[k])]);
    alone->score_parts.push_back(0);
  }
}

// A start that ended the first level away from the chosen one may still reach the same answer:
// the first level is coarse and its own test stops it within a few of its (large) 1-sigma. Each
// such start runs the finer levels too; it agrees when its final estimate is within
// StartsConfig::confirm_sigmas of the chosen one's 1-sigma in every parameter (or within the
// absolute agreement tolerances). Only then do starts count as disagreeing.
void ConfirmStarts(const std::vector<LevelConfig>& levels,
                   std::vector<LevelRun> others,
                   const LevelRun& chosen,
                   const LevelContext& lc,
                   Workspace* ws,
                   CalibrationResult* result) {
  if (others.empty() || levels.size() < 2) return;
  const CalibrationConfig& config = *lc.config;
  const Uncertainty& u = chosen.last_uncertainty;
  const Extrinsic target = ExtrinsicOf(chosen.state);
  // Within confirm_sigmas of the chosen end in every parameter, or the agreement tolerances.
  const auto agrees = [&](const Extrinsic& end) {
    const double d[4] = {RadToDeg(std::abs(end.roll_rad - target.roll_rad)),
                         RadToDeg(std::abs(end.pitch_rad - target.pitch_rad)),
                         std::abs(end.translation.x() - target.translation.x()),
                         std::abs(end.translation.y() - target.translation.y())};
    bool within = u.stddev.size() >= 4;
    for (std::size_t i = 0; within && i < 4; ++i)
      within = d[i] <= config.starts.confirm_sigmas * u.stddev[i] || std::isinf(u.stddev[i]);
    return within || detail::Agree(end, target, config.starts);
  };
  const JointTuning tuning = ws->Tuning();
  const double offset = ws->recordings.front().prepared->time_offset_s;
  for (std::size_t k = 0; k < others.size(); ++k) {
    LevelRun& run = others[k];
    if (ws->log)
      ws->log(Format("start that disagreed %zu of %zu: the finer levels", k + 1, others.size()));
    ws->SetTuning(run.tuning);
    if (ws->recordings.front().prepared->time_offset_s != run.prepared_offset_s)
      ws->UpdateMotorAngles(run.prepared_offset_s);
    try {
      // A start that agrees at a pass of the final level has agreed: it stops there.
      RunLevels(levels, lc, ws, &run, agrees);
    } catch (const Error& e) {
      if (ws->log) ws->log(Format("  failed: %s", e.what()));
      continue;
    }
    const bool agreed = agrees(ExtrinsicOf(run.state));
    if (ws->log)
      ws->log(Format("  %s the chosen start at the final level",
                     agreed ? "agrees with" : "disagrees with"));
    if (agreed) {
      ++result->starts.agreed;
      ++result->starts.confirmed;
    }
  }
  ws->SetTuning(tuning);
  if (ws->recordings.front().prepared->time_offset_s != offset) ws->UpdateMotorAngles(offset);
}

// What each recording contributes, from its part of the last solve: its share of the joint
// information per parameter, its sensitivity, and the 1-sigma and verdict it would give alone.
void AddRecordingReports(const LevelRun& run, const LevelContext& lc, CalibrationResult* result) {
  const SolveReport& joint = run.last_solve;
  const Eigen::VectorXd total = joint.information.diagonal();
  for (std::size_t r = 0; r < result->recordings.size(); ++r) {
    RecordingReport& rep = result->recordings[r];
    if (r < run.last_counts.size()) {
      rep.planes = run.last_counts[r].planes;
      rep.selected = run.last_counts[r].selected;
      rep.residuals = run.last_counts[r].residuals;
    }
    if (r >= joint.part_information.size()) continue;
    const Eigen::MatrixXd& H = joint.part_information[r];
    const double w = r < joint.part_weight.size() ? joint.part_weight[r] : 1.0;
    rep.weight = w;
    rep.noise_m = std::sqrt(std::max(0.0, joint.part_sigma2[r] / w));
    // Its translation held (SolveProblem::hold_translation): no information on x and y at all.
    rep.translation_held = H.rows() >= 4 && H(2, 2) == 0.0 && H(3, 3) == 0.0;
    // Alone: the recording's own information and residual variance at the joint solution (with
    // its translation held, that of the other parameters: x and y decoupled by a unit diagonal).
    if (result->recordings.size() == 1) {  // alone it is the result itself
      rep.parameters = result->uncertainty.parameters;
      for (Eigen::Index i = 0; i < H.rows(); ++i) {
        rep.information_share.push_back(1.0);
        rep.sensitivity.push_back(
            H(i, i) / w / std::max<double>(1.0, static_cast<double>(joint.part_residuals[r])));
      }
      rep.stddev_alone = result->uncertainty.stddev;
      rep.verdict_alone = result->uncertainty.verdict;
      continue;
    }
    SolveReport alone;
    alone.information = H;
    if (rep.translation_held) alone.information(2, 2) = alone.information(3, 3) = 1.0;
    alone.sigma2 = joint.part_sigma2[r];
    alone.residuals = joint.part_residuals[r];
    PartScores(joint, r, &alone);
    Uncertainty u =
        EstimateUncertainty(alone, run.state, lc.yaw0, lc.estimate_dt, lc.config->observability);
    for (std::size_t i = 2; rep.translation_held && i < 4 && i < u.stddev.size(); ++i) {
      u.stddev[i] = std::numeric_limits<double>::infinity();
      u.verdict[i] = ParameterVerdict::kUnconstrained;
    }
    rep.parameters = result->uncertainty.parameters;
    for (Eigen::Index i = 0; i < H.rows(); ++i) {
      rep.information_share.push_back(total(i) > 0.0 ? H(i, i) / total(i) : 0.0);
      rep.sensitivity.push_back(H(i, i) / w /
                                std::max<double>(1.0, static_cast<double>(alone.residuals)));
      const bool have = static_cast<std::size_t>(i) < u.stddev.size();
      rep.stddev_alone.push_back(have ? u.stddev[i] : std::numeric_limits<double>::infinity());
      rep.verdict_alone.push_back(have ? u.verdict[i] : ParameterVerdict::kUnconstrained);
    }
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
  result->uncertainty = run.last_uncertainty;  // of the last solve, at the final state
  AddRecordingReports(run, lc, result);
}

CalibrationResult CalibrateInArena(const std::vector<Input>& inputs,
                                   const Rig& initial,
                                   const CalibrationConfig& config,
                                   const LogCallback& log) {
  const Clock total;
  CalibrationResult result;
  result.initial = initial;
  Workspace ws;
  ws.log = log;
  bool estimate_dt = false;
  const std::vector<std::unique_ptr<Prepared>> prepared =
      Prepare(inputs, initial, config, &ws, &result, &estimate_dt);
  double travel_deg = 0.0;  // the best motor travel of the recordings
  for (std::size_t r = 0; r < inputs.size(); ++r) {
    RecordingReport rep;
    rep.name = inputs[r].name.empty() ? Format("recording %zu", r + 1) : inputs[r].name;
    rep.input_points = inputs[r].scan->size();
    rep.used_points = prepared[r]->stats.kept;
    rep.rotation_deg = TravelDeg(prepared[r]->scan);
    rep.speed = prepared[r]->speed.text;
    travel_deg = std::max(travel_deg, rep.rotation_deg);
    result.recordings.push_back(std::move(rep));
  }
  const std::vector<LevelConfig> levels = LevelsOf(config);
  const LevelContext lc{&config,
                        estimate_dt,
                        initial.motor.time_offset_s,
                        config.solver.max_time_offset_step_s,
                        initial.extrinsic.yaw_rad};
  std::vector<LevelRun> others;  // starts that did not agree at the first level
  LevelRun run = RunStarts(levels[0], detail::StateOf(initial), lc, &ws, &result, &others);
  RunLevels(levels, lc, &ws, &run);
  ConfirmStarts(levels, std::move(others), run, lc, &ws, &result);
  MakeResult(std::move(run), lc, &result);
  Diagnose(config, travel_deg, &result);
  result.timings = ws.timings.list();
  result.runtime_s = total.Seconds();
  return result;
}

CalibrationResult CalibrateInputs(const std::vector<Input>& inputs,
                                  const Rig& initial,
                                  const CalibrationConfig& config,
                                  const LogCallback& log) {
  Validate(config);
  if (inputs.empty()) throw Error(ErrorCode::kInvalidInput, "no recordings to calibrate");
  // Every parallel stage runs in this arena, so solver.threads bounds the whole calibration.
  const int threads =
      config.solver.threads > 0 ? config.solver.threads : tbb::this_task_arena::max_concurrency();
  tbb::task_arena arena(threads);
  return arena.execute([&] { return CalibrateInArena(inputs, initial, config, log); });
}

}  // namespace

CalibrationResult Calibrate(const Scan& scan,
                            const EncoderSamples& encoder,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log) {
  return CalibrateInputs({Input{&scan, &encoder, ""}}, initial, config, log);
}

CalibrationResult Calibrate(const std::vector<const Recording*>& recordings,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log) {
  std::vector<Input> inputs;
  for (std::size_t r = 0; r < recordings.size(); ++r) {
    if (!recordings[r])
      throw Error(ErrorCode::kInvalidInput, Format("recording %zu is a null pointer", r + 1));
    inputs.push_back({&recordings[r]->scan, &recordings[r]->encoder, recordings[r]->name});
  }
  return CalibrateInputs(inputs, initial, config, log);
}

CalibrationResult Calibrate(std::initializer_list<const Recording*> recordings,
                            const Rig& initial,
                            const CalibrationConfig& config,
                            const LogCallback& log) {
  return Calibrate(std::vector<const Recording*>(recordings), initial, config, log);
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
