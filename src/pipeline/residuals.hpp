// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// Private Ceres pieces of the solve stage: the motor-frame roll/pitch manifold and the two
// residuals with analytic Jacobians (paper eqs. 10-12, corrected; tested against autodiff in
// tests/test_residuals.cpp).
//
// Parameter blocks (shared by every residual):
//   q   [4]  R_motor_lidar as an Eigen quaternion (x, y, z, w), manifold MotorRollPitchManifold
//   t   [3]  t_motor_lidar, manifold SubsetManifold holding z (gauge)
//   dt  [1]  encoder-to-LiDAR time offset [s] (constant unless estimated)
//
// Time offset: the motor angle of point i is theta_i + (omega_i - omega_mean) * (dt - dt_ref),
// where theta_i, omega_i were looked up at dt_ref. The mean-speed part of a time shift rotates the
// whole cloud about z, which is the yaw gauge, so it is left out of the residual.

#include <ceres/ceres.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

#include "limo/pipeline/preprocess.hpp"

namespace limo::detail {

/// Skew-symmetric matrix [v]x.
inline Eigen::Matrix3d Skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d S;
  S << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return S;
}

/// Quaternion of the rotation vector w (exact exponential).
Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& w);

/// d(Exp(phi) * q)/d(phi) at phi = 0, for all three axes, as a 4x3 matrix over (x, y, z, w).
/// Its columns are orthogonal with norm 1/2, so 4 * P^T is its pseudo-inverse.
Eigen::Matrix<double, 4, 3> LeftPerturbationJacobian(const Eigen::Quaterniond& q);

/// R <- Exp([d_roll, d_pitch, 0]) * R: roll and pitch increments about the motor frame's x and y
/// axes (a left perturbation). The motor z direction, a gauge of the problem, is not in the
/// tangent space.
class MotorRollPitchManifold final : public ceres::Manifold {
 public:
  int AmbientSize() const override { return 4; }
  int TangentSize() const override { return 2; }
  bool Plus(const double* x, const double* delta, double* x_plus_delta) const override;
  bool PlusJacobian(const double* x, double* jacobian) const override;
  bool Minus(const double* y, const double* x, double* y_minus_x) const override;
  bool MinusJacobian(const double* x, double* jacobian) const override;
};

/// One observation of a point: its LiDAR-frame coordinates and its motor angle.
struct PointObservation {
  Eigen::Vector3d p_lidar;
  double theta = 0.0;         ///< [rad] at dt_ref
  double omega_excess = 0.0;  ///< [rad/s] omega - mean omega
  double cos_theta = 1.0;     ///< cos(theta), cached
  double sin_theta = 0.0;     ///< sin(theta), cached
};

/// Observation of prepared point i (omega relative to the scan's mean speed).
inline PointObservation Observe(const PreparedScan& scan, std::uint32_t i) {
  return {scan.p_lidar[i],
          scan.theta[i],
          scan.omega[i] - scan.mean_omega,
          scan.cos_theta[i],
          scan.sin_theta[i]};
}

/// Observation with its trigonometry cached.
inline PointObservation MakeObservation(const Eigen::Vector3d& p_lidar,
                                        double theta,
                                        double omega_excess) {
  return {p_lidar, theta, omega_excess, std::cos(theta), std::sin(theta)};
}

/// Tangent-space Jacobian of p_B for one point: rows x, y, z; columns (phi_x, phi_y, phi_z,
/// t_x, t_y, t_z, dt).
using PointJacobian = Eigen::Matrix<double, 3, 7>;

/// p_B(t) = Rz(theta') (R p_L + t) with theta' = theta + omega_excess * ddt (eq. 1), and its
/// Jacobian: d/dphi = -Rz [R p_L]x (left perturbation), d/dt = Rz, d/ddt = omega_excess e_z x p_B.
Eigen::Vector3d TransformPoint(const PointObservation& o,
                               const Eigen::Matrix3d& R,
                               const Eigen::Vector3d& t,
                               double ddt,
                               PointJacobian* J);

/// Converts a tangent-space row (phi_x, phi_y, phi_z) into the quaternion's ambient row via the
/// pseudo-inverse of LeftPerturbationJacobian, so that ambient * PlusJacobian equals it.
Eigen::Matrix<double, 1, 4> LiftRotationRow(const Eigen::Matrix<double, 1, 3>& tangent,
                                            const Eigen::Quaterniond& q);

/// Paper eq. 4: r = n^T [p_B(t_m) - p_B(t_n)], with a fixed normal n from the local fit.
class PointPairResidual final : public ceres::SizedCostFunction<1, 4, 3, 1> {
 public:
  PointPairResidual(const Eigen::Vector3d& normal,
                    const PointObservation& m,
                    const PointObservation& n,
                    double dt_ref)
      : normal_(normal), m_(m), n_(n), dt_ref_(dt_ref) {}
  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

 private:
  const Eigen::Vector3d normal_;
  const PointObservation m_, n_;
  const double dt_ref_;
};

/// Point-to-plane against the primitive's own plane: r_j = n^T [p_B(t_j) - c], c the mean of the
/// primitive's points, which moves with the estimate, and n the primitive's unit normal, a fourth
/// parameter block (sphere manifold) estimated jointly. sum_j r_j^2 is then the plane thickness
/// (the smallest eigenvalue of the primitive's scatter at the optimum) and equals the sum of the
/// point-pair residuals over all pairs of the primitive divided by its point count.
/// Each residual is robustified inside (sqrt-loss form) so the per-point Huber cost
/// weight * rho(r_j^2) is exact and a whole primitive is one residual block.
/// Parameter blocks: q [4], t [3], dt [1], n [3].
class PointToPlaneResidual final : public ceres::CostFunction {
 public:
  PointToPlaneResidual(std::vector<PointObservation> points,
                       double weight,
                       double huber_m,
                       double dt_ref);
  bool Evaluate(double const* const* parameters,
                double* residuals,
                double** jacobians) const override;

 private:
  const std::vector<PointObservation> points_;
  const double weight_;
  const double huber_m_;
  const double dt_ref_;
};

}  // namespace limo::detail
