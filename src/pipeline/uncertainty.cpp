// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/uncertainty.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "limo/core/units.hpp"
#include "pipeline/residuals.hpp"

namespace limo {

namespace {

// Reported parameters as a function of a tangent step: (roll, pitch, x, y[, dt]) after the
// step and the gauge fix.
Eigen::VectorXd Reported(const SolveState& s0, const Eigen::VectorXd& d, double yaw, bool dt) {
  SolveState s = s0;
  s.q_motor_lidar = detail::ExpQuaternion(Eigen::Vector3d(d(0), d(1), 0.0)) * s.q_motor_lidar;
  s.t_motor_lidar.x() += d(2);
  s.t_motor_lidar.y() += d(3);
  FixYawGauge(yaw, &s);
  const Extrinsic e = Extrinsic::FromRotation(s.q_motor_lidar.toRotationMatrix(), s.t_motor_lidar);
  Eigen::VectorXd out(dt ? 5 : 4);
  out << e.roll_rad, e.pitch_rad, e.translation.x(), e.translation.y();
  if (dt) out(4) = s.time_offset_s + d(4);
  return out;
}

}  // namespace

Uncertainty EstimateUncertainty(const SolveReport& report,
                                const SolveState& state,
                                double yaw_rad,
                                bool with_dt,
                                const ObservabilityConfig& config) {
  Uncertainty u;
  u.parameters.assign(kExtrinsicParameters.begin(), kExtrinsicParameters.end());
  if (with_dt) u.parameters.push_back(Parameter::kTimeOffset);
  const int n = static_cast<int>(u.parameters.size());
  const Eigen::MatrixXd& H = report.information;
  if (H.rows() != n || report.sigma2 <= 0.0) return u;
  // Scale-free information: which combinations are weak regardless of units.
  const Eigen::VectorXd d = H.diagonal().cwiseMax(1e-300).cwiseSqrt().cwiseInverse();
  const Eigen::MatrixXd Hn = d.asDiagonal() * H * d.asDiagonal();
  const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(Hn);
  const Eigen::VectorXd ev = eig.eigenvalues();
  u.information_eigenvalues.assign(ev.data(), ev.data() + n);
  u.condition_number = ev(0) > 0.0 ? ev(n - 1) / ev(0) : std::numeric_limits<double>::infinity();
  // Tangent covariance, mapped by a central-difference Jacobian of the reported parameters.
  const Eigen::FullPivLU<Eigen::MatrixXd> lu(H);
  const bool invertible = lu.isInvertible() && ev(0) > 1e-12;
  Eigen::MatrixXd cov_t = invertible ? Eigen::MatrixXd(report.sigma2 * lu.inverse())
                                     : Eigen::MatrixXd::Constant(n, n, 0.0);
  Eigen::MatrixXd G(n, n);
  for (int j = 0; j < n; ++j) {
    Eigen::VectorXd step = Eigen::VectorXd::Zero(n);
    step(j) = 1e-6;
    G.col(j) =
        (Reported(state, step, yaw_rad, with_dt) - Reported(state, -step, yaw_rad, with_dt)) / 2e-6;
  }
  u.covariance = G * cov_t * G.transpose();
  const double weak[5] = {config.weak_rotation_deg,
                          config.weak_rotation_deg,
                          config.weak_translation_m,
                          config.weak_translation_m,
                          config.weak_time_offset_s};
  const double residuals = std::max<double>(1.0, static_cast<double>(report.residuals));
  // The geometric sensitivity of a joint solve is its best recording's: a parameter one
  // recording sees well is constrained, however many residuals of another do not see it (a mean
  // over all residuals would let a large floor-only recording dilute a good one).
  const auto sensitivity = [&](int i) {
    if (report.part_information.size() < 2) return H(i, i) / residuals;
    double best = 0.0;
    for (std::size_t r = 0; r < report.part_information.size(); ++r) {
      const Eigen::MatrixXd& Hr = report.part_information[r];
      if (Hr.rows() != n || r >= report.part_residuals.size()) continue;
      const double w = r < report.part_weight.size() ? report.part_weight[r] : 1.0;
      best = std::max(
          best,
          Hr(i, i) / w / std::max<double>(1.0, static_cast<double>(report.part_residuals[r])));
    }
    return best;
  };
  for (int i = 0; i < n; ++i) {
    double sd = std::sqrt(std::max(0.0, u.covariance(i, i)));
    if (i < 2) sd *= kRadToDeg;
    if (!invertible) sd = std::numeric_limits<double>::infinity();
    u.stddev.push_back(sd);
    u.sensitivity.push_back(sensitivity(i));
    // Two views: the 1-sigma against the thresholds, and the geometry (a parameter the residuals
    // barely see is unconstrained even if noise makes its 1-sigma look small).
    int level = sd > config.unconstrained_factor * weak[i] ? 2 : sd > weak[i] ? 1 : 0;
    const double min_sens = i < 2   ? config.min_rotation_sensitivity
                            : i < 4 ? config.min_translation_sensitivity
                                    : 0.0;
    if (u.sensitivity.back() < min_sens) {
      level = 2;
    } else if (u.sensitivity.back() < 10.0 * min_sens) {
      level = std::max(level, 1);
    }
    u.verdict.push_back(level == 2   ? ParameterVerdict::kUnconstrained
                        : level == 1 ? ParameterVerdict::kWeak
                                     : ParameterVerdict::kOk);
  }
  return u;
}

}  // namespace limo
