// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "pipeline/residuals.hpp"

#include <cmath>

namespace limo::detail {

Eigen::Quaterniond ExpQuaternion(const Eigen::Vector3d& w) {
  const double angle = w.norm();
  if (angle < 1e-12)
    return Eigen::Quaterniond(1.0, 0.5 * w.x(), 0.5 * w.y(), 0.5 * w.z()).normalized();
  return Eigen::Quaterniond(Eigen::AngleAxisd(angle, w / angle));
}

Eigen::Matrix<double, 4, 3> LeftPerturbationJacobian(const Eigen::Quaterniond& q) {
  // Exp(phi) * q ~ [phi/2, 1] * q: vector part v + w phi/2 + (phi/2) x v, scalar w - phi.v/2.
  Eigen::Matrix<double, 4, 3> P;
  P.topRows<3>() = 0.5 * (q.w() * Eigen::Matrix3d::Identity() - Skew(q.vec()));
  P.row(3) = -0.5 * q.vec().transpose();
  return P;
}

bool MotorRollPitchManifold::Plus(const double* x, const double* delta, double* out) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  Eigen::Map<Eigen::Quaterniond> r(out);
  r = (ExpQuaternion(Eigen::Vector3d(delta[0], delta[1], 0.0)) * q).normalized();
  return true;
}

bool MotorRollPitchManifold::PlusJacobian(const double* x, double* jacobian) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  Eigen::Map<Eigen::Matrix<double, 4, 2, Eigen::RowMajor>> J(jacobian);
  J = LeftPerturbationJacobian(q).leftCols<2>();
  return true;
}

bool MotorRollPitchManifold::Minus(const double* y, const double* x, double* out) const {
  const Eigen::Map<const Eigen::Quaterniond> qy(y), qx(x);
  Eigen::Quaterniond d = qy * qx.conjugate();
  if (d.w() < 0.0) d.coeffs() = -d.coeffs();
  const Eigen::AngleAxisd aa(d);
  const Eigen::Vector3d w = aa.angle() * aa.axis();
  out[0] = w.x();
  out[1] = w.y();
  return true;
}

bool MotorRollPitchManifold::MinusJacobian(const double* x, double* jacobian) const {
  const Eigen::Map<const Eigen::Quaterniond> q(x);
  Eigen::Map<Eigen::Matrix<double, 2, 4, Eigen::RowMajor>> J(jacobian);
  J = 4.0 * LeftPerturbationJacobian(q).leftCols<2>().transpose();
  return true;
}

Eigen::Vector3d TransformPoint(const PointObservation& o,
                               const Eigen::Matrix3d& R,
                               const Eigen::Vector3d& t,
                               double ddt,
                               PointJacobian* J) {
  const Eigen::Vector3d Rp = R * o.p_lidar;
  const Eigen::Vector3d p_motor = Rp + t;
  double c = o.cos_theta, s = o.sin_theta;
  const double shift = o.omega_excess * ddt;  // time offset moved the angle: rotate by shift
  if (shift != 0.0) {
    // A small shift (the usual case: a time offset step of milliseconds) by its Taylor series,
    // exact in double below 1e-3 rad (the first term left out is below 1e-24).
    const double s2 = shift * shift;
    const bool small = std::abs(shift) < 1e-3;
    const double cd =
        small ? 1.0 - s2 * (0.5 - s2 * (1.0 / 24.0 - s2 * (1.0 / 720.0))) : std::cos(shift);
    const double sd =
        small ? shift * (1.0 - s2 * (1.0 / 6.0 - s2 * (1.0 / 120.0))) : std::sin(shift);
    const double c0 = c;
    c = c0 * cd - s * sd;
    s = s * cd + c0 * sd;
  }
  Eigen::Matrix3d Rz;
  Rz << c, -s, 0, s, c, 0, 0, 0, 1;
  const Eigen::Vector3d p_base = Rz * p_motor;
  if (J) {
    J->block<3, 3>(0, 0) = -Rz * Skew(Rp);  // eq. 12 (with R_motor_lidar, left perturbation)
    J->block<3, 3>(0, 3) = Rz;              // eq. 11
    J->col(6) = o.omega_excess * Eigen::Vector3d(-p_base.y(), p_base.x(), 0.0);
  }
  return p_base;
}

Eigen::Matrix<double, 1, 4> LiftRotationRow(const Eigen::Matrix<double, 1, 3>& tangent,
                                            const Eigen::Quaterniond& q) {
  return 4.0 * tangent * LeftPerturbationJacobian(q).transpose();
}

namespace {

struct Params {
  Eigen::Quaterniond q;
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  double dt;
};

Params Unpack(double const* const* parameters) {
  Params p;
  p.q = Eigen::Map<const Eigen::Quaterniond>(parameters[0]);
  p.R = p.q.normalized().toRotationMatrix();
  p.t = Eigen::Map<const Eigen::Vector3d>(parameters[1]);
  p.dt = parameters[2][0];
  return p;
}

// Writes one residual row's Jacobian (tangent row of 7) into Ceres' ambient blocks.
void WriteRow(const Eigen::Matrix<double, 1, 7>& row,
              const Eigen::Quaterniond& q,
              double** jacobians,
              int r) {
  if (jacobians[0]) {
    Eigen::Map<Eigen::Matrix<double, 1, 4>>(jacobians[0] + 4 * r) =
        LiftRotationRow(row.head<3>(), q);
  }
  if (jacobians[1])
    Eigen::Map<Eigen::Matrix<double, 1, 3>>(jacobians[1] + 3 * r) = row.segment<3>(3);
  if (jacobians[2]) jacobians[2][r] = row(6);
}

}  // namespace

bool PointPairResidual::Evaluate(double const* const* parameters,
                                 double* residuals,
                                 double** jacobians) const {
  const Params p = Unpack(parameters);
  const double ddt = p.dt - dt_ref_;
  PointJacobian Jm, Jn;
  const bool want = jacobians != nullptr;
  const Eigen::Vector3d bm = TransformPoint(m_, p.R, p.t, ddt, want ? &Jm : nullptr);
  const Eigen::Vector3d bn = TransformPoint(n_, p.R, p.t, ddt, want ? &Jn : nullptr);
  residuals[0] = normal_.dot(bm - bn);  // eq. 4
  if (want) WriteRow(normal_.transpose() * (Jm - Jn), p.q, jacobians, 0);
  return true;
}

PointToPlaneResidual::PointToPlaneResidual(std::vector<PointObservation> points,
                                           double weight,
                                           double huber_m,
                                           double dt_ref)
    : points_(std::move(points)), weight_(weight), huber_m_(huber_m), dt_ref_(dt_ref) {
  set_num_residuals(static_cast<int>(points_.size()));
  *mutable_parameter_block_sizes() = {4, 3, 1, 3};
}

bool PointToPlaneResidual::Evaluate(double const* const* parameters,
                                    double* residuals,
                                    double** jacobians) const {
  const Params p = Unpack(parameters);
  const Eigen::Map<const Eigen::Vector3d> normal(parameters[3]);
  const double ddt = p.dt - dt_ref_;
  const std::size_t n = points_.size();
  const bool want = jacobians != nullptr;
  std::vector<Eigen::Vector3d> b(n);
  std::vector<Eigen::Matrix<double, 1, 7>> J(want ? n : 0);
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  Eigen::Matrix<double, 1, 7> J_mean = Eigen::Matrix<double, 1, 7>::Zero();
  PointJacobian Jp;
  for (std::size_t j = 0; j < n; ++j) {
    b[j] = TransformPoint(points_[j], p.R, p.t, ddt, want ? &Jp : nullptr);
    centroid += b[j];
    if (want) {
      J[j] = normal.transpose() * Jp;
      J_mean += J[j];
    }
  }
  centroid /= static_cast<double>(n);
  J_mean /= static_cast<double>(n);
  const double sw = std::sqrt(weight_);
  for (std::size_t j = 0; j < n; ++j) {
    const Eigen::Vector3d d = b[j] - centroid;
    const double e = normal.dot(d);  // n^T (p_j - c), c the moving centroid
    // sqrt-loss form of Huber: residual^2 = weight * rho(e^2), gradient exact.
    double scale = 1.0;
    double value = e;
    const double a = std::abs(e);
    if (a > huber_m_) {
      const double rho = 2.0 * huber_m_ * a - huber_m_ * huber_m_;
      value = std::copysign(std::sqrt(rho), e);
      scale = huber_m_ / std::sqrt(rho);
    }
    residuals[j] = sw * value;
    if (!want) continue;
    WriteRow(sw * scale * (J[j] - J_mean), p.q, jacobians, static_cast<int>(j));
    if (jacobians[3])
      Eigen::Map<Eigen::Matrix<double, 1, 3>>(jacobians[3] + 3 * j) = sw * scale * d.transpose();
  }
  return true;
}

}  // namespace limo::detail
