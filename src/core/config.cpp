// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/core/config.hpp"

#include <cmath>
#include <sstream>

#include "limo/core/enum_names.hpp"
#include "limo/core/error.hpp"
#include "limo/core/problems.hpp"

namespace limo {

CalibrationConfig MakeVanillaConfig(CalibrationConfig c) {
  // The paper's baseline (Skaloud & Lichti style, Sec. V-B): every planar primitive enters,
  // unweighted, on 1.0 m voxels with radius neighbourhoods of 1.5 voxels, as published.
  c.method = "vanilla";
  c.kernels.voxel_size_m = 1.0;
  c.plane.distance_weighting = false;
  c.plane.spectrum = Spectrum::kPointSingularValues;
  c.plane.min_planarity = 0.0;
  c.plane.max_linearity = 0.5;
  c.plane.max_condition = 0.0;
  c.plane.planarity_weights = false;
  c.plane.trim_sigma = 0.0;
  c.plane.max_relative_thickness = 0.0;
  c.homogenize.enabled = false;
  c.correspondences.pairing = PairStrategy::kStar;
  c.outer.levels = {{1.0, 1.0, 8, ResidualModel::kPointPair, NeighborhoodMode::kRadius, false}};
  c.outer.relative_cost_tolerance = 1e-6;     // the paper's test
  c.starts.count = 1;                         // one start, as published
  c.solver.pair_solver = PairSolver::kCeres;  // the published solve: Ceres on the pair blocks
  c.solver.step_sigma_tolerance = 0.0;        // and its function tolerance alone
  return c;
}

CalibrationConfig MakePaperConfig(double voxel_size_m, double min_planarity, CalibrationConfig c) {
  c.method = "limo";
  c.kernels.voxel_size_m = voxel_size_m;
  c.plane.min_planarity = min_planarity;
  c.outer.levels = {
      {voxel_size_m, 1.0, 6, ResidualModel::kPointPair, NeighborhoodMode::kAdaptiveKnn, true}};
  c.outer.relative_cost_tolerance = 1e-6;  // the paper's test
  c.starts.count = 1;                      // one start, as the paper
  return c;
}

namespace {

bool Finite(double v) { return std::isfinite(v); }

// The input window.
void CheckInput(const CalibrationConfig& c, Problems* p) {
  const auto& in = c.input;
  p->Check(Finite(in.start_s) && in.start_s >= 0.0, "input.start_s must be >= 0");
  p->Check(Finite(in.duration_s) && in.duration_s >= 0.0,
           "input.duration_s must be >= 0 (0 = to the end)");
  p->Check(Finite(in.max_uncovered_fraction) && in.max_uncovered_fraction >= 0.0 &&
               in.max_uncovered_fraction <= 1.0,
           "input.max_uncovered_fraction must be in [0, 1]");
}

// Stage 0: ranges, encoder gaps, speeds, crop boxes.
void CheckPreprocess(const CalibrationConfig& c, Problems* p) {
  const auto& pre = c.preprocess;
  p->Check(Finite(pre.min_range_m) && pre.min_range_m >= 0.0,
           "preprocess.min_range_m must be >= 0");
  p->Check(Finite(pre.max_range_m) && pre.max_range_m > pre.min_range_m,
           "preprocess.max_range_m must exceed preprocess.min_range_m");
  p->Check(Finite(pre.max_encoder_gap_s) && pre.max_encoder_gap_s > 0.0,
           "preprocess.max_encoder_gap_s must be > 0");
  p->Check(Finite(pre.max_motor_speed_rad_s) && pre.max_motor_speed_rad_s >= 0.0,
           "preprocess.max_motor_speed_rad_s must be >= 0 (0 = off)");
  p->Check(Finite(pre.max_plausible_speed_rad_s) && pre.max_plausible_speed_rad_s > 0.0,
           "preprocess.max_plausible_speed_rad_s must be > 0");
  for (std::size_t i = 0; i < pre.crop_boxes.size(); ++i) {
    const CropBox& b = pre.crop_boxes[i];
    const std::string at = "preprocess.crop_boxes[" + std::to_string(i) + "]";
    bool finite = true, ordered = true;
    for (int a = 0; a < 3; ++a) {
      finite = finite && Finite(b.min_m[a]) && Finite(b.max_m[a]);
      ordered = ordered && b.min_m[a] < b.max_m[a];
    }
    p->Check(finite, at + ": min_m and max_m must be finite");
    p->Check(!finite || ordered, at + ": min_m must be below max_m on every axis (x, y, z)");
  }
}

// Stages 2-8: kernels, neighbourhoods, planes, homogenization, correspondences.
void CheckStages(const CalibrationConfig& c, Problems* p) {
  p->Check(Finite(c.kernels.voxel_size_m) && c.kernels.voxel_size_m > 0.0,
           "kernels.voxel_size_m must be > 0");
  p->Check(c.kernels.min_points_per_voxel >= 1, "kernels.min_points_per_voxel must be >= 1");
  const auto& nb = c.neighbors;
  p->Check(nb.k_min >= 3, "neighbors.k_min must be >= 3 (a plane needs 3 points)");
  p->Check(nb.k_max >= nb.k_min, "neighbors.k_max must be >= neighbors.k_min");
  p->Check(Finite(nb.gamma) && nb.gamma > 0.0 && nb.gamma <= 1.0,
           "neighbors.gamma must be in (0, 1]");
  p->Check(Finite(nb.radius_factor) && nb.radius_factor > 0.0,
           "neighbors.radius_factor must be > 0");
  p->Check(nb.max_radius_points >= nb.k_min, "neighbors.max_radius_points must be >= k_min");
  p->Check(nb.max_voxel_points >= nb.k_min, "neighbors.max_voxel_points must be >= k_min");
  const auto& pl = c.plane;
  p->Check(Finite(pl.min_planarity) && pl.min_planarity >= 0.0 && pl.min_planarity <= 1.0,
           "plane.min_planarity must be in [0, 1]");
  p->Check(Finite(pl.max_condition) && (pl.max_condition == 0.0 || pl.max_condition >= 1.0),
           "plane.max_condition must be 0 (off) or >= 1");
  p->Check(Finite(pl.max_linearity) && pl.max_linearity >= 0.0 && pl.max_linearity <= 1.0,
           "plane.max_linearity must be in [0, 1] (0 = off)");
  p->Check(Finite(pl.max_thickness_m) && pl.max_thickness_m >= 0.0,
           "plane.max_thickness_m must be >= 0 (0 = off)");
  p->Check(Finite(pl.trim_sigma) && pl.trim_sigma >= 0.0,
           "plane.trim_sigma must be >= 0 (0 = off)");
  p->Check(Finite(pl.trim_floor_m) && pl.trim_floor_m >= 0.0, "plane.trim_floor_m must be >= 0");
  p->Check(Finite(pl.max_trimmed_fraction) && pl.max_trimmed_fraction >= 0.0 &&
               pl.max_trimmed_fraction < 1.0,
           "plane.max_trimmed_fraction must be in [0, 1)");
  p->Check(Finite(pl.max_relative_thickness) &&
               (pl.max_relative_thickness == 0.0 || pl.max_relative_thickness >= 1.0),
           "plane.max_relative_thickness must be 0 (off) or >= 1");
  p->Check(
      Finite(c.homogenize.bin_deg) && c.homogenize.bin_deg > 0.0 && c.homogenize.bin_deg <= 90.0,
      "homogenize.bin_deg must be in (0, 90]");
  const auto& co = c.correspondences;
  p->Check(
      Finite(co.min_angle_gap_deg) && co.min_angle_gap_deg >= 0.0 && co.min_angle_gap_deg <= 180.0,
      "correspondences.min_angle_gap_deg must be in [0, 180]");
  p->Check(co.pairs_per_point >= 1, "correspondences.pairs_per_point must be >= 1");
  p->Check(co.max_pairs_per_plane >= 0, "correspondences.max_pairs_per_plane must be >= 0");
}

// The solver (eqs. 9-12).
void CheckSolver(const CalibrationConfig& c, Problems* p) {
  const auto& so = c.solver;
  p->Check(Finite(so.huber_m) && so.huber_m > 0.0, "solver.huber_m must be > 0");
  p->Check(so.max_iterations >= 1, "solver.max_iterations must be >= 1");
  p->Check(Finite(so.function_tolerance) && so.function_tolerance > 0.0,
           "solver.function_tolerance must be > 0");
  p->Check(Finite(so.step_sigma_tolerance) && so.step_sigma_tolerance >= 0.0,
           "solver.step_sigma_tolerance must be >= 0");
  p->Check(so.threads >= 0, "solver.threads must be >= 0 (0 = all cores)");
  p->Check(Finite(so.min_speed_variation) && so.min_speed_variation >= 0.0,
           "solver.min_speed_variation must be >= 0");
  p->Check(Finite(so.max_time_offset_step_s) && so.max_time_offset_step_s > 0.0,
           "solver.max_time_offset_step_s must be > 0");
  p->Check(Finite(so.score_bin_deg) && so.score_bin_deg >= 0.0,
           "solver.score_bin_deg must be >= 0 (0 = no bins)");
}

// Stage 9: the levels and their convergence tests.
void CheckOuterLoop(const CalibrationConfig& c, Problems* p) {
  for (std::size_t i = 0; i < c.outer.levels.size(); ++i) {
    const auto& l = c.outer.levels[i];
    const std::string at = "outer.levels[" + std::to_string(i) + "]";
    p->Check(Finite(l.voxel_size_m) && l.voxel_size_m > 0.0, at + ".voxel_size_m must be > 0");
    p->Check(Finite(l.sample_fraction) && l.sample_fraction > 0.0 && l.sample_fraction <= 1.0,
             at + ".sample_fraction must be in (0, 1]");
    p->Check(l.max_outer_iterations >= 1, at + ".max_outer_iterations must be >= 1");
    p->Check(Finite(l.sigma_tolerance) && l.sigma_tolerance >= 0.0,
             at + ".sigma_tolerance must be >= 0");
  }
  p->Check(Finite(c.outer.relative_cost_tolerance) && c.outer.relative_cost_tolerance >= 0.0,
           "outer.relative_cost_tolerance must be >= 0");
  p->Check(Finite(c.outer.rotation_tolerance_deg) && c.outer.rotation_tolerance_deg >= 0.0,
           "outer.rotation_tolerance_deg must be >= 0");
  p->Check(Finite(c.outer.translation_tolerance_m) && c.outer.translation_tolerance_m >= 0.0,
           "outer.translation_tolerance_m must be >= 0");
}

// The first level's starts.
void CheckStarts(const CalibrationConfig& c, Problems* p) {
  const auto& st = c.starts;
  p->Check(st.count >= 1 && st.count <= 64, "starts.count must be in [1, 64]");
  p->Check(Finite(st.spread_deg) && st.spread_deg >= 0.0 && st.spread_deg <= 45.0,
           "starts.spread_deg must be in [0, 45]");
  p->Check(Finite(st.spread_m) && st.spread_m >= 0.0 && st.spread_m <= 1.0,
           "starts.spread_m must be in [0, 1]");
  p->Check(Finite(st.agree_deg) && st.agree_deg > 0.0, "starts.agree_deg must be > 0");
  p->Check(Finite(st.agree_m) && st.agree_m > 0.0, "starts.agree_m must be > 0");
  p->Check(Finite(st.confirm_sigmas) && st.confirm_sigmas >= 0.0,
           "starts.confirm_sigmas must be >= 0");
}

// The verdict thresholds.
void CheckObservability(const CalibrationConfig& c, Problems* p) {
  const auto& ob = c.observability;
  p->Check(Finite(ob.weak_rotation_deg) && ob.weak_rotation_deg > 0.0,
           "observability.weak_rotation_deg must be > 0");
  p->Check(Finite(ob.weak_translation_m) && ob.weak_translation_m > 0.0,
           "observability.weak_translation_m must be > 0");
  p->Check(Finite(ob.weak_time_offset_s) && ob.weak_time_offset_s > 0.0,
           "observability.weak_time_offset_s must be > 0");
  p->Check(Finite(ob.cluster_size_m) && ob.cluster_size_m >= 0.0,
           "observability.cluster_size_m must be >= 0");
  p->Check(Finite(ob.sigma_scale) && ob.sigma_scale > 0.0, "observability.sigma_scale must be > 0");
  p->Check(Finite(ob.unconstrained_factor) && ob.unconstrained_factor >= 1.0,
           "observability.unconstrained_factor must be >= 1");
  p->Check(Finite(ob.min_translation_sensitivity) && ob.min_translation_sensitivity >= 0.0,
           "observability.min_translation_sensitivity must be >= 0");
  p->Check(Finite(ob.min_rotation_sensitivity) && ob.min_rotation_sensitivity >= 0.0,
           "observability.min_rotation_sensitivity must be >= 0");
  p->Check(Finite(ob.min_rotation_deg) && ob.min_rotation_deg >= 0.0,
           "observability.min_rotation_deg must be >= 0");
}

}  // namespace

void Validate(const CalibrationConfig& c) {
  Problems p("configuration");
  p.Check(c.method == "limo" || c.method == "vanilla", "method must be 'limo' or 'vanilla'");
  for (const auto check : {CheckInput,
                           CheckPreprocess,
                           CheckStages,
                           CheckSolver,
                           CheckOuterLoop,
                           CheckStarts,
                           CheckObservability})
    check(c, &p);
  p.ThrowIfAny();
}

namespace {

template <typename E, std::size_t N>
void ParseName(const std::string& s,
               const char* what,
               const std::pair<const char*, E> (&table)[N],
               E* out) {
  if (detail::ValueOf(table, s, out)) return;
  throw Error(ErrorCode::kInvalidConfig,
              "unknown " + std::string(what) + " '" + s +
                  "' (expected one of: " + detail::NamesOf(table) + ")");
}

using detail::NameOf;

const std::pair<const char*, NeighborhoodMode> kNeighborhoodNames[] = {
    {"adaptive_knn", NeighborhoodMode::kAdaptiveKnn},
    {"radius", NeighborhoodMode::kRadius},
    {"voxel", NeighborhoodMode::kVoxel}};
const std::pair<const char*, Spectrum> kSpectrumNames[] = {
    {"covariance_eigenvalues", Spectrum::kCovarianceEigenvalues},
    {"point_singular_values", Spectrum::kPointSingularValues}};
const std::pair<const char*, PairStrategy> kPairNames[] = {{"star", PairStrategy::kStar},
                                                           {"random", PairStrategy::kRandom}};
const std::pair<const char*, ResidualModel> kResidualNames[] = {
    {"point_pair", ResidualModel::kPointPair}, {"point_to_plane", ResidualModel::kPointToPlane}};
const std::pair<const char*, TimeOffsetMode> kTimeOffsetNames[] = {
    {"off", TimeOffsetMode::kOff}, {"on", TimeOffsetMode::kOn}, {"auto", TimeOffsetMode::kAuto}};
const std::pair<const char*, RefineSolver> kRefineSolverNames[] = {
    {"ceres", RefineSolver::kCeres}, {"reduced", RefineSolver::kReduced}};
const std::pair<const char*, PairSolver> kPairSolverNames[] = {{"analytic", PairSolver::kAnalytic},
                                                               {"ceres", PairSolver::kCeres}};
const std::pair<const char*, CovarianceModel> kCovarianceNames[] = {
    {"independent", CovarianceModel::kIndependent},
    {"cluster_robust", CovarianceModel::kClusterRobust}};
const std::pair<const char*, CropFrame> kCropFrameNames[] = {{"base", CropFrame::kBase},
                                                             {"lidar", CropFrame::kLidar}};

}  // namespace

const char* ToString(NeighborhoodMode v) { return NameOf(kNeighborhoodNames, v); }
const char* ToString(Spectrum v) { return NameOf(kSpectrumNames, v); }
const char* ToString(PairStrategy v) { return NameOf(kPairNames, v); }
const char* ToString(ResidualModel v) { return NameOf(kResidualNames, v); }
const char* ToString(TimeOffsetMode v) { return NameOf(kTimeOffsetNames, v); }
const char* ToString(RefineSolver v) { return NameOf(kRefineSolverNames, v); }
const char* ToString(PairSolver v) { return NameOf(kPairSolverNames, v); }
const char* ToString(CovarianceModel v) { return NameOf(kCovarianceNames, v); }
const char* ToString(CropFrame v) { return NameOf(kCropFrameNames, v); }
void FromString(const std::string& s, NeighborhoodMode* v) {
  ParseName(s, "neighborhood mode", kNeighborhoodNames, v);
}
void FromString(const std::string& s, Spectrum* v) { ParseName(s, "spectrum", kSpectrumNames, v); }
void FromString(const std::string& s, PairStrategy* v) {
  ParseName(s, "pairing strategy", kPairNames, v);
}
void FromString(const std::string& s, ResidualModel* v) {
  ParseName(s, "residual model", kResidualNames, v);
}
void FromString(const std::string& s, TimeOffsetMode* v) {
  ParseName(s, "time offset mode", kTimeOffsetNames, v);
}
void FromString(const std::string& s, RefineSolver* v) {
  ParseName(s, "refine solver", kRefineSolverNames, v);
}
void FromString(const std::string& s, PairSolver* v) {
  ParseName(s, "pair solver", kPairSolverNames, v);
}
void FromString(const std::string& s, CovarianceModel* v) {
  ParseName(s, "covariance model", kCovarianceNames, v);
}
void FromString(const std::string& s, CropFrame* v) {
  ParseName(s, "crop box frame", kCropFrameNames, v);
}

}  // namespace limo
