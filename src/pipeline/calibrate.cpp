// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// The orchestrator: LiMo-Calib as the paper describes it (Sec. IV), one call per stage.

#include "limo/pipeline/calibrate.hpp"

#include <tbb/task_arena.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <limits>
#include <map>

#include "limo/core/error.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/correspondences.hpp"
#include "limo/pipeline/homogenize.hpp"
#include "limo/pipeline/kernels.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/pipeline/neighbors.hpp"
#include "limo/pipeline/plane_fit.hpp"
#include "limo/pipeline/preprocess.hpp"
#include "limo/pipeline/solve.hpp"
#include "limo/pipeline/uncertainty.hpp"

namespace limo {

namespace {

// Fewer usable points than this cannot give enough primitives at any voxel size.
constexpr std::size_t kMinPoints = 1000;

// [s] time-offset change that triggers a new motor-angle look-up of every point: the
// linearisation error is 0.5 * angular acceleration * step^2 (< 1e-7 rad at 10 rad/s^2).
constexpr double kRelookupStepS = 1e-4;

class Clock {
 public:
  Clock() : start_(std::chrono::steady_clock::now()) {}
  double Seconds() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  }

 private:
  std::chrono::steady_clock::time_point start_;
};

// Wall time per stage, summed over passes, in first-use order.
class Timings {
 public:
  void Add(const std::string& name, double s) {
    if (!index_.count(name)) {
      index_[name] = list_.size();
      list_.push_back({name, 0.0});
    }
    list_[index_[name]].seconds += s;
  }
  const std::vector<StageTiming>& list() const { return list_; }

 private:
  std::map<std::string, std::size_t> index_;
  std::vector<StageTiming> list_;
};

std::string Format(const char* fmt, ...) __attribute__((format(printf, 1, 2)));
std::string Format(const char* fmt, ...) {
  char buf[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(buf, sizeof(buf), fmt, args);
  va_end(args);
  return buf;
}

std::uint64_t Mix(std::uint64_t a, std::uint64_t b) {
  std::uint64_t h = a * 0x9E3779B97F4A7C15ull ^ (b + 0x632BE59BD9B4E019ull + (a << 6) + (a >> 2));
  h ^= h >> 31;
  return h * 0xBF58476D1CE4E5B9ull;
}

// Bernoulli sub-sample by hashing the index: deterministic and order-independent.
std::vector<std::uint32_t> SampleSubset(std::size_t n, double fraction, std::uint64_t seed) {
  std::vector<std::uint32_t> subset;
  if (fraction >= 1.0) return subset;  // empty = all points
  const auto threshold = static_cast<std::uint64_t>(fraction * 18446744073709551615.0);
  for (std::size_t i = 0; i < n; ++i)
    if (Mix(seed, i) <= threshold) subset.push_back(static_cast<std::uint32_t>(i));
  return subset;
}

SolveState StateOf(const Rig& rig) {
  SolveState s;
  s.q_motor_lidar = Eigen::Quaterniond(rig.extrinsic.Rotation());
  s.t_motor_lidar = rig.extrinsic.translation;
  s.time_offset_s = rig.motor.time_offset_s;
  return s;
}

Extrinsic ExtrinsicOf(const SolveState& s) {
  return Extrinsic::FromRotation(s.q_motor_lidar.toRotationMatrix(), s.t_motor_lidar);
}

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

struct PassContext {
  const PreparedScan* scan;
  const CalibrationConfig* config;
  const LevelConfig* level;
  bool estimate_dt;
  double dt_lo, dt_hi;
  std::uint64_t seed;
  Diagnostics* diagnostics;  ///< filled by this pass when set (the run's first pass)
};

// One outer pass: eq. 1 assembly, IV-A kernels, eq. 6 neighbourhoods, eqs. 7-8 planes,
// homogenization, eq. 4 correspondences, eqs. 9-12 solve.
PassReport RunPass(const PassContext& ctx,
                   std::vector<Eigen::Vector3d>* p_base_buffer,
                   SolveState* state,
                   SolveReport* solve_report,
                   Timings* timings,
                   const LogCallback& log) {
  const CalibrationConfig& cfg = *ctx.config;
  PassReport rep;
  rep.voxel_size_m = ctx.level->voxel_size_m;
  Clock pass_clock, clock;
  const auto lap = [&](const char* name) {
    timings->Add(name, clock.Seconds());
    clock = Clock();
  };
  // Eq. 1: every point into B with the current estimate and its interpolated motor angle.
  // (The buffer lives across passes: re-faulting tens of MB per pass costs more than the maths.)
  std::vector<Eigen::Vector3d>& p_base = *p_base_buffer;
  AssembleBase(*ctx.scan, state->q_motor_lidar.toRotationMatrix(), state->t_motor_lidar, &p_base);
  lap("assemble");
  // IV-A: kernels are the centroids of the occupied voxels (of this level's |P|).
  const std::vector<std::uint32_t> subset =
      SampleSubset(p_base.size(), ctx.level->sample_fraction, Mix(ctx.seed, 1));
  rep.points = subset.empty() ? p_base.size() : subset.size();
  const VoxelGrid grid(p_base, subset, ctx.level->voxel_size_m);
  const std::vector<Kernel> kernels = SelectKernels(grid, p_base, cfg.kernels);
  rep.kernels = kernels.size();
  lap("kernels");
  // Eq. 6: k = min(k_max, floor(gamma |P|)) nearest neighbours of each kernel.
  rep.k = AdaptiveK(cfg.neighbors, rep.points);
  const Neighborhoods nb =
      FindNeighborhoods(grid, kernels, ctx.level->neighborhood, cfg.neighbors, rep.points);
  lap("neighbors");
  // Eqs. 7-8: distance-weighted covariance, normal, planarity alpha and the filters.
  PlaneFitStats fit_stats;
  Neighborhoods members;  // the neighbourhoods without the members trimmed off their plane
  const std::vector<Plane> planes = FitPlanes(p_base, nb, cfg.plane, &fit_stats, &members);
  rep.planes = planes.size();
  lap("plane_fit");
  // IV-A: normal homogenization decides which primitives enter the solver.
  HomogenizeConfig homogenize = cfg.homogenize;
  homogenize.enabled = homogenize.enabled && ctx.level->homogenize;
  HomogenizeStats hstats;
  std::vector<std::uint32_t> selected = Homogenize(planes, homogenize, Mix(ctx.seed, 2), &hstats);
  const std::vector<std::uint32_t> hstats_selected =
      ctx.diagnostics ? selected : std::vector<std::uint32_t>{};
  rep.selected = selected.size();
  rep.occupied_bins = hstats.occupied_bins;
  lap("homogenize");
  // Eq. 4: points of one primitive seen at motor angles at least the gap apart.
  std::vector<PointPair> pairs;
  if (ctx.level->residual == ResidualModel::kPointPair)
    pairs = BuildPairs(planes, selected, members, *ctx.scan, cfg.correspondences, Mix(ctx.seed, 3));
  else
    selected = PlanesWithAngleSpread(planes, selected, members, *ctx.scan, cfg.correspondences);
  lap("correspondences");
  // Eqs. 9-12: weighted (w_i = alpha_i), Huber-robust Levenberg-Marquardt in Ceres.
  SolveProblem problem{ctx.scan, &planes, &members, &selected, &pairs, cfg.plane.planarity_weights};
  *solve_report =
      Solve(problem, ctx.level->residual, cfg.solver, ctx.estimate_dt, ctx.dt_lo, ctx.dt_hi, state);
  lap("solve");
  rep.residuals = solve_report->residuals;
  rep.cost_before = solve_report->cost_before;
  rep.cost_after = solve_report->cost_after;
  rep.solver_iterations = solve_report->iterations;
  rep.iteration_costs = solve_report->iteration_costs;
  if (ctx.diagnostics) {
    // Fig. 8: the primitives' normals before and after homogenization (first pass only).
    Diagnostics& d = *ctx.diagnostics;
    d.kernels = kernels.size();
    for (const Plane& pl : planes) d.normals_before.push_back(pl.normal.cast<float>());
    for (std::uint32_t i : hstats_selected)
      d.normals_after.push_back(planes[i].normal.cast<float>());
  }
  rep.seconds = pass_clock.Seconds();
  if (log) {
    log(
        Format("  |P| %zu, k %d, kernels %zu, planes %zu (alpha<%.2f: %zu, trimmed out %zu, "
               "points trimmed %zu), selected %zu in %zu bins, residuals %zu",
               rep.points,
               rep.k,
               rep.kernels,
               rep.planes,
               cfg.plane.min_planarity,
               fit_stats.planarity,
               fit_stats.trimmed,
               fit_stats.trimmed_points,
               rep.selected,
               rep.occupied_bins,
               rep.residuals));
  }
  return rep;
}

// A pass converged when its update is below the absolute tolerances, below sigma_tolerance of
// each parameter's standard deviation (further passes only re-draw the re-extraction noise), or
// when its solve changed the cost by less than the paper's relative tolerance.
bool PassConverged(const Extrinsic& a,
                   const Extrinsic& b,
                   double dt_step,
                   const PassReport& rep,
                   const Uncertainty& u,
                   const OuterLoopConfig& c) {
  const double d_roll = std::abs(a.roll_rad - b.roll_rad) * 180.0 / M_PI;
  const double d_pitch = std::abs(a.pitch_rad - b.pitch_rad) * 180.0 / M_PI;
  const Eigen::Vector2d d_xy = (a.translation - b.translation).head<2>().cwiseAbs();
  const bool params = std::max(d_roll, d_pitch) < c.rotation_tolerance_deg &&
                      d_xy.norm() < c.translation_tolerance_m;
  bool within_noise = c.sigma_tolerance > 0.0 && u.stddev.size() >= 4;
  const double steps[5] = {d_roll, d_pitch, d_xy.x(), d_xy.y(), std::abs(dt_step)};
  for (std::size_t i = 0; within_noise && i < u.stddev.size(); ++i)
    within_noise = steps[i] < c.sigma_tolerance * u.stddev[i];
  const double rel = rep.cost_before > 0 ? (rep.cost_before - rep.cost_after) / rep.cost_before : 0;
  return params || within_noise || rel < c.relative_cost_tolerance;
}

// What the outer passes of one level need besides the state.
struct LevelContext {
  const MotorTrajectory* motor;
  const CalibrationConfig* config;
  bool estimate_dt;
  double dt0, margin, yaw0;
};

struct LevelRun {
  std::vector<PassReport> passes;
  SolveReport last_solve;
  SolveState state;
  bool converged = false;
  double prepared_offset_s = 0.0;  ///< the time offset the prepared angles were looked up with
};

// Stage 9 at one level: re-assemble, re-extract and re-solve until the pass converges.
LevelRun RunLevel(std::size_t li,
                  const LevelConfig& level,
                  SolveState state,
                  const LevelContext& lc,
                  PreparedScan* prepared,
                  std::vector<Eigen::Vector3d>* p_base,
                  Diagnostics* diagnostics,
                  Timings* timings,
                  const LogCallback& log,
                  const std::function<bool(const Extrinsic&)>& done = {}) {
  const CalibrationConfig& config = *lc.config;
  LevelRun run;
  for (int pass = 0; pass < level.max_outer_iterations && !run.converged; ++pass) {
    if (log)
      log(Format("level %zu (voxel %.2f m, sample %.3f) pass %d",
                 li,
                 level.voxel_size_m,
                 level.sample_fraction,
                 pass));
    // Re-look-up theta(t + dt) when the time offset moved (stage 1 re-assembly). Below
    // kRelookupStepS the residuals' first-order shift (omega - mean omega) * (dt - dt_ref) is
    // exact to well below a microradian, so the look-up is skipped.
    if (lc.estimate_dt &&
        std::abs(prepared->time_offset_s - state.time_offset_s) > kRelookupStepS) {
      const Clock clock;
      UpdateMotorAngles(*lc.motor, state.time_offset_s, prepared);
      timings->Add("preprocess", clock.Seconds());
    }
    const Extrinsic before = ExtrinsicOf(state);
    const double dt_before = state.time_offset_s;
    const PassContext ctx{prepared,
                          &config,
                          &level,
                          lc.estimate_dt,
                          lc.dt0 - lc.margin,
                          lc.dt0 + lc.margin,
                          Mix(config.seed, li),
                          run.passes.empty() ? diagnostics : nullptr};
    SolveReport solve;
    PassReport rep = RunPass(ctx, p_base, &state, &solve, timings, log);
    if (!solve.usable) {
      throw Error(solve.residuals == 0 ? ErrorCode::kDegenerate : ErrorCode::kNotConverged,
                  Format("level %zu pass %d: %s (%zu planes, %zu residuals); the scene may lack "
                         "planar structure at %.2f m or the initial rig is far off",
                         li,
                         pass,
                         solve.message.c_str(),
                         rep.planes,
                         rep.residuals,
                         level.voxel_size_m));
    }
    // Gauge: bring yaw back to its initial value (rotates t with it; the cost is invariant).
    FixYawGauge(lc.yaw0, &state);
    rep.level = static_cast<int>(li);
    rep.estimate = ExtrinsicOf(state);
    rep.time_offset_s = state.time_offset_s;
    const Uncertainty pass_uncertainty =
        EstimateUncertainty(solve, state, lc.yaw0, lc.estimate_dt, config.observability);
    run.converged = PassConverged(
        before, rep.estimate, state.time_offset_s - dt_before, rep, pass_uncertainty, config.outer);
    if (log)
      log(
          Format("  cost %.6g -> %.6g in %d iterations; roll %.5f pitch %.5f deg, x %.5f y "
                 "%.5f m, dt %.6f s; %.3f s",
                 rep.cost_before,
                 rep.cost_after,
                 rep.solver_iterations,
                 rep.estimate.roll_rad * 180 / M_PI,
                 rep.estimate.pitch_rad * 180 / M_PI,
                 rep.estimate.translation.x(),
                 rep.estimate.translation.y(),
                 rep.time_offset_s,
                 rep.seconds));
    run.passes.push_back(rep);
    run.last_solve = solve;
    // A displaced start ends as soon as it agrees with a start that already ended.
    if (done && done(rep.estimate)) run.converged = true;
  }
  run.state = state;
  run.prepared_offset_s = prepared->time_offset_s;
  return run;
}

// The initial guess and StartsConfig::count - 1 guesses displaced from it: roll/pitch by
// spread_deg and x/y by spread_m, in evenly spaced directions (the translation's a quarter turn
// from the rotation's, so that the starts do not probe one combination only).
std::vector<SolveState> StartStates(const SolveState& initial, const StartsConfig& c) {
  std::vector<SolveState> starts{initial};
  const Extrinsic e0 = ExtrinsicOf(initial);
  const int extra = c.count - 1;
  for (int k = 0; k < extra; ++k) {
    const double a = 2.0 * M_PI * k / extra + 0.25 * M_PI;  // roll and pitch both move
    const double b = a + 0.5 * M_PI;
    Extrinsic e = e0;
    e.roll_rad += c.spread_deg * M_PI / 180.0 * std::cos(a);
    e.pitch_rad += c.spread_deg * M_PI / 180.0 * std::sin(a);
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
           const std::array<bool, 4>& compared = {true, true, true, true}) {
  const double deg = c.agree_deg * M_PI / 180.0;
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

CalibrationResult CalibrateInArena(const Scan& scan,
                                   const EncoderSamples& encoder,
                                   const Rig& initial,
                                   const CalibrationConfig& config,
                                   const LogCallback& log) {
  const Clock total;
  CheckScan(scan);
  CalibrationResult result;
  result.initial = initial;
  result.input_points = scan.size();
  Timings timings;
  Clock clock;

  // theta(t) = sign * angle + offset from the encoder, unwrapped, interpolated per point.
  const MotorTrajectory motor(encoder, initial.motor);
  CheckPlausibility(scan, motor, initial.motor, config.preprocess, config.input);
  CheckCoverage(scan, motor, initial.motor.time_offset_s, config.input.max_uncovered_fraction);
  PreprocessStats pstats;
  const double margin = config.solver.max_time_offset_step_s;
  PreparedScan prepared =
      Preprocess(scan,
                 motor,
                 initial.motor.time_offset_s,
                 margin,
                 config.preprocess,
                 initial.extrinsic,  // base-frame crop boxes are placed with the initial guess
                 &pstats);
  timings.Add("preprocess", clock.Seconds());
  result.used_points = pstats.kept;
  result.dropped_range = pstats.range + pstats.nonfinite;
  result.dropped_no_encoder = pstats.no_encoder;
  result.dropped_speed = pstats.speed;
  result.dropped_crop = pstats.cropped;
  if (log)
    log(
        Format("preprocess: %zu points, kept %zu (range %zu, no encoder %zu, speed %zu, "
               "non-finite %zu) in %.3f s",
               pstats.input,
               pstats.kept,
               pstats.range,
               pstats.no_encoder,
               pstats.speed,
               pstats.nonfinite,
               clock.Seconds()));
  if (prepared.size() < kMinPoints) {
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
                       motor.start_time(),
                       motor.end_time()));
  }
  {
    // Eq. 4 pairs points seen at motor angles at least min_angle_gap_deg apart: a motor that
    // stands still, or turns less than that, leaves nothing to calibrate with.
    const auto [lo, hi] = std::minmax_element(prepared.theta.begin(), prepared.theta.end());
    const double travel_deg = (*hi - *lo) * 180.0 / M_PI;
    if (travel_deg < config.correspondences.min_angle_gap_deg) {
      throw Error(ErrorCode::kDegenerate,
                  Format("the motor turned only %.1f deg over the %zu usable points (mean speed "
                         "%.3f rad/s): the calibration pairs points seen at least %.0f deg apart "
                         "(correspondences.min_angle_gap_deg); record while the motor turns, a "
                         "full turn at best",
                         travel_deg,
                         prepared.size(),
                         prepared.mean_omega,
                         config.correspondences.min_angle_gap_deg));
    }
  }
  const bool estimate_dt = DecideTimeOffset(prepared, config.solver, &result.time_offset_note);
  result.time_offset_estimated = estimate_dt;
  if (log) log("time offset: " + result.time_offset_note);

  SolveState state = StateOf(initial);
  const double yaw0 = initial.extrinsic.yaw_rad;
  const double dt0 = initial.motor.time_offset_s;
  std::vector<LevelConfig> levels = config.outer.levels;
  if (levels.empty()) levels.push_back({config.kernels.voxel_size_m, 1.0, 5});
  const LevelContext lc{&motor, &config, estimate_dt, dt0, margin, yaw0};

  // Wide basin: the first level from the initial guess and from displaced guesses; the largest
  // group of agreeing ends wins and its cheapest member goes on (StartsConfig).
  std::vector<Eigen::Vector3d> p_base;  // reused by every pass
  const std::vector<SolveState> begins = StartStates(state, config.starts);
  std::vector<LevelRun> first(begins.size());
  std::vector<bool> ok(begins.size(), false);
  Error first_error(ErrorCode::kNotConverged, "");
  for (std::size_t si = 0; si < begins.size(); ++si) {
    if (log && begins.size() > 1) log(Format("start %zu of %zu", si + 1, begins.size()));
    // A displaced start that reaches the end of an earlier one has agreed: it stops there (its
    // further passes would only re-draw the re-extraction noise).
    const auto agrees_with_earlier = [&](const Extrinsic& e) {
      for (std::size_t j = 0; j < si; ++j)
        if (ok[j] && Agree(e, ExtrinsicOf(first[j].state), config.starts)) return true;
      return false;
    };
    try {
      first[si] = RunLevel(0,
                           levels[0],
                           begins[si],
                           lc,
                           &prepared,
                           &p_base,
                           si == 0 ? &result.diagnostics : nullptr,
                           &timings,
                           log,
                           si == 0 ? std::function<bool(const Extrinsic&)>{}
                                   : std::function<bool(const Extrinsic&)>(agrees_with_earlier));
      ok[si] = true;
    } catch (const Error& e) {
      if (si == 0) first_error = e;  // a displaced start may fail where the initial guess holds
      if (log) log(Format("  start %zu failed: %s", si + 1, e.what()));
    }
  }
  result.starts = GroupStarts(begins, first, ok, config.starts);
  if (result.starts.chosen < 0) throw first_error;  // every start failed
  LevelRun run = std::move(first[static_cast<std::size_t>(result.starts.chosen)]);
  if (begins.size() > 1) {
    if (log)
      log(Format("starts: %d of %d agreed; start %d goes on",
                 result.starts.agreed,
                 result.starts.total,
                 result.starts.chosen + 1));
    // Motor angles as the chosen start left them, so that it continues exactly as if alone.
    if (prepared.time_offset_s != run.prepared_offset_s) {
      clock = Clock();
      UpdateMotorAngles(motor, run.prepared_offset_s, &prepared);
      timings.Add("preprocess", clock.Seconds());
    }
  }
  // The finer levels from the chosen start's end (coarse to fine).
  for (std::size_t li = 1; li < levels.size(); ++li) {
    LevelRun next =
        RunLevel(li, levels[li], run.state, lc, &prepared, &p_base, nullptr, &timings, log);
    run.passes.insert(run.passes.end(), next.passes.begin(), next.passes.end());
    run.state = next.state;
    run.last_solve = next.last_solve;
    run.converged = next.converged;
  }
  state = run.state;
  result.passes = std::move(run.passes);
  result.converged = run.converged;
  for (const PassReport& rep : result.passes) result.solver_iterations += rep.solver_iterations;
  const SolveReport& last_solve = run.last_solve;

  // Result: calibrated roll, pitch, x, y (+ dt); yaw, z and the motor model as given.
  const PassReport& last = result.passes.back();
  result.rig = initial;
  result.rig.extrinsic = last.estimate;
  result.rig.extrinsic.yaw_rad = yaw0;
  result.rig.extrinsic.translation.z() = initial.extrinsic.translation.z();
  result.rig.motor.time_offset_s = state.time_offset_s;
  result.outer_iterations = static_cast<int>(result.passes.size());
  // Costs of one residual model only: the first and last solve of the final level.
  std::size_t first_of_level = result.passes.size() - 1;
  while (first_of_level > 0 && result.passes[first_of_level - 1].level == last.level)
    --first_of_level;
  result.initial_cost = result.passes[first_of_level].cost_before;
  result.final_cost = last.cost_after;
  result.kernels = last.kernels;
  result.planes = last.planes;
  result.selected = last.selected;
  result.residuals = last.residuals;
  result.uncertainty =
      EstimateUncertainty(last_solve, state, yaw0, estimate_dt, config.observability);
  // Verdict and hints: the 1-sigma, the geometric sensitivity and the motor travel.
  const auto [theta_lo, theta_hi] =
      std::minmax_element(prepared.theta.begin(), prepared.theta.end());
  const double rotation_deg = (*theta_hi - *theta_lo) * 180.0 / M_PI;
  const Assessment assessment =
      Assess(result.uncertainty, rotation_deg, estimate_dt, config.observability);
  result.verdict = assessment.verdict;
  result.hints = assessment.hints;
  // A parameter the scene does not constrain is not estimated: it keeps its initial value, so a
  // degenerate result never carries a number that looks calibrated but is noise.
  std::string held;
  int n_held = 0;
  for (std::size_t i = 0; i < result.uncertainty.names.size() && i < 4; ++i) {
    if (result.uncertainty.verdict[i] != "unconstrained") continue;
    Extrinsic& e = result.rig.extrinsic;
    const Extrinsic& e0 = initial.extrinsic;
    const std::string& name = result.uncertainty.names[i];
    if (name == "roll_deg") e.roll_rad = e0.roll_rad;
    if (name == "pitch_deg") e.pitch_rad = e0.pitch_rad;
    if (name == "x_m") e.translation.x() = e0.translation.x();
    if (name == "y_m") e.translation.y() = e0.translation.y();
    held += (held.empty() ? "" : ", ") + name.substr(0, name.find('_'));
    ++n_held;
  }
  if (n_held > 0) {
    result.hints.push_back(
        held + (n_held > 1 ? " kept at their initial values" : " kept at its initial value") +
        ": the scene does not constrain " + (n_held > 1 ? "them" : "it") +
        ", so no estimate is given");
  }
  for (std::size_t i = 0; i < result.uncertainty.verdict.size(); ++i) {
    if (result.uncertainty.verdict[i] != "ok")
      result.warnings.push_back(result.uncertainty.names[i] + " is " +
                                result.uncertainty.verdict[i] + " (1-sigma " +
                                Format("%.3g", result.uncertainty.stddev[i]) + ")");
  }
  // A parameter the scene does not constrain stays wherever each start put it: the starts'
  // agreement is judged on the others.
  StartsReport& st = result.starts;
  std::array<bool, 4> constrained = {true, true, true, true};
  for (std::size_t i = 0; i < 4 && i < result.uncertainty.verdict.size(); ++i)
    constrained[i] = result.uncertainty.verdict[i] != "unconstrained";
  if (st.total > 1 && st.agreed < st.total) {
    const Extrinsic& chosen_end = st.end[static_cast<std::size_t>(st.chosen)];
    int agreed = 0;
    for (std::size_t i = 0; i < st.end.size(); ++i)
      agreed +=
          std::isfinite(st.cost[i]) && Agree(st.end[i], chosen_end, config.starts, constrained);
    st.agreed = std::max(st.agreed, agreed);
  }
  if (st.total > 1 && st.agreed < st.total) {
    result.warnings.push_back(Format(
        "%d of %d starts of the first level agreed (within %.3g deg and %.3g mm; the others began "
        "%.3g deg and %.3g mm from the initial guess): either the initial guess is far off and "
        "they did not get there within the first level's passes, or the scene constrains the "
        "answer weakly (a flat cost, or several minima); "
        "the largest agreeing group was taken (calibration.starts). Run again from the result "
        "to confirm",
        st.agreed,
        st.total,
        config.starts.agree_deg,
        config.starts.agree_m * 1e3,
        config.starts.spread_deg,
        config.starts.spread_m * 1e3));
  }
  if (st.chosen > 0 &&
      !Agree(st.end[0], st.end[static_cast<std::size_t>(st.chosen)], config.starts, constrained)) {
    result.warnings.push_back(Format(
        "the initial guess did not lead to the chosen solution, a displaced start did: the "
        "initial rig is probably far off (roll %+.2f, pitch %+.2f deg, x %+.1f, y %+.1f mm from "
        "the result); feed the result back in and run again to confirm",
        (st.begin[0].roll_rad - result.rig.extrinsic.roll_rad) * 180.0 / M_PI,
        (st.begin[0].pitch_rad - result.rig.extrinsic.pitch_rad) * 180.0 / M_PI,
        (st.begin[0].translation.x() - result.rig.extrinsic.translation.x()) * 1e3,
        (st.begin[0].translation.y() - result.rig.extrinsic.translation.y()) * 1e3));
  }
  if (!result.converged)
    result.warnings.push_back(
        "the last level used all its passes: its last pass still moved a parameter by more than "
        "outer.sigma_tolerance of its 1-sigma (see calibration.passes); the result is within "
        "that noise");
  result.timings = timings.list();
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

}  // namespace limo
