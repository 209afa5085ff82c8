// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief What a calibration returns: the calibrated rig, its uncertainty and verdict, and what
/// every pass did. Plain data shared by the pipeline (which fills it), the result YAML (which
/// writes and reads it) and the report (which shows it).

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "limo/core/parameters.hpp"
#include "limo/core/types.hpp"

namespace limo {

/// @brief Wall time of one pipeline stage, summed over the outer passes.
struct StageTiming {
  std::string name;
  double seconds = 0.0;
};

/// @brief What one outer pass (re-assemble, re-extract, solve) did.
struct PassReport {
  int level = 0;                  ///< index into OuterLoopConfig::levels
  double voxel_size_m = 0.0;      ///< [m]
  std::size_t points = 0;         ///< |P|: points the neighbourhoods were drawn from
  int k = 0;                      ///< neighbourhood size of eq. 6 (kNN mode)
  std::size_t kernels = 0;        ///< voxel kernels
  std::size_t planes = 0;         ///< primitives passing the planarity filters
  std::size_t selected = 0;       ///< primitives kept by normal homogenization
  std::size_t occupied_bins = 0;  ///< non-empty normal bins
  std::size_t residuals = 0;      ///< correspondences (pairs, or points for point-to-plane)
  double cost_before = 0.0;       ///< Ceres cost at the start of the solve
  double cost_after = 0.0;        ///< Ceres cost at the end of the solve
  int solver_iterations = 0;
  Extrinsic estimate;          ///< after the pass
  double time_offset_s = 0.0;  ///< after the pass
  double seconds = 0.0;
  std::vector<double> iteration_costs;  ///< solver cost at the start and after each iteration
  /// The largest change of a parameter in this pass in its 1-sigma (of this pass's solve):
  /// max_i |step_i| / sigma_i; the level converged when it is <= its LevelConfig::sigma_tolerance
  double step_sigmas = 0.0;
  /// Its primitives were those of the pass before (the same points in every one): the solve,
  /// which would end where the last one did, was not run again; the level has converged
  bool unchanged = false;
};

/// @brief Counts of unit normals over (theta, phi) bins (paper Figs. 3 and 8): theta =
/// acos(|n_z|) in [0, 90] deg and phi = atan2(n_y, n_x) in [-180, 180) deg after turning n to
/// n_z >= 0, so that n and -n fall in one bin (as homogenization bins them).
struct NormalHistogram {
  double bin_deg = 10.0;
  int theta_bins = 0;       ///< 90 / bin_deg
  int phi_bins = 0;         ///< 360 / bin_deg
  std::vector<int> counts;  ///< theta-major: counts[t * phi_bins + p]
  std::size_t total = 0;
};
NormalHistogram HistogramOfNormals(const std::vector<Eigen::Vector3f>& normals, double bin_deg);

/// @brief What the report shows of the pipeline's inside.
struct Diagnostics {
  /// Normals of the first pass of the first level (the paper's method): every planar primitive
  /// before homogenization (Fig. 8 top) and the ones it kept (Fig. 8 bottom).
  std::vector<Eigen::Vector3f> normals_before;
  std::vector<Eigen::Vector3f> normals_after;
  std::size_t kernels = 0;  ///< kernels of that pass
};

/// @brief Uncertainty and observability of the estimated parameters.
struct Uncertainty {
  /// kRoll, kPitch, kX, kY[, kTimeOffset]: the estimated parameters, in the solver's order; every
  /// vector below is indexed like this one.
  std::vector<Parameter> parameters;
  /// 1-sigma in the units of ToString(parameter): deg (roll_deg, pitch_deg), m, s; by
  /// ObservabilityConfig::covariance (the cluster-robust sandwich by default, docs/trust.md)
  std::vector<double> stddev;
  /// The 1-sigma if every residual were independent (sigma^2 H^-1), for comparison: smaller
  /// than `stddev` by how much one primitive's residuals share their error
  std::vector<double> stddev_independent;
  std::string covariance_model;  ///< ToString(CovarianceModel) of `stddev`
  std::size_t clusters = 0;      ///< kClusterRobust: the clusters the sandwich summed over
  std::size_t bins = 0;  ///< kClusterRobust: the motor-angle bins it also clustered by (0: none)
  Eigen::MatrixXd covariance;                   ///< in radians, metres, seconds
  std::vector<double> information_eigenvalues;  ///< of the normalised information matrix
  double condition_number = 0.0;                ///< of the normalised information matrix
  std::vector<ParameterVerdict> verdict;        ///< per parameter
  /// Per parameter: the mean squared sensitivity of a residual to it, information / residuals
  /// (1/rad^2, 1/m^2, 1/s^2). A translation is geometrically unconstrained when this is near 0
  /// (every plane faces up or down), however small its 1-sigma looks. Of a joint calibration:
  /// the largest of the recordings' (RecordingReport::sensitivity).
  std::vector<double> sensitivity;

  /// @brief Position of `p` in `parameters`, or -1 when it was not estimated.
  int Find(Parameter p) const;
};

/// @brief What the several starts of the first level did (StartsConfig).
struct StartsReport {
  int total = 1;   ///< starts run (the initial guess included)
  int agreed = 1;  ///< starts whose end agrees with the chosen one (itself included)
  int chosen = 0;  ///< the start that went on to the next levels (0 = initial guess)
  /// Of `agreed`: starts that agreed only at the final level (StartsConfig::confirm_sigmas)
  int confirmed = 0;
  std::vector<Extrinsic> begin;  ///< per start: where it began
  std::vector<Extrinsic> end;    ///< per start: the first level's end
  std::vector<double> cost;      ///< per start: cost per residual at the end (NaN: failed)
};

/// @brief What one recording of a calibration contributed (one entry per recording; a joint
/// calibration of several recordings says here which recording constrains what).
struct RecordingReport {
  std::string name;              ///< as given (Recording::name), or "recording <i>"
  std::size_t input_points = 0;  ///< points in its scan
  std::size_t used_points = 0;   ///< left after preprocessing
  double rotation_deg = 0.0;     ///< motor travel over its used points [deg]
  std::string speed;             ///< its motor speed profile, in words
  std::size_t planes = 0;        ///< final pass: primitives passing the planarity filters
  std::size_t selected = 0;      ///< final pass: primitives entering the solve
  std::size_t residuals = 0;     ///< final pass
  /// [m] 1-sigma of its point-to-plane residuals (robust), final pass
  double noise_m = 0.0;
  /// Weight of its residuals in the joint solve: the pooled noise variance over its own (a
  /// noisier recording counts less); 1 for a single recording.
  double weight = 1.0;
  /// Its scene cannot constrain x and y (planes facing up or down only): the joint solve placed
  /// its points with the others' translation and let it constrain only the rest.
  bool translation_held = false;
  /// The estimated parameters (as Uncertainty::parameters); the lists below are indexed so.
  std::vector<Parameter> parameters;
  /// Per parameter: its share of the joint information
  /// H_r(i,i) / H(i,i) in [0, 1] (the shares of the recordings sum to 1).
  std::vector<double> information_share;
  /// Per parameter: H_r(i,i) / residuals_r, as Uncertainty::sensitivity (near 0: this recording
  /// does not constrain that parameter).
  std::vector<double> sensitivity;
  /// Per parameter: the 1-sigma this recording alone would give at the joint solution (its own
  /// information and residual variance), in the units of Uncertainty::stddev; infinite when its
  /// information alone is singular.
  std::vector<double> stddev_alone;
  /// Per parameter: the verdict of this recording alone (ObservabilityConfig's tests).
  std::vector<ParameterVerdict> verdict_alone;
};

/// @brief Result of Calibrate().
struct CalibrationResult {
  Rig rig;      ///< calibrated rig (yaw, z and the motor model kept)
  Rig initial;  ///< the rig the run started from
  /// The last pass of the last level moved no parameter by more than its
  /// LevelConfig::sigma_tolerance of its 1-sigma (PassReport::step_sigmas), or found the primitives
  /// of the pass before
  bool converged = false;
  bool time_offset_estimated = false;
  std::string time_offset_note;  ///< why dt was or was not estimated
  std::size_t input_points = 0;  ///< points in the scan
  std::size_t used_points = 0;   ///< points left after preprocessing
  std::size_t dropped_range = 0;
  std::size_t dropped_no_encoder = 0;  ///< outside the encoder span or in an encoder gap
  std::size_t dropped_speed = 0;
  /// inside one of PreprocessConfig::crop_boxes
  std::size_t dropped_crop = 0;
  std::size_t kernels = 0;    ///< final pass
  std::size_t planes = 0;     ///< final pass
  std::size_t selected = 0;   ///< final pass
  std::size_t residuals = 0;  ///< final pass
  double initial_cost = 0.0;  ///< final level's first solve, start (same residual model)
  double final_cost = 0.0;    ///< final level's last solve, end
  int outer_iterations = 0;
  int solver_iterations = 0;       ///< summed over passes
  std::vector<PassReport> passes;  ///< the chosen start's passes, every level
  StartsReport starts;
  std::vector<StageTiming> timings;
  Uncertainty uncertainty;
  /// kDegenerate when some parameter is unconstrained by the scene (the result must not be used
  /// as it is); see `hints` for what to change.
  Verdict verdict = Verdict::kUnknown;
  std::vector<std::string> hints;
  std::vector<std::string> warnings;
  double runtime_s = 0.0;  ///< wall time of Calibrate()
  Diagnostics diagnostics;
  /// One per recording, in the order given (one for a single-scan calibration). The counts
  /// above (input_points, used_points, kernels, ...) are the sums over the recordings.
  std::vector<RecordingReport> recordings;
};

/// @brief Receives one line per stage and pass. Called from the calling thread only.
using LogCallback = std::function<void(const std::string& line)>;

}  // namespace limo
