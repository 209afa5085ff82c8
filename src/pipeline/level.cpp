// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Stage 9 of the paper (Sec. IV): one outer pass re-assembles the cloud with the current
// estimate, re-extracts the primitives and re-solves; a level repeats passes until they converge.

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/core/format.hpp"
#include "limo/core/units.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/correspondences.hpp"
#include "limo/pipeline/homogenize.hpp"
#include "limo/pipeline/kernels.hpp"
#include "limo/pipeline/neighbors.hpp"
#include "limo/pipeline/plane_fit.hpp"
#include "limo/pipeline/uncertainty.hpp"
#include "pipeline/outer_loop.hpp"

namespace limo::detail {
namespace {

// [s] time-offset change that triggers a new motor-angle look-up of every point: the
// linearisation error is 0.5 * angular acceleration * step^2 (< 1e-7 rad at 10 rad/s^2).
constexpr double kRelookupStepS = 1e-4;

// Bernoulli sub-sample by hashing the index: deterministic and order-independent.
std::vector<std::uint32_t> SampleSubset(std::size_t n, double fraction, std::uint64_t seed) {
  std::vector<std::uint32_t> subset;
  if (fraction >= 1.0) return subset;  // empty = all points
  const auto threshold = static_cast<std::uint64_t>(fraction * 18446744073709551615.0);
  for (std::size_t i = 0; i < n; ++i)
    if (Mix(seed, i) <= threshold) subset.push_back(static_cast<std::uint32_t>(i));
  return subset;
}

struct PassContext {
  const CalibrationConfig* config;
  const LevelConfig* level;
  bool estimate_dt;
  double dt_lo, dt_hi;
  std::uint64_t seed;
  Diagnostics* diagnostics;  ///< filled by this pass when set (the run's first pass)
  /// The pass before at this level (null for the first): its primitives' fingerprint and solve.
  const SolveReport* previous_solve;
  std::uint64_t previous_fingerprint;
};

// One recording's primitives of a pass: what its part of the solve points into.
struct Primitives {
  std::vector<Plane> planes;
  Neighborhoods members;  // the neighbourhoods without the members trimmed off their plane
  std::vector<std::uint32_t> selected;
  std::vector<PointPair> pairs;
};

// The seed of recording r's random choices in a pass: the pass's seed for the first (so that
// one recording draws as a single scan does), mixed with r for the others.
std::uint64_t RecordingSeed(std::uint64_t seed, std::size_t r) {
  return r == 0 ? seed : Mix(seed, 0x5EC0'0000ull + r);
}

// One recording's share of a pass, up to the solve: eq. 1 assembly, IV-A kernels, eq. 6
// neighbourhoods, eqs. 7-8 planes, homogenization, eq. 4 correspondences. Adds its counts to
// *rep and *fit_stats, and sets *counts but for the residuals (the solve's).
void ExtractPrimitives(const PassContext& ctx,
                       std::uint64_t seed,
                       const SolveState& state,
                       RecordingWork* rw,
                       Workspace* ws,
                       PassReport* rep,
                       PlaneFitStats* fit_stats,
                       RecordingCounts* counts,
                       Primitives* out) {
  const CalibrationConfig& cfg = *ctx.config;
  const PreparedScan& scan = *rw->prepared;
  Clock clock;
  const auto lap = [&](const char* name) {
    ws->timings.Add(name, clock.Seconds());
    clock = Clock();
  };
  // Eq. 1: every point into B with the current estimate and its interpolated motor angle.
  std::vector<Eigen::Vector3d>& p_base = rw->p_base;
  AssembleBase(scan, state.q_motor_lidar.toRotationMatrix(), state.t_motor_lidar, &p_base);
  lap("assemble");
  // IV-A: kernels are the centroids of the occupied voxels (of this level's |P|).
  // (A sub-sampled workspace already holds only the level's sample: UseSample.)
  const std::vector<std::uint32_t> subset =
      rw->prepared == rw->full
          ? SampleSubset(p_base.size(), ctx.level->sample_fraction, Mix(seed, 1))
          : std::vector<std::uint32_t>{};
  const std::size_t points = subset.empty() ? p_base.size() : subset.size();
  const VoxelGrid grid(p_base, subset, ctx.level->voxel_size_m);
  const std::vector<Kernel> kernels = SelectKernels(grid, p_base, cfg.kernels);
  lap("kernels");
  // Eq. 6: k = min(k_max, floor(gamma |P|)) nearest neighbours of each kernel.
  if (rep->points == 0) rep->k = AdaptiveK(cfg.neighbors, points);
  const Neighborhoods nb =
      FindNeighborhoods(grid, kernels, ctx.level->neighborhood, cfg.neighbors, points);
  lap("neighbors");
  // Eqs. 7-8: distance-weighted covariance, normal, planarity alpha and the filters.
  PlaneFitStats stats;
  out->planes = FitPlanes(p_base, nb, cfg.plane, &stats, &out->members);
  lap("plane_fit");
  // IV-A: normal homogenization decides which primitives enter the solver.
  HomogenizeConfig homogenize = cfg.homogenize;
  homogenize.enabled = homogenize.enabled && ctx.level->homogenize;
  HomogenizeStats hstats;
  out->selected = Homogenize(out->planes, homogenize, Mix(seed, 2), &hstats);
  if (ctx.diagnostics) {
    // Fig. 8: the primitives' normals before and after homogenization (first pass only).
    Diagnostics& d = *ctx.diagnostics;
    d.kernels += kernels.size();
    for (const Plane& pl : out->planes) d.normals_before.push_back(pl.normal.cast<float>());
    for (std::uint32_t i : out->selected)
      d.normals_after.push_back(out->planes[i].normal.cast<float>());
  }
  rep->selected += out->selected.size();
  rep->occupied_bins += hstats.occupied_bins;
  counts->selected = out->selected.size();
  counts->planes = out->planes.size();
  lap("homogenize");
  // Eq. 4: points of one primitive seen at motor angles at least the gap apart.
  if (ctx.level->residual == ResidualModel::kPointPair)
    out->pairs = BuildPairs(
        out->planes, out->selected, out->members, scan, cfg.correspondences, Mix(seed, 3));
  else
    out->selected =
        PlanesWithAngleSpread(out->planes, out->selected, out->members, scan, cfg.correspondences);
  lap("correspondences");
  rep->points += points;
  rep->kernels += kernels.size();
  rep->planes += out->planes.size();
  fit_stats->planarity += stats.planarity;
  fit_stats->trimmed += stats.trimmed;
  fit_stats->trimmed_points += stats.trimmed_points;
}

// A fingerprint of the primitives that enter the solve: the members of every selected one.
std::uint64_t Fingerprint(const std::vector<Primitives>& primitives) {
  std::uint64_t h = 0x11AB'0F15'C0DEull;
  for (const Primitives& pr : primitives) {
    h = Mix(h, pr.selected.size());
    for (const std::uint32_t p : pr.selected) {
      const std::uint32_t nb = pr.planes[p].neighborhood;
      h = Mix(h, pr.members.count(nb));
      for (std::uint32_t k = pr.members.offsets[nb]; k < pr.members.offsets[nb + 1]; ++k)
        h = Mix(h, pr.members.index[k]);
    }
  }
  return h;
}

// One outer pass: every recording's primitives (ExtractPrimitives), then one joint solve of
// eqs. 9-12 over all of them. A point-to-plane pass whose primitives are those of the pass
// before is not solved again: that solve, from where it ended, ends there (its normals are
// free parameters), so the pass reports it, unchanged.
PassReport RunPass(const PassContext& ctx,
                   Workspace* ws,
                   SolveState* state,
                   SolveReport* solve_report,
                   std::vector<RecordingCounts>* counts,
                   std::uint64_t* fingerprint) {
  const CalibrationConfig& cfg = *ctx.config;
  PassReport rep;
  rep.voxel_size_m = ctx.level->voxel_size_m;
  const Clock pass_clock;
  PlaneFitStats fit_stats;
  std::vector<Primitives> primitives(ws->recordings.size());
  std::vector<SolveProblem> parts;
  counts->assign(primitives.size(), {});
  for (std::size_t r = 0; r < ws->recordings.size(); ++r) {
    ExtractPrimitives(ctx,
                      RecordingSeed(ctx.seed, r),
                      *state,
                      &ws->recordings[r],
                      ws,
                      &rep,
                      &fit_stats,
                      &(*counts)[r],
                      &primitives[r]);
    const Primitives& pr = primitives[r];
    parts.push_back(SolveProblem{ws->recordings[r].prepared,
                                 &pr.planes,
                                 &pr.members,
                                 &pr.selected,
                                 &pr.pairs,
                                 cfg.plane.planarity_weights,
                                 ws->recordings[r].weight,
                                 ws->recordings[r].hold_translation});
  }
  *fingerprint = Fingerprint(primitives);
  const Clock solve_clock;
  if (ctx.level->residual == ResidualModel::kPointToPlane && ctx.previous_solve &&
      *fingerprint == ctx.previous_fingerprint) {
    *solve_report = *ctx.previous_solve;
    solve_report->cost_before = solve_report->cost_after;
    solve_report->iterations = 0;
    solve_report->iteration_costs = {solve_report->cost_after};
    rep.unchanged = true;
  } else {
    // Eqs. 9-12: weighted (w_i = alpha_i), Huber-robust Levenberg-Marquardt.
    *solve_report =
        Solve(parts, ctx.level->residual, cfg.solver, ctx.estimate_dt, ctx.dt_lo, ctx.dt_hi, state);
  }
  ws->timings.Add("solve", solve_clock.Seconds());
  for (std::size_t r = 0; r < counts->size() && r < solve_report->part_residuals.size(); ++r)
    (*counts)[r].residuals = solve_report->part_residuals[r];
  rep.residuals = solve_report->residuals;
  rep.cost_before = solve_report->cost_before;
  rep.cost_after = solve_report->cost_after;
  rep.solver_iterations = solve_report->iterations;
  rep.iteration_costs = solve_report->iteration_costs;
  rep.seconds = pass_clock.Seconds();
  if (ws->log) {
    ws->log(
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

// How far a pass moved the parameters in their 1-sigma: max_i |step_i| / sigma_i over the
// estimated ones; a step below the absolute tolerance counts as none, so does any step of a
// parameter whose 1-sigma is infinite (unconstrained: the verdict says so). Infinite when the
// solve gave no covariance.
double StepInSigmas(const Extrinsic& a,
                    const Extrinsic& b,
                    double dt_step,
                    const Uncertainty& u,
                    const OuterLoopConfig& c) {
  if (u.stddev.size() < 4) return std::numeric_limits<double>::infinity();
  const double steps[5] = {RadToDeg(std::abs(a.roll_rad - b.roll_rad)),
                           RadToDeg(std::abs(a.pitch_rad - b.pitch_rad)),
                           std::abs(a.translation.x() - b.translation.x()),
                           std::abs(a.translation.y() - b.translation.y()),
                           std::abs(dt_step)};
  const double floors[5] = {c.rotation_tolerance_deg,
                            c.rotation_tolerance_deg,
                            c.translation_tolerance_m,
                            c.translation_tolerance_m,
                            0.0};
  double worst = 0.0;
  for (std::size_t i = 0; i < u.stddev.size() && i < 5; ++i) {
    if (steps[i] <= floors[i] || std::isinf(u.stddev[i])) continue;
    worst = std::max(
        worst,
        u.stddev[i] > 0.0 ? steps[i] / u.stddev[i] : std::numeric_limits<double>::infinity());
  }
  return worst;
}

// A pass converged when it moved every parameter by at most the level's sigma_tolerance of its
// 1-sigma, or
// (the paper's test, when on) when its solve changed the cost by less than the relative tolerance.
bool PassConverged(const PassReport& rep, const LevelConfig& level, const OuterLoopConfig& c) {
  const double rel = rep.cost_before > 0 ? (rep.cost_before - rep.cost_after) / rep.cost_before : 0;
  return rep.unchanged || rep.step_sigmas <= level.sigma_tolerance ||
         (c.relative_cost_tolerance > 0.0 && rel < c.relative_cost_tolerance);
}

// A joint solve weights each recording by the inverse of its residual noise variance (a noisier
// scene, far walls or rough surfaces, must not dilute a cleaner one), normalised by the pooled
// variance; the variances are the last solve's (iteratively reweighted over the passes).
void UpdateWeights(const SolveReport& solve, Workspace* ws) {
  const std::size_t n = ws->recordings.size();
  if (n < 2 || solve.part_sigma2.size() != n || solve.part_weight.size() != n) return;
  std::vector<double> raw(n, 0.0);
  double sum = 0.0, count = 0.0;
  for (std::size_t r = 0; r < n; ++r) {
    raw[r] = solve.part_weight[r] > 0.0 ? solve.part_sigma2[r] / solve.part_weight[r] : 0.0;
    if (!(raw[r] > 0.0) || !std::isfinite(raw[r])) continue;
    const double residuals = static_cast<double>(solve.part_residuals[r]);
    sum += residuals * raw[r];
    count += residuals;
  }
  if (!(count > 0.0)) return;
  const double pooled = sum / count;
  for (std::size_t r = 0; r < n; ++r)
    if (raw[r] > 0.0 && std::isfinite(raw[r]))
      ws->recordings[r].weight = std::clamp(pooled / raw[r], 1e-2, 1e2);
}

// A joint solve holds the translation of a recording whose scene cannot constrain x and y (its
// own sensitivity to both below ObservabilityConfig::min_translation_sensitivity, as a floor's):
// its tiny, spurious information would otherwise pull the others' answer towards wherever its
// noise puts x and y. Once held, it stays held; never every recording (then the joint verdict
// says the translation is unconstrained).
void UpdateHolds(const SolveReport& solve, const ObservabilityConfig& c, Workspace* ws) {
  const std::size_t n = ws->recordings.size();
  if (n < 2 || solve.part_information.size() != n || solve.part_weight.size() != n) return;
  std::vector<bool> hold(n);
  std::size_t held = 0;
  for (std::size_t r = 0; r < n; ++r) {
    const Eigen::MatrixXd& H = solve.part_information[r];
    const double scale =
        solve.part_weight[r] * std::max<double>(1.0, static_cast<double>(solve.part_residuals[r]));
    hold[r] = ws->recordings[r].hold_translation ||
              (H.rows() >= 4 && H(2, 2) / scale < c.min_translation_sensitivity &&
               H(3, 3) / scale < c.min_translation_sensitivity);
    held += hold[r] ? 1 : 0;
  }
  if (held == n) return;
  for (std::size_t r = 0; r < n; ++r) ws->recordings[r].hold_translation = hold[r];
}

}  // namespace

JointTuning Workspace::Tuning() const {
  JointTuning t;
  for (const RecordingWork& rw : recordings) {
    t.weight.push_back(rw.weight);
    t.hold_translation.push_back(rw.hold_translation);
  }
  return t;
}

void Workspace::SetTuning(const JointTuning& t) {
  for (std::size_t r = 0; r < recordings.size(); ++r) {
    if (r < t.weight.size()) recordings[r].weight = t.weight[r];
    if (r < t.hold_translation.size()) recordings[r].hold_translation = t.hold_translation[r];
  }
}

void Workspace::ResetTuning() {
  for (RecordingWork& rw : recordings) {
    rw.weight = 1.0;
    rw.hold_translation = false;
  }
}

void Workspace::UseSample(double fraction, std::uint64_t level_seed) {
  const Clock clock;
  for (std::size_t r = 0; r < recordings.size(); ++r) {
    RecordingWork& rw = recordings[r];
    const PreparedScan& full = *rw.full;
    const std::vector<std::uint32_t> subset =
        SampleSubset(full.size(), fraction, Mix(RecordingSeed(level_seed, r), 1));
    if (subset.empty()) continue;  // every point
    PreparedScan& s = rw.sample;
    s = PreparedScan{};
    for (const std::uint32_t i : subset) {
      s.p_lidar.push_back(full.p_lidar[i]);
      s.time.push_back(full.time[i]);
      s.theta.push_back(full.theta[i]);
      s.omega.push_back(full.omega[i]);
      s.cos_theta.push_back(full.cos_theta[i]);
      s.sin_theta.push_back(full.sin_theta[i]);
      s.source.push_back(full.source[i]);
    }
    s.time_offset_s = full.time_offset_s;
    // The reference of every omega_excess: the full scan's until a re-look-up takes the
    // sample's own (any constant does: its share of a time offset step is a yaw, the gauge).
    s.mean_omega = full.mean_omega;
    rw.prepared = &s;
    rw.p_base.clear();
  }
  timings.Add("preprocess", clock.Seconds());
}

void Workspace::UseFull(double dt) {
  for (RecordingWork& rw : recordings) {
    if (rw.prepared != rw.full) rw.p_base.clear();
    rw.prepared = rw.full;
    rw.sample = PreparedScan{};
  }
  if (!recordings.empty() && recordings.front().full->time_offset_s != dt) UpdateMotorAngles(dt);
}

void Workspace::UpdateMotorAngles(double dt) {
  const Clock clock;
  for (RecordingWork& rw : recordings) limo::UpdateMotorAngles(*rw.motor, dt, rw.prepared);
  timings.Add("preprocess", clock.Seconds());
}

// Stage 9 at one level: re-assemble, re-extract and re-solve until the pass converges.
LevelRun RunLevel(std::size_t li,
                  const LevelConfig& level,
                  SolveState state,
                  const LevelContext& lc,
                  Workspace* ws,
                  Diagnostics* diagnostics,
                  const StopRule& stop) {
  const CalibrationConfig& config = *lc.config;
  const PreparedScan* prepared = ws->recordings.front().prepared;  // every one at one offset
  const LogCallback& log = ws->log;
  LevelRun run;
  std::uint64_t fingerprint = 0;  // of the last pass's primitives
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
      ws->UpdateMotorAngles(state.time_offset_s);
    }
    const Extrinsic before = ExtrinsicOf(state);
    const double dt_before = state.time_offset_s;
    const PassContext ctx{&config,
                          &level,
                          lc.estimate_dt,
                          lc.dt0 - lc.margin,
                          lc.dt0 + lc.margin,
                          Mix(config.seed, li),
                          run.passes.empty() ? diagnostics : nullptr,
                          run.passes.empty() ? nullptr : &run.last_solve,
                          fingerprint};
    SolveReport solve;
    std::vector<RecordingCounts> counts;
    PassReport rep = RunPass(ctx, ws, &state, &solve, &counts, &fingerprint);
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
    rep.step_sigmas = StepInSigmas(
        before, rep.estimate, state.time_offset_s - dt_before, pass_uncertainty, config.outer);
    run.converged = PassConverged(rep, level, config.outer);
    if (log)
      log(
          Format("  cost %.6g -> %.6g in %d iterations; roll %.5f pitch %.5f deg, x %.5f y "
                 "%.5f m, dt %.6f s; moved %.2f sigma; %.3f s",
                 rep.cost_before,
                 rep.cost_after,
                 rep.solver_iterations,
                 RadToDeg(rep.estimate.roll_rad),
                 RadToDeg(rep.estimate.pitch_rad),
                 rep.estimate.translation.x(),
                 rep.estimate.translation.y(),
                 rep.time_offset_s,
                 rep.step_sigmas,
                 rep.seconds));
    run.passes.push_back(rep);
    run.last_solve = solve;
    run.last_uncertainty = pass_uncertainty;
    run.last_counts = std::move(counts);
    UpdateWeights(solve, ws);
    UpdateHolds(solve, config.observability, ws);
    // A displaced start ends as soon as it agrees with a start that already ended.
    if (stop && stop(rep.estimate)) run.converged = true;
  }
  run.state = state;
  run.prepared_offset_s = prepared->time_offset_s;
  run.tuning = ws->Tuning();
  return run;
}

}  // namespace limo::detail
