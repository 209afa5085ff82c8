// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/solve.hpp"

#include <ceres/ceres.h>
#include <ceres/sphere_manifold.h>

#include <array>
#include <memory>

#include "pipeline/residuals.hpp"

namespace limo {

namespace {

using detail::Observe;
using detail::PointObservation;

// The primitive of every residual row, in the order the rows are added (one primitive's rows
// share its error: EstimateUncertainty's clusters), with each primitive's centroid and part.
struct Clusters {
  std::vector<std::uint32_t> row;
  std::vector<Eigen::Vector3d> centroid;
  std::vector<std::uint32_t> part;
  std::uint32_t current_part = 0;
  std::uint32_t Add(const Eigen::Vector3d& c) {
    centroid.push_back(c);
    part.push_back(current_part);
    return static_cast<std::uint32_t>(centroid.size() - 1);
  }
};

// The paper's residual blocks: one per pair, Huber scaled by the primitive's planarity (eq. 9).
std::size_t AddPairResiduals(const SolveProblem& sp,
                             const SolverConfig& config,
                             double* q,
                             double* t,
                             double* dt,
                             std::vector<std::unique_ptr<ceres::LossFunction>>* losses,
                             ceres::Problem* problem,
                             Clusters* clusters) {
  const auto& planes = *sp.planes;
  std::vector<ceres::LossFunction*> loss_of_plane(planes.size(), nullptr);
  std::vector<std::uint32_t> cluster_of_plane(planes.size(), 0);
  for (const PointPair& pair : *sp.pairs) {
    ceres::LossFunction*& loss = loss_of_plane[pair.plane];
    if (!loss) {
      cluster_of_plane[pair.plane] = clusters->Add(planes[pair.plane].centroid);
      // The Problem does not own the losses (DO_NOT_TAKE_OWNERSHIP): `losses` does.
      losses->push_back(std::make_unique<ceres::ScaledLoss>(
          new ceres::HuberLoss(config.huber_m),
          (sp.planarity_weights ? planes[pair.plane].planarity : 1.0) * sp.weight,
          ceres::TAKE_OWNERSHIP));
      loss = losses->back().get();
    }
    auto* cost = new detail::PointPairResidual(planes[pair.plane].normal,
                                               Observe(*sp.scan, pair.m),
                                               Observe(*sp.scan, pair.n),
                                               sp.scan->time_offset_s);
    problem->AddResidualBlock(cost, loss, q, t, dt);  // the Problem owns `cost`
    clusters->row.push_back(cluster_of_plane[pair.plane]);
  }
  return sp.pairs->size();
}

// Point-to-plane blocks: one per primitive, every point of its neighbourhood, with the
// primitive's normal as its own parameter block (stored in `normals`, which outlives the solve).
std::size_t AddPlaneResiduals(const SolveProblem& sp,
                              const SolverConfig& config,
                              double* q,
                              double* t,
                              double* dt,
                              std::vector<Eigen::Vector3d>* normals,
                              ceres::Problem* problem,
                              Clusters* clusters) {
  std::size_t count = 0;
  const Neighborhoods& nb = *sp.neighborhoods;
  for (const std::uint32_t p : *sp.selected) {
    const Plane& plane = (*sp.planes)[p];
    std::vector<PointObservation> obs;
    obs.reserve(nb.count(plane.neighborhood));
    for (std::uint32_t k = nb.offsets[plane.neighborhood]; k < nb.offsets[plane.neighborhood + 1];
         ++k)
      obs.push_back(Observe(*sp.scan, nb.index[k]));
    count += obs.size();
    clusters->row.insert(clusters->row.end(), obs.size(), clusters->Add(plane.centroid));
    normals->push_back(plane.normal);
    double* n = normals->back().data();
    auto* cost =
        new detail::PointToPlaneResidual(std::move(obs),
                                         (sp.planarity_weights ? plane.planarity : 1.0) * sp.weight,
                                         config.huber_m,
                                         sp.scan->time_offset_s);
    problem->AddResidualBlock(cost, nullptr, {q, t, dt, n});  // the Problem owns `cost`
    problem->SetManifold(n, new ceres::SphereManifold<3>);    // and the manifold
  }
  return count;
}

// Robust Gauss-Newton information J^T J of the calibration parameters (the first
// `num_calib` tangent columns), with every other block (the primitives' normals, 2 columns each,
// one per residual block) eliminated by its Schur complement; and the same per part, where
// part p owns the next part_rows[p] rows (residual blocks are evaluated in the order added).
void Information(ceres::Problem* problem,
                 const std::vector<double*>& blocks,
                 int num_calib,
                 const std::vector<std::size_t>& part_rows,
                 const std::vector<std::size_t>& part_normals,
                 const Clusters& clusters,
                 SolveReport* report) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix J;
  if (!problem->Evaluate(eo, &cost, &residuals, nullptr, &J)) return;
  const int nc = num_calib;
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(nc, nc);
  std::vector<Eigen::MatrixXd> H_part(part_rows.size(), Eigen::MatrixXd::Zero(nc, nc));
  std::vector<std::size_t> part_end;  // cumulative row ends
  for (const std::size_t n : part_rows)
    part_end.push_back((part_end.empty() ? 0 : part_end.back()) + n);
  // Rows of one primitive are contiguous; accumulate its blocks, then eliminate its normal.
  Eigen::MatrixXd A_B = Eigen::MatrixXd::Zero(nc, 2);
  Eigen::Matrix2d B_B = Eigen::Matrix2d::Zero();
  Eigen::Vector2d g_B = Eigen::Vector2d::Zero();  // the normal's gradient
  // Per primitive: its score, the sum of a r over its rows less A_B B_B^-1 g_B (its normal
  // profiled out), and its information, sum a a^T less A_B B_B^-1 A_B^T.
  const bool scored = clusters.row.size() == static_cast<std::size_t>(J.num_rows);
  const auto count = static_cast<Eigen::Index>(scored ? clusters.centroid.size() : 0);
  Eigen::MatrixXd scores = Eigen::MatrixXd::Zero(nc, count);
  Eigen::MatrixXd infos = Eigen::MatrixXd::Zero(nc * nc, count);
  const auto add_info = [&](std::size_t cluster, const Eigen::MatrixXd& h) {
    infos.col(static_cast<Eigen::Index>(cluster)) +=
        Eigen::Map<const Eigen::VectorXd>(h.data(), nc * nc);
  };
  int current = -1;
  std::size_t part = 0, current_part = 0, current_row = 0;
  const auto flush = [&]() {
    if (current >= 0 && B_B.determinant() > 1e-300) {
      const Eigen::MatrixXd schur = A_B * B_B.inverse() * A_B.transpose();
      H -= schur;
      if (!H_part.empty()) H_part[current_part] -= schur;
      if (scored) {
        const std::size_t cluster = clusters.row[current_row];
        scores.col(static_cast<Eigen::Index>(cluster)) -= A_B * (B_B.inverse() * g_B);
        add_info(cluster, -schur);
      }
    }
    A_B.setZero();
    B_B.setZero();
    g_B.setZero();
  };
  for (int r = 0; r < J.num_rows; ++r) {
    while (part + 1 < part_end.size() && static_cast<std::size_t>(r) >= part_end[part]) ++part;
    Eigen::VectorXd a = Eigen::VectorXd::Zero(nc);
    Eigen::Vector2d b = Eigen::Vector2d::Zero();
    int block = -1;
    for (int k = J.rows[r]; k < J.rows[r + 1]; ++k) {
      if (J.cols[k] < nc) {
        a(J.cols[k]) = J.values[k];
      } else {
        block = (J.cols[k] - nc) / 2;
        b((J.cols[k] - nc) % 2) = J.values[k];
      }
    }
    if (block != current) {
      flush();
      current = block;
      current_part = part;
      current_row = static_cast<std::size_t>(r);
    }
    const double res = residuals[static_cast<std::size_t>(r)];
    H += a * a.transpose();
    if (!H_part.empty()) H_part[part] += a * a.transpose();
    if (scored) {
      const std::size_t cluster = clusters.row[static_cast<std::size_t>(r)];
      scores.col(static_cast<Eigen::Index>(cluster)) += a * res;
      add_info(cluster, a * a.transpose());
    }
    if (block >= 0) {
      A_B += a * b.transpose();
      B_B += b * b.transpose();
      g_B += b * res;
    }
  }
  flush();
  report->information = H;
  if (scored) {
    report->scores = std::move(scores);
    report->score_information = std::move(infos);
    report->score_centroids = clusters.centroid;
    report->score_parts = clusters.part;
  }
  const double dof = static_cast<double>(residuals.size()) - static_cast<double>(J.num_cols);
  report->sigma2 = dof > 0 ? 2.0 * cost / dof : 0.0;
  // Per part: its rows' cost over its rows less its parameters (its normals and the calibration).
  std::size_t begin = 0;
  for (std::size_t p = 0; p < part_rows.size(); ++p) {
    double sum_sq = 0.0;
    for (std::size_t i = begin; i < part_end[p] && i < residuals.size(); ++i)
      sum_sq += residuals[i] * residuals[i];
    const double cols = static_cast<double>(nc) + 2.0 * static_cast<double>(part_normals[p]);
    const double part_dof = static_cast<double>(part_rows[p]) - cols;
    report->part_sigma2.push_back(part_dof > 0 ? sum_sq / part_dof : 0.0);
    begin = part_end[p];
  }
  report->part_information = std::move(H_part);
}

}  // namespace

void FixYawGauge(double yaw_rad, SolveState* state) {
  const Eigen::Matrix3d R = state->q_motor_lidar.normalized().toRotationMatrix();
  const double yaw = Extrinsic::FromRotation(R, Eigen::Vector3d::Zero()).yaw_rad;
  const Eigen::Matrix3d G = RotZ(yaw_rad - yaw);
  state->q_motor_lidar = Eigen::Quaterniond(G * R).normalized();
  state->t_motor_lidar = G * state->t_motor_lidar;
}

SolveReport Solve(const SolveProblem& sp,
                  ResidualModel residual,
                  const SolverConfig& config,
                  bool estimate_time_offset,
                  double time_offset_lo,
                  double time_offset_hi,
                  SolveState* state) {
  return Solve(std::vector<SolveProblem>{sp},
               residual,
               config,
               estimate_time_offset,
               time_offset_lo,
               time_offset_hi,
               state);
}

SolveReport Solve(const std::vector<SolveProblem>& parts,
                  ResidualModel residual,
                  const SolverConfig& config,
                  bool estimate_time_offset,
                  double time_offset_lo,
                  double time_offset_hi,
                  SolveState* state) {
  if (residual == ResidualModel::kPointToPlane && config.refine_solver == RefineSolver::kReduced)
    return SolveReduced(parts, config, estimate_time_offset, time_offset_lo, time_offset_hi, state);
  if (residual == ResidualModel::kPointPair && config.pair_solver == PairSolver::kAnalytic)
    return SolvePairs(parts, config, estimate_time_offset, time_offset_lo, time_offset_hi, state);
  SolveReport report;
  double q[4], t[3], dt[1];
  Eigen::Map<Eigen::Quaterniond> q_map(q);
  q_map = state->q_motor_lidar.normalized();
  Eigen::Map<Eigen::Vector3d> t_map(t);
  t_map = state->t_motor_lidar;
  dt[0] = state->time_offset_s;

  std::vector<std::unique_ptr<ceres::LossFunction>> losses;  // outlive the Problem
  std::vector<Eigen::Vector3d> normals;                      // primitives' normal blocks
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  // Every part's blocks, in order (Information() attributes rows to parts by that order).
  if (residual == ResidualModel::kPointToPlane) {
    std::size_t blocks = 0;
    for (const SolveProblem& sp : parts) blocks += sp.selected->size();
    normals.reserve(blocks);  // no reallocation: the Problem keeps raw pointers
  }
  std::vector<std::size_t> part_rows, part_normals;
  // A part that holds the translation sees a constant copy of it (HoldsTranslation).
  std::vector<std::array<double, 3>> held_t;
  held_t.reserve(parts.size());  // no reallocation: the Problem keeps raw pointers
  Clusters clusters;
  for (const SolveProblem& sp : parts) {
    clusters.current_part = static_cast<std::uint32_t>(part_rows.size());
    double* part_t = t;
    if (sp.hold_translation) {
      held_t.push_back({t[0], t[1], t[2]});
      part_t = held_t.back().data();
    }
    const std::size_t before = normals.size();
    part_rows.push_back(
        residual == ResidualModel::kPointPair
            ? AddPairResiduals(sp, config, q, part_t, dt, &losses, &problem, &clusters)
            : AddPlaneResiduals(sp, config, q, part_t, dt, &normals, &problem, &clusters));
    part_normals.push_back(normals.size() - before);
    if (sp.hold_translation && problem.HasParameterBlock(part_t))
      problem.SetParameterBlockConstant(part_t);
  }
  for (const std::size_t n : part_rows) report.residuals += n;
  report.part_residuals = part_rows;
  for (const SolveProblem& sp : parts) report.part_weight.push_back(sp.weight);
  if (report.residuals == 0) {
    report.message = "no residuals";
    return report;
  }
  // Gauges: yaw is outside the rotation manifold's tangent space, z is held by a subset manifold.
  problem.SetManifold(q, new detail::MotorRollPitchManifold);  // the Problem owns manifolds
  if (problem.HasParameterBlock(t)) problem.SetManifold(t, new ceres::SubsetManifold(3, {2}));
  if (estimate_time_offset) {
    problem.SetParameterLowerBound(dt, 0, time_offset_lo);
    problem.SetParameterUpperBound(dt, 0, time_offset_hi);
  } else {
    problem.SetParameterBlockConstant(dt);
  }

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  if (normals.empty()) {
    options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // <= 5 parameters, many rows
  } else {
    // Normals first: each is eliminated by its own 2x2 Schur block, leaving the <= 5x5
    // calibration system (the structure the paper's DENSE_SCHUR setting is meant for).
    options.linear_solver_type = ceres::DENSE_SCHUR;
    auto* ordering = new ceres::ParameterBlockOrdering;
    for (auto& n : normals) ordering->AddElementToGroup(n.data(), 0);
    ordering->AddElementToGroup(q, 1);
    ordering->AddElementToGroup(t, 1);
    ordering->AddElementToGroup(dt, 1);
    options.linear_solver_ordering.reset(ordering);
  }
  options.max_num_iterations = config.max_iterations;
  options.function_tolerance = config.function_tolerance;
  // One Ceres thread: with several, Ceres sums per-thread partial costs and gradients whose
  // split depends on scheduling, so results differ in the last bits from run to run. The Ceres
  // solves here are the small coarse levels; the large refinement runs in SolveReduced, which is
  // parallel and deterministic.
  options.num_threads = 1;
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  report.cost_before = summary.initial_cost;
  report.cost_after = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size()) - 1;
  report.usable = summary.IsSolutionUsable();
  report.message = summary.message;
  for (const ceres::IterationSummary& it : summary.iterations)
    report.iteration_costs.push_back(it.cost);
  if (!report.usable) return report;
  state->q_motor_lidar = Eigen::Map<const Eigen::Quaterniond>(q).normalized();
  state->t_motor_lidar = Eigen::Map<const Eigen::Vector3d>(t);
  state->time_offset_s = dt[0];
  std::vector<double*> blocks = {q, t};
  if (estimate_time_offset) blocks.push_back(dt);
  const int num_calib = estimate_time_offset ? 5 : 4;
  for (auto& n : normals) blocks.push_back(n.data());
  Information(&problem, blocks, num_calib, part_rows, part_normals, clusters, &report);
  return report;
}

}  // namespace limo
