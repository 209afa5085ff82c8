// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/uncertainty.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>

#include "pipeline/residuals.hpp"

namespace limo {

namespace {

// Reported parameters as a function of a tangent step: (roll, pitch, x, y[, dt]) after the
// step and the gauge fix.
Eigen::VectorXd Reported(const SolveState& s0, const Eigen::VectorXd& d, double yaw, bool dt) {
  SolveState s = s0;
  s.q_motor_lidar = internal::ExpQuaternion(Eigen::Vector3d(d(0), d(1), 0.0)) * s.q_motor_lidar;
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
  u.names = {"roll_deg", "pitch_deg", "x_m", "y_m"};
  if (with_dt) u.names.push_back("time_offset_s");
  const int n = static_cast<int>(u.names.size());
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
  for (int i = 0; i < n; ++i) {
    double sd = std::sqrt(std::max(0.0, u.covariance(i, i)));
    if (i < 2) sd *= 180.0 / M_PI;
    if (!invertible) sd = std::numeric_limits<double>::infinity();
    u.stddev.push_back(sd);
    u.sensitivity.push_back(H(i, i) / residuals);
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
    u.verdict.push_back(level == 2 ? "unconstrained" : level == 1 ? "weak" : "ok");
  }
  return u;
}

Assessment Assess(const Uncertainty& u,
                  double rotation_deg,
                  bool time_offset_estimated,
                  const ObservabilityConfig& config) {
  Assessment a;
  const auto verdict = [&](const char* name) -> std::string {
    for (std::size_t i = 0; i < u.names.size() && i < u.verdict.size(); ++i)
      if (u.names[i] == name) return u.verdict[i];
    return "ok";
  };
  const auto sd = [&](const char* name) {
    for (std::size_t i = 0; i < u.names.size() && i < u.stddev.size(); ++i)
      if (u.names[i] == name) return u.stddev[i];
    return 0.0;
  };
  const auto sens = [&](const char* name) {
    for (std::size_t i = 0; i < u.names.size() && i < u.sensitivity.size(); ++i)
      if (u.names[i] == name) return u.sensitivity[i];
    return 1.0;
  };
  bool any_weak = false, any_unconstrained = u.verdict.empty();
  for (const std::string& v : u.verdict) {
    any_weak = any_weak || v == "weak";
    any_unconstrained = any_unconstrained || v == "unconstrained";
  }
  a.verdict = any_unconstrained ? "degenerate" : any_weak ? "weak" : "ok";
  char buf[400];
  if (u.verdict.empty()) {
    a.hints.push_back(
        "no uncertainty could be estimated (the information matrix is empty or singular): do "
        "not use this result");
  }
  // Translation: needs planes with a horizontal normal component (walls, boxes, pillars).
  const std::string vx = verdict("x_m"), vy = verdict("y_m");
  const double tsens = std::min(sens("x_m"), sens("y_m"));
  if (tsens < 10.0 * config.min_translation_sensitivity) {
    if (rotation_deg < config.min_rotation_deg) {
      std::snprintf(buf,
                    sizeof(buf),
                    "translation x and y barely constrained (sensitivity %.2g): over %.0f deg of "
                    "motor travel the offset sweeps too small an arc; record a full turn",
                    tsens,
                    rotation_deg);
    } else {
      std::snprintf(buf,
                    sizeof(buf),
                    "translation x and y barely constrained (sensitivity %.2g): the planes the "
                    "scan sees face up or down only (a floor or ceiling); add walls or other "
                    "vertical planes in view",
                    tsens);
    }
    a.hints.push_back(buf);
  } else {
    for (const char* name : {"x_m", "y_m"}) {
      const std::string v = verdict(name);
      if (v == "ok") continue;
      std::snprintf(buf,
                    sizeof(buf),
                    "translation %c %s (1-sigma %.2f mm): add vertical planes facing other "
                    "directions within 10-20 m, or record a full motor turn",
                    name[0],
                    v == "weak" ? "weakly constrained" : "not constrained",
                    sd(name) * 1e3);
      a.hints.push_back(buf);
    }
  }
  for (const char* name : {"roll_deg", "pitch_deg"}) {
    const std::string v = verdict(name);
    if (v == "ok") continue;
    std::snprintf(buf,
                  sizeof(buf),
                  "%s %s (1-sigma %.4f deg): the scan needs planes at several orientations "
                  "(floor, walls, ceiling) and distances",
                  name[0] == 'r' ? "roll" : "pitch",
                  v == "weak" ? "weakly constrained" : "not constrained",
                  sd(name));
    a.hints.push_back(buf);
  }
  if (time_offset_estimated && verdict("time_offset_s") != "ok") {
    std::snprintf(buf,
                  sizeof(buf),
                  "time offset %s (1-sigma %.2f ms): it is only observable when the motor speed "
                  "varies; hold it (--time-offset off) or vary the speed while recording",
                  verdict("time_offset_s") == "weak" ? "weakly constrained" : "not constrained",
                  sd("time_offset_s") * 1e3);
    a.hints.push_back(buf);
  }
  if (rotation_deg < config.min_rotation_deg) {
    std::snprintf(buf,
                  sizeof(buf),
                  "the motor turned %.0f deg over the points used: record at least one full turn "
                  "(a panorama) for the best constraint",
                  rotation_deg);
    a.hints.push_back(buf);
  }
  // The weakest combination of parameters, when the information is ill-conditioned.
  if (u.condition_number > 1e4 && u.information_eigenvalues.size() == u.names.size()) {
    std::snprintf(buf,
                  sizeof(buf),
                  "the information matrix is ill-conditioned (condition number %.2g): some "
                  "combination of the parameters is poorly determined",
                  u.condition_number);
    a.hints.push_back(buf);
  }
  return a;
}

}  // namespace limo
