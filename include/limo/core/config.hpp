// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Every parameter of the calibration, one plain struct per pipeline stage.
///
/// The in-class initialisers below are the only place where defaults live. `config/default.yaml`
/// mirrors these structs one to one (section = struct, key = field) and a test checks that it
/// matches them. Units are given in brackets.

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace limo {

/// @brief Which part of a recording is read (bag and plain-file readers, before stage 0).
struct InputConfig {
  double start_s = 0.0;     ///< [s] skip this much of the recording (bags: from the bag's start,
                            ///< files: from the first point's time)
  double duration_s = 0.0;  ///< [s] read this much from start_s; 0 = to the end
  std::size_t max_points = 500000;       ///< keep the first this many points (paper: 500k); 0 = all
  double max_uncovered_fraction = 0.01;  ///< error if more of the points fall outside the
                                         ///< encoder's time span (the motor stream must cover them)
};

/// @brief The frame a crop box is given in.
enum class CropFrame {
  kBase,   ///< B: parts fixed to the robot (body, legs, a mast), placed with the initial rig
  kLidar,  ///< L: parts that turn with the LiDAR (its mount, a cable)
};

/// @brief An axis-aligned box of space whose points are dropped (PreprocessConfig::crop_boxes).
///
/// A `base` box is tested at p_B = Rz(theta(t)) (R_motor_lidar p_L + t_motor_lidar) with the
/// INITIAL rig guess and its time offset: the guess is off by a few degrees and centimetres, so
/// give the box a margin of a few centimetres. A `lidar` box is tested at p_L itself.
struct CropBox {
  CropFrame frame = CropFrame::kBase;
  std::array<double, 3> min_m = {0.0, 0.0, 0.0};  ///< [m] lower corner (x, y, z) in `frame`
  std::array<double, 3> max_m = {0.0, 0.0, 0.0};  ///< [m] upper corner, above min_m on every axis
};

/// @brief Stage 0: which points enter the calibration.
struct PreprocessConfig {
  double min_range_m = 1.0;        ///< [m] drop closer points (robot body, mount, slip ring)
  double max_range_m = 40.0;       ///< [m] drop farther points (Mid-360: 40 m at 10 % reflectivity)
  double max_encoder_gap_s = 0.1;  ///< [s] drop points whose bracketing encoder samples are
                                   ///< farther apart than this (encoder dropouts)
  double max_motor_speed_rad_s = 0.0;  ///< [rad/s] drop points where |omega| exceeds this; 0 = off
  double max_plausible_speed_rad_s = 60.0;  ///< [rad/s] a mean encoder speed above this (570
                                            ///< rpm) is an input error (units?)
  /// Points inside any of these boxes are dropped (closed boxes; empty = none). For a body that
  /// reaches beyond min_range_m, or a mount the LiDAR sees; see docs/method.md.
  std::vector<CropBox> crop_boxes;
};

/// @brief Stage 2 (paper IV-A): voxel kernels.
struct KernelConfig {
  double voxel_size_m = 1.0;      ///< [m] voxel edge; a kernel is the centroid of one voxel
  int min_points_per_voxel = 10;  ///< voxels with fewer points give no kernel
};

/// @brief How the neighbourhood of a kernel is formed.
enum class NeighborhoodMode {
  kAdaptiveKnn,  ///< paper eq. 6: the k nearest points, k = min(k_max, floor(gamma * |P|))
  kRadius,       ///< vanilla baseline: all points within radius_factor * voxel (capped)
  kVoxel,        ///< every point of the kernel's voxel (nearest max_voxel_points kept)
};

/// @brief Stage 3 (paper eq. 6): neighbourhood of each kernel.
struct NeighborConfig {
  int k_max = 50;       ///< upper bound on k (paper: 50)
  double gamma = 0.01;  ///< k = floor(gamma * |P|), |P| = points that entered this outer pass
  int k_min = 10;       ///< fewer neighbours than this: no primitive
  double radius_factor = 1.5;   ///< radius mode: radius = factor * voxel_size_m
  int max_radius_points = 400;  ///< radius mode: nearest points kept at most
  int max_voxel_points = 256;   ///< voxel mode: nearest points to the kernel kept at most
};

/// @brief Which spectrum eq. 8 is evaluated on.
enum class Spectrum {
  kCovarianceEigenvalues,  ///< eigenvalues of the (weighted) 3x3 covariance, as the paper says
  kPointSingularValues,    ///< singular values of the centred point matrix, as the published code
};

/// @brief Stage 4-5 (paper eqs. 7-9): local plane fit, planarity and filters.
struct PlaneFitConfig {
  bool distance_weighting = true;  ///< eq. 7: w = 1 - sqrt(d_i / d_max) on squared distances
  Spectrum spectrum = Spectrum::kCovarianceEigenvalues;  ///< the s_i of eq. 8
  double min_planarity = 0.5;    ///< keep alpha = 2(s1 - s2)/(s0 + s1 + s2) >= this (eq. 8)
  double max_condition = 0.0;    ///< discard s0/s2 above this; 0 = off (see docs/method.md)
  double max_linearity = 0.0;    ///< discard (s0 - s1)/s0 above this; 0 = off (vanilla: 0.5)
  double max_thickness_m = 0.0;  ///< discard planes whose rms thickness exceeds this; 0 = off
  double trim_sigma = 3.0;  ///< drop members farther than this many robust sigmas from the plane
                            ///< and refit (points of another surface at edges); 0 = off
  double trim_floor_m = 0.002;          ///< [m] members this close to the plane are never dropped
  double max_trimmed_fraction = 0.3;    ///< discard primitives that lose more of their members
  double max_relative_thickness = 2.0;  ///< discard planes thicker than this times the median
                                        ///< thickness of all candidates (edges, corners); 0 = off
  bool planarity_weights = true;        ///< eq. 9: w_i = alpha_i in the cost (false: w_i = 1)
};

/// @brief Stage 6: normal homogenization over (theta, phi) bins.
struct HomogenizeConfig {
  bool enabled = true;
  double bin_deg = 10.0;  ///< [deg] bin edge for theta = acos(n_z) and phi = atan2(n_y, n_x)
};

/// @brief How the point pairs of one primitive are formed.
enum class PairStrategy {
  kStar,    ///< every point against the point nearest the kernel (the published code)
  kRandom,  ///< every point against a random partner (seeded); no shared reference
};

/// @brief Which residual the solver minimises.
enum class ResidualModel {
  kPointPair,     ///< paper eq. 4: r = n^T [p_B(t_m) - p_B(t_n)]
  kPointToPlane,  ///< r = n^T [p_B(t_j) - c], c the primitive's centroid moving with the estimate
};

/// @brief Stage 7 (paper eq. 4): correspondences.
struct CorrespondenceConfig {
  double min_angle_gap_deg = 60.0;  ///< [deg] |wrap(theta_m - theta_n)| must reach this
  PairStrategy pairing = PairStrategy::kRandom;
  int pairs_per_point = 1;      ///< random pairing: partners drawn per point
  int max_pairs_per_plane = 0;  ///< cap per primitive; 0 = no cap
};

/// @brief When the encoder-to-LiDAR time offset is estimated.
enum class TimeOffsetMode {
  kOff,   ///< held at the rig's motor.time_offset_s
  kOn,    ///< always estimated
  kAuto,  ///< estimated when the motor speed varies enough to make it observable
};

/// @brief Which solver minimises the point-to-plane levels (ResidualModel::kPointToPlane).
enum class RefineSolver {
  kCeres,    ///< Ceres DENSE_SCHUR on internal::PointToPlaneResidual blocks
  kReduced,  ///< SolveReduced: the same cost, normals eliminated analytically (faster)
};

/// @brief Which solver minimises the point-pair levels (ResidualModel::kPointPair).
enum class PairSolver {
  kAnalytic,  ///< SolvePairs: the same cost, its <= 5x5 system summed in parallel (faster)
  kCeres,     ///< Ceres DENSE_NORMAL_CHOLESKY on internal::PointPairResidual blocks
};

/// @brief Stage 8: the Ceres problem.
struct SolverConfig {
  double huber_m = 0.05;    ///< [m] Huber scale: about 2.5 sigma of a pair residual at 2 cm noise
  int max_iterations = 50;  ///< Levenberg-Marquardt iterations per solve
  double function_tolerance = 1e-6;  ///< relative cost change that ends a solve (paper)
  /// The analytic solvers (PairSolver::kAnalytic, RefineSolver::kReduced) also end a solve when
  /// the next step would move no calibration parameter by more than this fraction of its
  /// 1-sigma (independent residuals, from the current linearisation): what is left of the way
  /// to the minimum is noise. 0: off (the function tolerance alone, as Ceres).
  double step_sigma_tolerance = 0.1;
  int threads = 0;  ///< 0 = hardware concurrency
  TimeOffsetMode time_offset = TimeOffsetMode::kAuto;
  double min_speed_variation = 0.05;     ///< auto: std(omega)/mean|omega| needed to estimate dt
  double max_time_offset_step_s = 0.05;  ///< [s] bound of |dt - dt_initial|
  /// Which solver minimises the point-to-plane levels. Both minimise the same cost; kReduced
  /// eliminates the primitives' normals analytically and is faster.
  RefineSolver refine_solver = RefineSolver::kReduced;
  /// Which solver minimises the point-pair levels. Both minimise the same cost; kAnalytic sums
  /// the pairs' Gauss-Newton system in parallel, deterministically, and is faster.
  PairSolver pair_solver = PairSolver::kAnalytic;
  /// [deg] kReduced: the solve also returns every primitive's score per bin of the motor angle
  /// of this width (SolveReport::bin_scores), which the cluster-robust covariance clusters by
  /// (errors shared by the points of one time: encoder, vibration); 0: none
  double score_bin_deg = 5.0;
};

/// @brief One level of the coarse-to-fine schedule.
struct LevelConfig {
  double voxel_size_m = 1.0;     ///< [m] kernel voxel edge at this level
  double sample_fraction = 1.0;  ///< fraction of the points the neighbourhoods are taken from
  int max_outer_iterations = 5;  ///< re-extractions at this level at most
  ResidualModel residual = ResidualModel::kPointPair;  ///< the cost minimised at this level
  NeighborhoodMode neighborhood = NeighborhoodMode::kAdaptiveKnn;  ///< primitives' support
  bool homogenize = true;  ///< normal homogenization at this level (and HomogenizeConfig::enabled)
  /// The level's own test: it has converged (and ends) when its last pass moved every
  /// parameter by at most this many of its 1-sigma (from this level's solve), or found the
  /// primitives of the pass before. A coarse level re-draws its sub-sample and pairs every pass,
  /// which moves its answer by about its 1-sigma: it only has to reach the next level's basin.
  double sigma_tolerance = 0.5;
};

/// @brief Stage 9: outer loop (re-assemble, re-extract, re-solve).
struct OuterLoopConfig {
  /// Levels run in order; empty means one level at KernelConfig::voxel_size_m.
  std::vector<LevelConfig> levels = {
      // coarse: the paper's kernels, kNN, homogenization and pair residual on 1/8 of |P|
      {2.0, 0.125, 12, ResidualModel::kPointPair, NeighborhoodMode::kAdaptiveKnn, true, 3.0},
      // refinement on every planar primitive: whole voxels, point-to-plane (docs/method.md)
      {0.5, 1.0, 8, ResidualModel::kPointToPlane, NeighborhoodMode::kVoxel, false}};
  /// [deg] a roll/pitch change below this counts as none (a 1-sigma below it is not resolved)
  double rotation_tolerance_deg = 1e-4;
  double translation_tolerance_m = 1e-5;  ///< [m] the same for x/y
  /// The paper's test: a level also converges when its solve changed the cost by less than
  /// this relative amount; 0 = off (the default method: the sigma test alone; the paper's
  /// baselines, MakeVanillaConfig / MakePaperConfig: 1e-6)
  double relative_cost_tolerance = 0.0;
};

/// @brief Several starts of the first (coarse) level, for a wide basin of convergence.
///
/// The first level runs from the initial guess and from `count - 1` guesses displaced from it by
/// spread_deg in roll/pitch and spread_m in x/y (evenly spaced directions). Their ends are grouped
/// by the agreement tolerances (a displaced start stops as soon as it agrees with an earlier one);
/// the largest group wins and goes on to the next levels from the initial guess when it belongs
/// to the group, else from the group's lowest cost per residual. The result reports how many
/// starts agreed.
struct StartsConfig {
  int count = 3;            ///< starts of the first level, the initial guess included; 1 = off
  double spread_deg = 5.0;  ///< [deg] roll/pitch displacement of the extra starts
  double spread_m = 0.05;   ///< [m] x/y displacement of the extra starts
  double agree_deg = 0.1;   ///< [deg] two ends agree when roll and pitch differ by less than this
  double agree_m = 0.01;    ///< [m] ... and x and y by less than this (the first level is coarse)
  /// A start that did not agree at the first level runs the finer levels too, and agrees when
  /// it ends within this many of the result's 1-sigma of it in every parameter
  double confirm_sigmas = 3.0;
};

/// @brief How the covariance of the calibrated parameters is computed (docs/trust.md).
enum class CovarianceModel {
  /// sigma^2 H^-1: every residual independent (too small: one primitive's residuals share its
  /// error, from its surface's roughness and shape to the points' common motor angles)
  kIndependent,
  /// The cluster-robust sandwich H^-1 (sum_c s_c s_c^T) H^-1 over clusters of primitives, s_c
  /// the sum of the scores of cluster c's primitives (SolveReport::scores)
  kClusterRobust,
};

/// @brief Thresholds of the per-parameter observability verdict (see docs/method.md) and how
/// the 1-sigma is computed (docs/trust.md).
struct ObservabilityConfig {
  CovarianceModel covariance = CovarianceModel::kClusterRobust;
  /// [m] kClusterRobust: primitives whose base-frame centroids fall in one cube of this edge are
  /// one cluster (their errors may be correlated, e.g. one wall's shape); 0: one per primitive
  double cluster_size_m = 0.0;
  /// Factor on every 1-sigma, calibrated on the benchmark matrix (docs/trust.md, docs/matrix.md):
  /// the errors there exceed what the last solve's residuals show (their worst by 1.55x: the
  /// passes' re-extraction, the surfaces' shape, the motor's and mount's errors over time), so
  /// the covariance is scaled to keep every error of the matrix within 3 sigma
  double sigma_scale = 1.6;
  double weak_rotation_deg = 0.01;     ///< [deg] 1-sigma of roll/pitch above this: "weak"
  double weak_translation_m = 0.0005;  ///< [m] 1-sigma of x/y above this: "weak"
  double weak_time_offset_s = 0.001;   ///< [s] 1-sigma of the time offset above this: "weak"
  double unconstrained_factor = 20.0;  ///< 1-sigma above factor * weak threshold: "unconstrained"
  /// [1/m^2] x/y whose sensitivity (Uncertainty::sensitivity, the mean squared horizontal part
  /// of the normals a residual sees) is below this are "unconstrained" (floor only: ~1e-5;
  /// scenes with walls: 0.07 to 0.3), below 10x this "weak"
  double min_translation_sensitivity = 1e-3;
  /// [m^2 / rad^2] roll/pitch with a sensitivity below this are "unconstrained", below 10x "weak"
  double min_rotation_sensitivity = 1e-3;
  double min_rotation_deg = 300.0;  ///< [deg] less motor travel over the scan adds a hint
};

/// @brief Everything the calibration needs besides the data and the initial rig.
struct CalibrationConfig {
  std::string method = "limo";  ///< "limo" or "vanilla" (informational; see MakeVanillaConfig)
  InputConfig input;
  PreprocessConfig preprocess;
  KernelConfig kernels;
  NeighborConfig neighbors;
  PlaneFitConfig plane;
  HomogenizeConfig homogenize;
  CorrespondenceConfig correspondences;
  SolverConfig solver;
  OuterLoopConfig outer;
  StartsConfig starts;
  ObservabilityConfig observability;
  std::uint64_t seed = 1;  ///< seeds every random choice (sub-sampling, pairing, bins)
};

/// @brief The paper's baseline: every planar primitive, no reweighting, no homogenization,
/// radius neighbourhoods on 1.0 m voxels, unweighted covariance, star pairs, one start.
CalibrationConfig MakeVanillaConfig(CalibrationConfig base = {});

/// @brief The paper's LiMo-Calib alone at one voxel size [m] and planarity threshold (Table I,
/// Figs. 4-5): one level on every point with adaptive kNN kernels, distance-weighted planes,
/// planarity weights, normal homogenization and the pair residual of eq. 4, one start.
CalibrationConfig MakePaperConfig(double voxel_size_m,
                                  double min_planarity,
                                  CalibrationConfig base = {});

/// @brief Checks ranges and consistency; throws limo::Error(kInvalidConfig) listing every problem.
void Validate(const CalibrationConfig& config);

/// @brief Names used in YAML and on the command line.
const char* ToString(NeighborhoodMode v);
const char* ToString(Spectrum v);
const char* ToString(PairStrategy v);
const char* ToString(ResidualModel v);
const char* ToString(TimeOffsetMode v);
const char* ToString(RefineSolver v);
const char* ToString(PairSolver v);
const char* ToString(CovarianceModel v);
const char* ToString(CropFrame v);
/// @brief Parses the names above; throws limo::Error(kInvalidConfig) on an unknown name.
void FromString(const std::string& s, NeighborhoodMode* v);
void FromString(const std::string& s, Spectrum* v);
void FromString(const std::string& s, PairStrategy* v);
void FromString(const std::string& s, ResidualModel* v);
void FromString(const std::string& s, TimeOffsetMode* v);
void FromString(const std::string& s, RefineSolver* v);
void FromString(const std::string& s, PairSolver* v);
void FromString(const std::string& s, CovarianceModel* v);
void FromString(const std::string& s, CropFrame* v);

}  // namespace limo
