// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stage 8 (paper eqs. 9-12): the weighted, robust Levenberg-Marquardt solve (Ceres, or
/// the dedicated solvers SolveReduced and SolvePairs minimising the same costs).

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cstdint>
#include <string>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/pipeline/correspondences.hpp"
#include "limo/pipeline/neighbors.hpp"
#include "limo/pipeline/plane_fit.hpp"
#include "limo/pipeline/preprocess.hpp"

namespace limo {

/// @brief The estimate the solver refines.
struct SolveState {
  Eigen::Quaterniond q_motor_lidar = Eigen::Quaterniond::Identity();
  Eigen::Vector3d t_motor_lidar = Eigen::Vector3d::Zero();
  double time_offset_s = 0.0;
};

/// @brief Applies the yaw gauge transformation that brings the ZYX yaw of q back to `yaw_rad`:
/// q <- Rz(d) q, t <- Rz(d) t. The full problem is invariant under it (the whole base-frame cloud
/// turns about z), so only the reported values change: yaw keeps its initial value.
void FixYawGauge(double yaw_rad, SolveState* state);

/// @brief What the solver is given: the primitives and their correspondences of one pass.
struct SolveProblem {
  const PreparedScan* scan = nullptr;
  const std::vector<Plane>* planes = nullptr;
  const Neighborhoods* neighborhoods = nullptr;
  /// kPointToPlane: the primitives entering (indices into planes).
  const std::vector<std::uint32_t>* selected = nullptr;
  /// kPointPair: the correspondences.
  const std::vector<PointPair>* pairs = nullptr;
  bool planarity_weights = true;  ///< eq. 9: w_i = alpha_i (false: w_i = 1)
  /// A joint solve: every residual of this part weighted by it (1 / the part's noise variance,
  /// normalised; 1 for a single part).
  double weight = 1.0;
  /// A joint solve: this part's scene cannot constrain x and y (planes facing up or down only):
  /// its points are placed with the state's x and y at the start of the solve, which it does not
  /// move, so that its spurious translation information cannot pull the other parts' answer.
  bool hold_translation = false;
};

/// @brief Outcome of one solve.
struct SolveReport {
  double cost_before = 0.0;  ///< Ceres cost (1/2 sum of weighted robust terms) at the start
  double cost_after = 0.0;
  int iterations = 0;
  std::size_t residuals = 0;
  bool usable = false;
  std::string message;                  ///< Ceres' termination message
  std::vector<double> iteration_costs;  ///< cost at the start and after each iteration
  /// Robust Gauss-Newton information J^T J in the tangent space (phi_x, phi_y, t_x, t_y[, dt])
  /// at the solution, and the residual variance estimate.
  Eigen::MatrixXd information;
  double sigma2 = 0.0;
  /// Per part of a joint solve (one per SolveProblem, in order): its share of `information`
  /// (the parts' information matrices sum to it: every primitive belongs to one part), its
  /// residual variance estimate and its residual count, both of its weighted residuals.
  std::vector<Eigen::MatrixXd> part_information;
  std::vector<double> part_sigma2;
  std::vector<std::size_t> part_residuals;
  std::vector<double> part_weight;  ///< SolveProblem::weight of each part
  /// Per primitive of the solve (one column each, part after part): its score, the gradient of
  /// its robust cost J_p^T r_p over the calibration tangent with its own normal profiled out
  /// (g_c - H_cn H_nn^-1 g_n; for pairs, whose normals are fixed, g_c), at the solution. The
  /// cluster-robust covariance sums them (EstimateUncertainty): residuals of one primitive share
  /// its error, so they are not independent.
  Eigen::MatrixXd scores;
  std::vector<Eigen::Vector3d> score_centroids;  ///< [m] base-frame centroid of each primitive
  std::vector<std::uint32_t> score_parts;        ///< the part of each primitive
  /// Per primitive: its share of `information` (normal eliminated), column-major k x k in a
  /// column of k * k rows: the leverage of its cluster in the jackknife covariance
  Eigen::MatrixXd score_information;
  /// The scores split by motor-angle bin (SolverConfig::score_bin_deg; empty at 0 and from the
  /// Ceres path): one column per (primitive, bin) with points, the bin floor(theta / width) and
  /// the primitive (a column of `scores`); a primitive's bins sum to its score. Errors of the
  /// motor angle or of the mount at one time (encoder, vibration) are shared by every primitive
  /// seen then: the covariance clusters by bin too.
  Eigen::MatrixXd bin_scores;
  std::vector<std::int64_t> bin_index;
  std::vector<std::uint32_t> bin_primitive;
};

/// @brief Minimises sum_i w_i rho(r_i^2) over roll/pitch (motor frame), x, y and optionally the
/// time offset, starting from and writing back *state. yaw and z are not in the tangent space.
/// kPointToPlane with SolverConfig::refine_solver == kReduced is handed to SolveReduced, kPointPair
/// with SolverConfig::pair_solver == kAnalytic to SolvePairs.
/// @param time_offset_bounds [lo, hi] box for the time offset when estimated.
SolveReport Solve(const SolveProblem& problem,
                  ResidualModel residual,
                  const SolverConfig& config,
                  bool estimate_time_offset,
                  double time_offset_lo,
                  double time_offset_hi,
                  SolveState* state);

/// @brief The joint solve of several parts (one per recording of a joint calibration): one
/// state for all, each part with its own points, primitives and correspondences; the cost is
/// the sum of the parts' costs. With one part it is Solve(parts[0], ...).
SolveReport Solve(const std::vector<SolveProblem>& parts,
                  ResidualModel residual,
                  const SolverConfig& config,
                  bool estimate_time_offset,
                  double time_offset_lo,
                  double time_offset_hi,
                  SolveState* state);

/// @brief The point-to-plane solve (ResidualModel::kPointToPlane) without Ceres: minimises exactly
/// the cost of the Ceres path, 1/2 sum_p sum_j w_p rho(e_j^2) with e_j = n_p . (b_j - c_p), b_j the
/// base-frame point, c_p the primitive's centroid (moving with the estimate) and n_p its unit
/// normal, estimated jointly, over roll/pitch, x, y [, dt in [lo, hi]] and the normals.
///
/// Levenberg-Marquardt on the same robust Gauss-Newton model as Ceres' DENSE_SCHUR, but the rows
/// of each primitive are reduced to its 2x2 normal block, its 2xk coupling and its kxk
/// calibration block as they are computed (in parallel, summed in a fixed order: the result is
/// bit-identical for any thread count), and each normal is eliminated by its Schur complement,
/// leaving a k x k system (k = 4, or 5 with the time offset). Reads problem.scan, planes,
/// neighborhoods, selected and planarity_weights; SolverConfig's huber_m, max_iterations,
/// function_tolerance and threads. The report has Solve's meaning (costs in Ceres' convention,
/// information = the Schur-reduced Gauss-Newton information of the calibration parameters);
/// usable is false, with a message, when no primitive has points or the start is not finite.
SolveReport SolveReduced(const SolveProblem& problem,
                         const SolverConfig& config,
                         bool estimate_time_offset,
                         double time_offset_lo,
                         double time_offset_hi,
                         SolveState* state);

/// @brief SolveReduced over several parts (see the joint Solve): the primitives of every part
/// in one system, summed in part then primitive order.
SolveReport SolveReduced(const std::vector<SolveProblem>& parts,
                         const SolverConfig& config,
                         bool estimate_time_offset,
                         double time_offset_lo,
                         double time_offset_hi,
                         SolveState* state);

/// @brief The point-pair solve (ResidualModel::kPointPair, paper eq. 4) of one or several parts
/// (see the joint Solve) without Ceres: minimises exactly the cost of the Ceres path,
/// 1/2 sum_k w_p rho(r_k^2) with r_k = n_p . (b_m - b_n) over every pair k = (m, n) of primitive
/// p, its normal n_p fixed, w_p = (planarity_weights ? planarity : 1) * weight,
/// rho = Huber(SolverConfig::huber_m), over roll/pitch, x, y [, dt in [lo, hi]].
///
/// Levenberg-Marquardt (the constants and damping of SolveReduced) on the robust Gauss-Newton
/// model Ceres builds for these residuals (rows scaled by sqrt(rho')): the k x k system (k = 4,
/// or 5 with the time offset) is summed per primitive in parallel and added in a fixed order, so
/// the result is bit-identical for any thread count. A time offset step leaving the box is held at
/// the bound and the other four parameters re-solved. A part with hold_translation sees the
/// state's translation at the start, constant. Reads every part's scan, planes, pairs,
/// planarity_weights, weight and hold_translation; SolverConfig's huber_m, max_iterations,
/// function_tolerance and threads.
/// The report has the Ceres pair path's meaning and content: costs in Ceres' convention,
/// information = J^T J of the corrected rows, sigma2, per part information and variance, and per
/// primitive (one per plane with pairs, in the order planes first appear in a part's pairs, part
/// after part) its score, information, centroid and part; no bin_scores. usable is false, with a
/// message, when there are no pairs or the start's cost is not finite.
SolveReport SolvePairs(const std::vector<SolveProblem>& parts,
                       const SolverConfig& config,
                       bool estimate_time_offset,
                       double time_offset_lo,
                       double time_offset_hi,
                       SolveState* state);

}  // namespace limo
