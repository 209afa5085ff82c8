// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

// The synthetic rig of the solver tests (test_solve_reduced.cpp, test_solve_pairs.cpp): planar
// patches seen at random motor angles through a known rig, with noise and outliers, as the solve
// stage receives them, and the checks both tests make.

#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <functional>
#include <random>
#include <vector>

#include "limo/core/types.hpp"
#include "limo/pipeline/solve.hpp"

namespace limo::solve_fixtures {

constexpr double kDeg = M_PI / 180.0;

// Points on planar patches around the rig with their primitives (every point of a patch) and
// star pairs within every patch (point 0 against each other; in a shuffled order, so the pairs
// of one plane are not contiguous).
struct Synthetic {
  PreparedScan scan;
  std::vector<Plane> planes;
  Neighborhoods members;
  std::vector<std::uint32_t> selected;
  std::vector<PointPair> pairs;
  SolveState truth, start;
  SolveProblem Problem() const { return {&scan, &planes, &members, &selected, &pairs, true}; }
};

struct SyntheticOptions {
  int planes = 8;
  int points_per_plane = 50;
  bool varying_speed = false;  // omega varies per point: the time offset becomes observable
  unsigned seed = 7;
  double normal_error = 0.01;  // the starting normals' error (as a local fit at the start)
  double normal_scale = 1.0;   // their length (the pair residual uses them as given)
};

// The time offset observable: the motor speed varies per point; 10 planes.
inline SyntheticOptions TimeOffsetOptions() {
  SyntheticOptions o;
  o.varying_speed = true;
  o.planes = 10;
  return o;
}

inline Eigen::Matrix3d RotZ2(double a) {
  return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix();
}

inline Eigen::Vector3d RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized();
}

inline void AddPlane(const Eigen::Vector3d& n,
                     const SyntheticOptions& o,
                     std::mt19937* rng,
                     Synthetic* s) {
  std::uniform_real_distribution<double> u(-1.0, 1.0), angle(0.0, 2.0 * M_PI);
  std::normal_distribution<double> noise(0.0, 0.002);
  const Eigen::Vector3d centre = n * (3.0 + 1.5 * (u(*rng) + 1.0));
  const Eigen::Vector3d e1 = n.unitOrthogonal(), e2 = n.cross(e1);
  const Eigen::Matrix3d R = s->truth.q_motor_lidar.toRotationMatrix();
  const auto first = static_cast<std::uint32_t>(s->scan.size());
  const auto plane_index = static_cast<std::uint32_t>(s->planes.size());
  for (int j = 0; j < o.points_per_plane; ++j) {
    Eigen::Vector3d p_base = centre + 1.5 * u(*rng) * e1 + 1.5 * u(*rng) * e2;
    if (j % 29 == 3) p_base += 0.05 * n;  // an outlier well outside the Huber core
    const double theta_true = angle(*rng);
    const double omega = o.varying_speed ? 2.5 + 1.5 * u(*rng) : 2.5;
    const Eigen::Vector3d p_motor = RotZ2(theta_true).transpose() * p_base;
    const Eigen::Vector3d p_lidar = R.transpose() * (p_motor - s->truth.t_motor_lidar);
    s->scan.p_lidar.push_back(p_lidar + Eigen::Vector3d(noise(*rng), noise(*rng), noise(*rng)));
    s->scan.omega.push_back(omega);
    s->scan.theta.push_back(theta_true);  // corrected for the time offset below
    s->members.index.push_back(static_cast<std::uint32_t>(s->members.index.size()));
    s->members.sq_dist.push_back(0.0f);
    if (j > 0) s->pairs.push_back({first, first + static_cast<std::uint32_t>(j), plane_index});
  }
  s->members.offsets.push_back(static_cast<std::uint32_t>(s->members.index.size()));
  Plane plane;
  plane.normal = o.normal_scale * (n + o.normal_error * RandomUnit(rng)).normalized();
  plane.centroid = centre;
  plane.planarity = 0.6 + 0.15 * (u(*rng) + 1.0);
  plane.valid = true;
  plane.neighborhood = plane_index;
  s->selected.push_back(plane_index);
  s->planes.push_back(plane);
}

inline Synthetic MakeSynthetic(const SyntheticOptions& o) {
  Synthetic s;
  std::mt19937 rng(o.seed);
  s.truth.q_motor_lidar = Eigen::AngleAxisd(5.0 * kDeg, Eigen::Vector3d::UnitZ()) *
                          Eigen::AngleAxisd(-60.0 * kDeg, Eigen::Vector3d::UnitY()) *
                          Eigen::AngleAxisd(1.0 * kDeg, Eigen::Vector3d::UnitX());
  s.truth.t_motor_lidar = Eigen::Vector3d(0.02, -0.03, 0.05);
  s.truth.time_offset_s = o.varying_speed ? 0.004 : 0.001;
  s.scan.time_offset_s = 0.001;  // dt_ref: the offset the angles were looked up with
  for (int k = 0; k < o.planes; ++k) AddPlane(RandomUnit(&rng), o, &rng, &s);
  std::shuffle(s.pairs.begin(), s.pairs.end(), rng);
  double sum = 0.0;
  for (double w : s.scan.omega) sum += w;
  s.scan.mean_omega = sum / static_cast<double>(s.scan.omega.size());
  // theta was looked up at dt_ref: the true angle is theta + (omega - mean) (dt - dt_ref).
  const double ddt = s.truth.time_offset_s - s.scan.time_offset_s;
  for (std::size_t i = 0; i < s.scan.size(); ++i) {
    s.scan.theta[i] -= (s.scan.omega[i] - s.scan.mean_omega) * ddt;
    s.scan.cos_theta.push_back(std::cos(s.scan.theta[i]));
    s.scan.sin_theta.push_back(std::sin(s.scan.theta[i]));
    s.scan.time.push_back(0.0);
    s.scan.source.push_back(static_cast<std::uint32_t>(i));
  }
  s.start.q_motor_lidar =
      Eigen::AngleAxisd(0.4 * kDeg, Eigen::Vector3d(1, -1, 0).normalized()) * s.truth.q_motor_lidar;
  s.start.t_motor_lidar = s.truth.t_motor_lidar + Eigen::Vector3d(0.01, -0.008, 0.0);
  s.start.time_offset_s = s.scan.time_offset_s;
  return s;
}

// A box [dt_ref - 1 ms, dt_ref + 1 ms] for the time offset that the truth (dt - dt_ref = 3 ms
// with varying_speed) lies outside.
struct Box {
  double lo = 0.0, hi = 0.0;
};
inline Box BoxWithoutTheTruth(const Synthetic& s) {
  return {s.scan.time_offset_s - 0.001, s.scan.time_offset_s + 0.001};
}

inline double Yaw(const SolveState& s) {
  return Extrinsic::FromRotation(s.q_motor_lidar.toRotationMatrix(), Eigen::Vector3d::Zero())
      .yaw_rad;
}

struct Outcome {
  SolveReport report;
  SolveState state;  // as the solver left it
  SolveState fixed;  // yaw brought back to the start's (as Calibrate does after every pass)
};

// Solve() of `residual` from `start`, with the yaw gauge fixed afterwards.
inline Outcome SolveOutcome(const std::vector<SolveProblem>& parts,
                            ResidualModel residual,
                            const SolverConfig& config,
                            const SolveState& start,
                            bool dt,
                            double lo,
                            double hi) {
  Outcome o;
  o.state = start;
  o.report = Solve(parts, residual, config, dt, lo, hi, &o.state);
  o.fixed = o.state;
  FixYawGauge(Yaw(start), &o.fixed);
  return o;
}

// Angle between two rotations [rad].
inline double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.normalized() * b.normalized().conjugate()).angle();
}

// Left perturbations about motor x/y are not closed under composition: each solver's path leaves
// its own tiny yaw (the gauge), which turns the tangent (phi_xy, t_xy) about z. `info` of one
// state, expressed in the tangent of the gauge-equivalent state `a` [rad] further in yaw: T^T I T.
inline Eigen::MatrixXd TurnInformation(const Eigen::MatrixXd& info, double a) {
  const Eigen::Matrix2d Rz = Eigen::Rotation2Dd(a).toRotationMatrix();
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(info.rows(), info.cols());
  T.block<2, 2>(0, 0) = Rz.transpose();
  T.block<2, 2>(2, 2) = Rz.transpose();
  return T.transpose() * info * T;
}

// A dedicated solve r against Solve(kCeres) c from the same start: the same cost function
// (equal at the start, within `cost_tolerance` relative at the end), the same minimum (1e-7 rad,
// m and s: Ceres stops on its parameter tolerance ~1e-8 short of it) and information (1e-6, in
// the tangent of c's yaw) and sigma2 (`sigma2_tolerance`), at their own solutions.
inline void ExpectSameSolution(
    const Outcome& c, const Outcome& r, bool dt, double cost_tolerance, double sigma2_tolerance) {
  ASSERT_TRUE(c.report.usable) << c.report.message;
  ASSERT_TRUE(r.report.usable) << r.report.message;
  EXPECT_EQ(c.report.residuals, r.report.residuals);
  EXPECT_NEAR(c.report.cost_before, r.report.cost_before, 1e-12 * c.report.cost_before);
  EXPECT_NEAR(c.report.cost_after, r.report.cost_after, cost_tolerance * c.report.cost_after);
  EXPECT_LT(AngleBetween(c.fixed.q_motor_lidar, r.fixed.q_motor_lidar), 1e-7);
  EXPECT_LT((c.fixed.t_motor_lidar - r.fixed.t_motor_lidar).norm(), 1e-7);
  EXPECT_EQ(r.fixed.t_motor_lidar.z(), c.fixed.t_motor_lidar.z());
  EXPECT_NEAR(c.state.time_offset_s, r.state.time_offset_s, 1e-7);
  const int k = dt ? 5 : 4;
  ASSERT_EQ(c.report.information.rows(), k);
  ASSERT_EQ(r.report.information.rows(), k);
  const Eigen::MatrixXd turned = TurnInformation(r.report.information, Yaw(c.state) - Yaw(r.state));
  EXPECT_LT((c.report.information - turned).norm(), 1e-6 * c.report.information.norm())
      << "ceres\n"
      << c.report.information << "\nsolver\n"
      << turned;
  EXPECT_NEAR(c.report.sigma2, r.report.sigma2, sigma2_tolerance * c.report.sigma2);
}

// The solution near the truth: within `rotation` [rad] and `translation` [m]; the time offset
// near the truth when estimated, else untouched.
inline void ExpectNearTruth(
    const Synthetic& s, const Outcome& o, bool dt, double rotation, double translation) {
  SolveState truth = s.truth;
  FixYawGauge(Yaw(s.start), &truth);
  EXPECT_LT(AngleBetween(o.fixed.q_motor_lidar, truth.q_motor_lidar), rotation);
  EXPECT_LT((o.fixed.t_motor_lidar - truth.t_motor_lidar).norm(), translation);
  if (dt) {
    EXPECT_NEAR(o.state.time_offset_s, s.truth.time_offset_s, 5e-4);
  } else {
    EXPECT_EQ(o.state.time_offset_s, s.start.time_offset_s);
  }
}

// Many planes (many parallel blocks), the time offset observable.
inline SyntheticOptions ManyPlanesOptions(int planes, int points_per_plane) {
  SyntheticOptions o;
  o.planes = planes;
  o.points_per_plane = points_per_plane;
  o.varying_speed = true;
  return o;
}

// solve(config, &state) from `start` with config.threads and TBB limited to 1 and then 2
// threads: the reports and states are bit-identical.
inline void ExpectSameForAnyThreadCount(
    const SolveState& start,
    SolverConfig config,
    const std::function<SolveReport(const SolverConfig&, SolveState*)>& solve) {
  std::vector<SolveReport> reports;
  std::vector<SolveState> states;
  for (int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    SolveState state = start;
    config.threads = threads;
    reports.push_back(solve(config, &state));
    states.push_back(state);
  }
  ASSERT_TRUE(reports[0].usable) << reports[0].message;
  EXPECT_EQ(reports[0].cost_before, reports[1].cost_before);
  EXPECT_EQ(reports[0].cost_after, reports[1].cost_after);
  EXPECT_EQ(reports[0].iterations, reports[1].iterations);
  EXPECT_EQ(reports[0].iteration_costs, reports[1].iteration_costs);
  EXPECT_EQ(reports[0].information, reports[1].information);
  EXPECT_EQ(reports[0].sigma2, reports[1].sigma2);
  EXPECT_EQ(reports[0].scores, reports[1].scores);
  EXPECT_EQ(reports[0].score_information, reports[1].score_information);
  EXPECT_EQ(states[0].q_motor_lidar.coeffs(), states[1].q_motor_lidar.coeffs());
  EXPECT_EQ(states[0].t_motor_lidar, states[1].t_motor_lidar);
  EXPECT_EQ(states[0].time_offset_s, states[1].time_offset_s);
}

// A solve with nothing to solve: not usable, with a message, and the state untouched.
inline void ExpectNothingSolved(const SolveReport& report,
                                const SolveState& state,
                                const SolveState& start) {
  EXPECT_FALSE(report.usable);
  EXPECT_EQ(report.residuals, 0u);
  EXPECT_FALSE(report.message.empty());
  EXPECT_EQ(state.q_motor_lidar.coeffs(), start.q_motor_lidar.coeffs());
  EXPECT_EQ(state.t_motor_lidar, start.t_motor_lidar);
}

}  // namespace limo::solve_fixtures
