// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/solve.hpp"

#include <ceres/ceres.h>

#include <memory>
#include <thread>

#include "residuals.hpp"

namespace limo {

namespace {

using internal::PointObservation;

PointObservation Observe(const PreparedScan& scan, std::uint32_t i) {
  return {scan.p_lidar[i], scan.theta[i], scan.omega[i] - scan.mean_omega};
}

int Threads(const SolverConfig& c) {
  if (c.threads > 0) return c.threads;
  return std::max(1u, std::thread::hardware_concurrency());
}

// The paper's residual blocks: one per pair, Huber scaled by the primitive's planarity (eq. 9).
std::size_t AddPairResiduals(const SolveProblem& sp,
                             const SolverConfig& config,
                             double* q,
                             double* t,
                             double* dt,
                             std::vector<std::unique_ptr<ceres::LossFunction>>* losses,
                             ceres::Problem* problem) {
  const auto& planes = *sp.planes;
  std::vector<ceres::LossFunction*> loss_of_plane(planes.size(), nullptr);
  for (const PointPair& pair : *sp.pairs) {
    ceres::LossFunction*& loss = loss_of_plane[pair.plane];
    if (!loss) {
      // The Problem does not own the losses (DO_NOT_TAKE_OWNERSHIP): `losses` does.
      losses->push_back(std::make_unique<ceres::ScaledLoss>(
          new ceres::HuberLoss(config.huber_m),
          sp.planarity_weights ? planes[pair.plane].planarity : 1.0,
          ceres::TAKE_OWNERSHIP));
      loss = losses->back().get();
    }
    auto* cost = new internal::PointPairResidual(planes[pair.plane].normal,
                                                 Observe(*sp.scan, pair.m),
                                                 Observe(*sp.scan, pair.n),
                                                 sp.scan->time_offset_s);
    problem->AddResidualBlock(cost, loss, q, t, dt);  // the Problem owns `cost`
  }
  return sp.pairs->size();
}

// Point-to-plane blocks: one per primitive, every point of its neighbourhood.
std::size_t AddPlaneResiduals(const SolveProblem& sp,
                              const SolverConfig& config,
                              double* q,
                              double* t,
                              double* dt,
                              ceres::Problem* problem) {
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
    auto* cost = new internal::PointToPlaneResidual(plane.normal,
                                                    std::move(obs),
                                                    sp.planarity_weights ? plane.planarity : 1.0,
                                                    config.huber_m,
                                                    sp.scan->time_offset_s);
    problem->AddResidualBlock(cost, nullptr, q, t, dt);  // the Problem owns `cost`
  }
  return count;
}

void Information(ceres::Problem* problem, std::vector<double*> blocks, SolveReport* report) {
  ceres::Problem::EvaluateOptions eo;
  eo.parameter_blocks = blocks;
  eo.apply_loss_function = true;
  double cost = 0.0;
  std::vector<double> residuals;
  ceres::CRSMatrix J;
  if (!problem->Evaluate(eo, &cost, &residuals, nullptr, &J)) return;
  // J is in the tangent spaces (manifolds applied); constant blocks have zero columns.
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(J.num_cols, J.num_cols);
  for (int r = 0; r < J.num_rows; ++r) {
    for (int a = J.rows[r]; a < J.rows[r + 1]; ++a)
      for (int b = J.rows[r]; b < J.rows[r + 1]; ++b)
        H(J.cols[a], J.cols[b]) += J.values[a] * J.values[b];
  }
  report->information = H;
  const double dof = static_cast<double>(residuals.size()) - static_cast<double>(J.num_cols);
  report->sigma2 = dof > 0 ? 2.0 * cost / dof : 0.0;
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
                  const SolverConfig& config,
                  bool estimate_time_offset,
                  double time_offset_lo,
                  double time_offset_hi,
                  SolveState* state) {
  SolveReport report;
  double q[4], t[3], dt[1];
  Eigen::Map<Eigen::Quaterniond> q_map(q);
  q_map = state->q_motor_lidar.normalized();
  Eigen::Map<Eigen::Vector3d> t_map(t);
  t_map = state->t_motor_lidar;
  dt[0] = state->time_offset_s;

  std::vector<std::unique_ptr<ceres::LossFunction>> losses;  // outlive the Problem
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  if (config.residual == ResidualModel::kPointPair) {
    report.residuals = AddPairResiduals(sp, config, q, t, dt, &losses, &problem);
  } else {
    report.residuals = AddPlaneResiduals(sp, config, q, t, dt, &problem);
  }
  if (report.residuals == 0) {
    report.message = "no residuals";
    return report;
  }
  // Gauges: yaw is outside the rotation manifold's tangent space, z is held by a subset manifold.
  problem.SetManifold(q, new internal::MotorRollPitchManifold);  // the Problem owns manifolds
  problem.SetManifold(t, new ceres::SubsetManifold(3, {2}));
  if (estimate_time_offset) {
    problem.SetParameterLowerBound(dt, 0, time_offset_lo);
    problem.SetParameterUpperBound(dt, 0, time_offset_hi);
  } else {
    problem.SetParameterBlockConstant(dt);
  }

  ceres::Solver::Options options;
  options.minimizer_type = ceres::TRUST_REGION;
  options.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  options.linear_solver_type = ceres::DENSE_NORMAL_CHOLESKY;  // <= 5 parameters, many rows
  options.max_num_iterations = config.max_iterations;
  options.function_tolerance = config.function_tolerance;
  options.num_threads = Threads(config);
  options.logging_type = ceres::SILENT;
  options.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);

  report.cost_before = summary.initial_cost;
  report.cost_after = summary.final_cost;
  report.iterations = static_cast<int>(summary.iterations.size()) - 1;
  report.usable = summary.IsSolutionUsable();
  report.message = summary.message;
  if (!report.usable) return report;
  state->q_motor_lidar = Eigen::Map<const Eigen::Quaterniond>(q).normalized();
  state->t_motor_lidar = Eigen::Map<const Eigen::Vector3d>(t);
  state->time_offset_s = dt[0];
  std::vector<double*> blocks = {q, t};
  if (estimate_time_offset) blocks.push_back(dt);
  Information(&problem, blocks, &report);
  return report;
}

}  // namespace limo
