// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
// The analytic point-pair solver (SolvePairs) against the Ceres path on a synthetic rig: same
// cost, same minimum (time offset free, held, at its bound; a part holding the translation), the
// same information, variances and scores, rows against numeric differentiation of the residual,
// and bit-identical results for any thread count.
#include <ceres/ceres.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "limo/core/types.hpp"
#include "limo/pipeline/solve.hpp"
#include "pipeline/residuals.hpp"

namespace limo {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Points on planar patches around the rig, each seen at random motor angles through a known rig,
// with noise and a few outliers, and star pairs within every patch (in a shuffled order, so the
// planes' pairs are not contiguous), as the solver receives them.
struct Synthetic {
  PreparedScan scan;
  std::vector<Plane> planes;
  Neighborhoods members;  // unused by the pair solve
  std::vector<std::uint32_t> selected;
  std::vector<PointPair> pairs;
  SolveState truth, start;
  SolveProblem Problem() const { return {&scan, &planes, &members, &selected, &pairs, true}; }
};

struct SyntheticOptions {
  int planes = 8;
  int points_per_plane = 40;
  bool varying_speed = false;  // omega varies per point: the time offset becomes observable
  unsigned seed = 7;
};

Eigen::Matrix3d RotZ2(double a) { return Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).matrix(); }

Eigen::Vector3d RandomUnit(std::mt19937* rng) {
  std::normal_distribution<double> g(0.0, 1.0);
  return Eigen::Vector3d(g(*rng), g(*rng), g(*rng)).normalized();
}

void AddPlane(const Eigen::Vector3d& n,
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
    if (j > 0) s->pairs.push_back({first, first + static_cast<std::uint32_t>(j), plane_index});
  }
  Plane plane;
  // The normal is a little off, as a local fit at the perturbed start would be, and not quite
  // unit: the pair residual uses it as given.
  plane.normal = 1.001 * (n + 0.001 * RandomUnit(rng)).normalized();
  plane.centroid = centre;
  plane.planarity = 0.6 + 0.15 * (u(*rng) + 1.0);
  plane.valid = true;
  plane.neighborhood = plane_index;
  s->selected.push_back(plane_index);
  s->planes.push_back(plane);
}

Synthetic MakeSynthetic(const SyntheticOptions& o) {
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

SolverConfig TightConfig(PairSolver solver) {
  SolverConfig c;
  c.huber_m = 0.005;  // about 1.8 sigma of a pair residual: outliers and some noise outside
  c.max_iterations = 100;
  c.function_tolerance = 1e-15;
  c.threads = 2;
  c.pair_solver = solver;
  return c;
}

double Yaw(const SolveState& s) {
  return Extrinsic::FromRotation(s.q_motor_lidar.toRotationMatrix(), Eigen::Vector3d::Zero())
      .yaw_rad;
}

struct Outcome {
  SolveReport report;
  SolveState state;  // as the solver left it
  SolveState fixed;  // yaw brought back to the start's (as Calibrate does after every pass)
};

Outcome SolveFrom(const std::vector<SolveProblem>& parts,
                  const SolveState& start,
                  PairSolver solver,
                  bool dt,
                  double lo = -1.0,
                  double hi = 1.0,
                  int max_iterations = 100) {
  Outcome o;
  o.state = start;
  SolverConfig config = TightConfig(solver);
  config.max_iterations = max_iterations;  // 0: the report at the start
  o.report = Solve(parts, ResidualModel::kPointPair, config, dt, lo, hi, &o.state);
  o.fixed = o.state;
  FixYawGauge(Yaw(start), &o.fixed);
  return o;
}

Outcome SolveFrom(
    const Synthetic& s, PairSolver solver, bool dt, double lo = -1.0, double hi = 1.0) {
  return SolveFrom({s.Problem()}, s.start, solver, dt, lo, hi);
}

double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.normalized() * b.normalized().conjugate()).angle();
}

// Left perturbations about motor x/y are not closed under composition: each solver's path leaves
// its own tiny yaw (the gauge), which turns the tangent (phi_xy, t_xy) about z: the information
// of one state in the tangent of the gauge-equivalent state `a` [rad] further in yaw, T^T I T.
Eigen::MatrixXd TurnInformation(const Eigen::MatrixXd& info, double a) {
  const Eigen::Matrix2d Rz = Eigen::Rotation2Dd(a).toRotationMatrix();
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(info.rows(), info.cols());
  T.block<2, 2>(0, 0) = Rz.transpose();
  T.block<2, 2>(2, 2) = Rz.transpose();
  return T.transpose() * info * T;
}

void ExpectMatrixNear(const Eigen::MatrixXd& expected,
                      const Eigen::MatrixXd& actual,
                      double relative,
                      const char* what) {
  ASSERT_EQ(expected.rows(), actual.rows()) << what;
  ASSERT_EQ(expected.cols(), actual.cols()) << what;
  EXPECT_LE((expected - actual).norm(), relative * expected.norm()) << what << "\nexpected\n"
                                                                    << expected << "\nactual\n"
                                                                    << actual;
}

// Everything of the report that depends on the state only, against the Ceres path's.
void ExpectSameReport(const SolveReport& c, const SolveReport& r, double relative) {
  ASSERT_GT(c.scores.cols(), 0);
  EXPECT_NEAR(c.cost_before, r.cost_before, relative * c.cost_before);
  ExpectMatrixNear(c.information, r.information, relative, "information");
  EXPECT_NEAR(c.sigma2, r.sigma2, relative * c.sigma2);
  ASSERT_EQ(c.part_information.size(), r.part_information.size());
  for (std::size_t k = 0; k < c.part_information.size(); ++k) {
    ExpectMatrixNear(c.part_information[k], r.part_information[k], relative, "part information");
    EXPECT_NEAR(c.part_sigma2[k], r.part_sigma2[k], relative * c.part_sigma2[k]);
  }
  EXPECT_EQ(c.part_residuals, r.part_residuals);
  EXPECT_EQ(c.part_weight, r.part_weight);
  ExpectMatrixNear(c.scores, r.scores, relative, "scores");
  ExpectMatrixNear(c.score_information, r.score_information, relative, "score information");
  EXPECT_EQ(c.score_parts, r.score_parts);
  ASSERT_EQ(c.score_centroids.size(), r.score_centroids.size());
  for (std::size_t p = 0; p < c.score_centroids.size(); ++p)
    EXPECT_EQ(c.score_centroids[p], r.score_centroids[p]);
  EXPECT_EQ(r.bin_scores.size(), 0);
}

// Both solvers' reports at `state` (no iterations: a part holding the translation holds it at
// the state's) agree to rounding.
void ExpectSameReportAt(const std::vector<SolveProblem>& parts,
                        const SolveState& state,
                        bool dt,
                        double lo,
                        double hi) {
  const Outcome c = SolveFrom(parts, state, PairSolver::kCeres, dt, lo, hi, 0);
  const Outcome r = SolveFrom(parts, state, PairSolver::kAnalytic, dt, lo, hi, 0);
  ASSERT_TRUE(c.report.usable) << c.report.message;
  ASSERT_TRUE(r.report.usable) << r.report.message;
  EXPECT_EQ(c.report.iterations, 0);
  EXPECT_EQ(r.report.iterations, 0);
  EXPECT_EQ(r.state.q_motor_lidar.coeffs(), state.q_motor_lidar.coeffs());
  ASSERT_EQ(r.report.information.rows(), dt ? 5 : 4);
  ExpectSameReport(c.report, r.report, 1e-9);
}

// The analytic solve against Solve(kCeres) from the same start.
void ExpectSameAsCeres(const std::vector<SolveProblem>& parts,
                       const Outcome& c,
                       const Outcome& r,
                       bool dt,
                       double lo = -1.0,
                       double hi = 1.0) {
  ASSERT_TRUE(c.report.usable) << c.report.message;
  ASSERT_TRUE(r.report.usable) << r.report.message;
  EXPECT_EQ(c.report.residuals, r.report.residuals);
  // The same cost function: equal at the common start, equal at the end.
  EXPECT_NEAR(c.report.cost_before, r.report.cost_before, 1e-12 * c.report.cost_before);
  EXPECT_NEAR(c.report.cost_after, r.report.cost_after, 1e-9 * c.report.cost_after);
  EXPECT_LE(r.report.cost_after, c.report.cost_after * (1.0 + 1e-12));
  EXPECT_LT(r.report.cost_after, 0.8 * r.report.cost_before);
  EXPECT_LT(AngleBetween(c.fixed.q_motor_lidar, r.fixed.q_motor_lidar), 1e-7);
  EXPECT_LT((c.fixed.t_motor_lidar - r.fixed.t_motor_lidar).norm(), 1e-7);
  EXPECT_EQ(r.fixed.t_motor_lidar.z(), c.fixed.t_motor_lidar.z());
  EXPECT_NEAR(c.state.time_offset_s, r.state.time_offset_s, 1e-7);
  const int k = dt ? 5 : 4;
  ASSERT_EQ(c.report.information.rows(), k);
  ASSERT_EQ(r.report.information.rows(), k);
  // Each at its own solution: the information and variance agree (the states differ ~1e-8).
  ExpectMatrixNear(c.report.information,
                   TurnInformation(r.report.information, Yaw(c.state) - Yaw(r.state)),
                   1e-6,
                   "information at the two solutions");
  EXPECT_NEAR(c.report.sigma2, r.report.sigma2, 1e-6 * c.report.sigma2);
  ExpectSameReportAt(parts, c.state, dt, lo, hi);
}

void ExpectNearTruth(const Synthetic& s, const Outcome& o, bool dt) {
  SolveState truth = s.truth;
  FixYawGauge(Yaw(s.start), &truth);
  // The pair cost's own minimum (fixed, slightly wrong normals; few planes): near the truth.
  EXPECT_LT(AngleBetween(o.fixed.q_motor_lidar, truth.q_motor_lidar), 0.2 * kDeg);
  EXPECT_LT((o.fixed.t_motor_lidar - truth.t_motor_lidar).norm(), 0.005);
  if (dt) {
    EXPECT_NEAR(o.state.time_offset_s, s.truth.time_offset_s, 5e-4);
  } else {
    EXPECT_EQ(o.state.time_offset_s, s.start.time_offset_s);
  }
}

TEST(SolvePairs, SameMinimumAsCeres) {
  const Synthetic s = MakeSynthetic({});
  const Outcome c = SolveFrom(s, PairSolver::kCeres, false);
  const Outcome r = SolveFrom(s, PairSolver::kAnalytic, false);
  ExpectSameAsCeres({s.Problem()}, c, r, false);
  ExpectNearTruth(s, r, false);
}

TEST(SolvePairs, SameMinimumAsCeresWithTimeOffset) {
  SyntheticOptions o;
  o.varying_speed = true;
  o.planes = 10;
  const Synthetic s = MakeSynthetic(o);
  const Outcome c = SolveFrom(s, PairSolver::kCeres, true);
  const Outcome r = SolveFrom(s, PairSolver::kAnalytic, true);
  ExpectSameAsCeres({s.Problem()}, c, r, true);
  ExpectNearTruth(s, r, true);
}

TEST(SolvePairs, SameMinimumAsCeresWithAPartHoldingTheTranslation) {
  SyntheticOptions o;
  o.varying_speed = true;
  const Synthetic a = MakeSynthetic(o);
  o.seed = 11;
  o.planes = 6;
  const Synthetic b = MakeSynthetic(o);
  SolveProblem held = b.Problem();
  held.hold_translation = true;
  held.weight = 0.7;
  const std::vector<SolveProblem> parts = {a.Problem(), held};
  const Outcome c = SolveFrom(parts, a.start, PairSolver::kCeres, true);
  const Outcome r = SolveFrom(parts, a.start, PairSolver::kAnalytic, true);
  ExpectSameAsCeres(parts, c, r, true);
  ASSERT_EQ(r.report.part_information.size(), 2u);
  // The holding part has no x/y columns: its information has none either.
  EXPECT_EQ(r.report.part_information[1].bottomRightCorner(3, 3).topLeftCorner(2, 2).norm(), 0.0);
  EXPECT_GT(r.report.part_information[0].bottomRightCorner(3, 3).topLeftCorner(2, 2).norm(), 0.0);
  EXPECT_EQ(r.report.part_weight, (std::vector<double>{1.0, 0.7}));
  EXPECT_EQ(r.report.score_parts.front(), 0u);
  EXPECT_EQ(r.report.score_parts.back(), 1u);
  EXPECT_EQ(r.report.scores.cols(), static_cast<Eigen::Index>(a.planes.size() + b.planes.size()));
}

TEST(SolvePairs, TimeOffsetStopsAtItsBound) {
  SyntheticOptions o;
  o.varying_speed = true;
  o.planes = 10;
  const Synthetic s = MakeSynthetic(o);
  // The truth (dt - dt_ref = 3 ms) lies outside the box [dt_ref - 1 ms, dt_ref + 1 ms].
  const double lo = s.scan.time_offset_s - 0.001, hi = s.scan.time_offset_s + 0.001;
  const Outcome r = SolveFrom(s, PairSolver::kAnalytic, true, lo, hi);
  ASSERT_TRUE(r.report.usable) << r.report.message;
  EXPECT_EQ(r.state.time_offset_s, hi);
  // Ceres projects its steps onto the box (a projected line search): it ends at the bound too,
  // but converges slowly along it and stops on its parameter tolerance, no lower.
  const Outcome c = SolveFrom(s, PairSolver::kCeres, true, lo, hi);
  ASSERT_TRUE(c.report.usable) << c.report.message;
  EXPECT_NEAR(c.state.time_offset_s, hi, 1e-12);
  EXPECT_LE(r.report.cost_after, c.report.cost_after * (1.0 + 1e-12));
  // The paths differ, and with the normals fixed yaw is not quite a gauge of the pair cost: the
  // constrained minimum is checked at the analytic solution's yaw, where Ceres with the time
  // offset held at the bound (no box) starts and stays.
  const Outcome ref = SolveFrom({s.Problem()}, r.state, PairSolver::kCeres, false);
  ASSERT_TRUE(ref.report.usable) << ref.report.message;
  EXPECT_NEAR(ref.report.cost_after, r.report.cost_after, 1e-9 * r.report.cost_after);
  EXPECT_LT(AngleBetween(ref.fixed.q_motor_lidar, r.state.q_motor_lidar), 1e-7);
  EXPECT_LT((ref.fixed.t_motor_lidar - r.state.t_motor_lidar).norm(), 1e-7);
  // The information, variances and scores at a state on the bound, with the dt column.
  ExpectSameReportAt({s.Problem()}, r.state, true, lo, hi);
}

// Residual of pair `pair` at the state moved by the tangent step d (phi_x, phi_y, t_x, t_y, dt),
// through the Ceres residual block.
double PairResidual(const Synthetic& s,
                    const PointPair& pair,
                    const SolveState& x,
                    const Eigen::Matrix<double, 5, 1>& d) {
  const detail::PointPairResidual block(s.planes[pair.plane].normal,
                                        detail::Observe(s.scan, pair.m),
                                        detail::Observe(s.scan, pair.n),
                                        s.scan.time_offset_s);
  double q[4], t[3], dt[1] = {x.time_offset_s + d(4)};
  const Eigen::Quaterniond q0 = x.q_motor_lidar.normalized();
  detail::MotorRollPitchManifold().Plus(q0.coeffs().data(), d.data(), q);
  Eigen::Map<Eigen::Vector3d> t_map(t);
  t_map = x.t_motor_lidar + Eigen::Vector3d(d(2), d(3), 0.0);
  const double* parameters[] = {q, t, dt};
  double r = 0.0;
  EXPECT_TRUE(block.Evaluate(parameters, &r, nullptr));
  return r;
}

TEST(SolvePairs, RowsMatchNumericDifferentiation) {
  // One pair per plane: each primitive's score is rho' r a and its information rho' a a^T.
  SyntheticOptions o;
  o.varying_speed = true;
  o.planes = 40;
  Synthetic s = MakeSynthetic(o);
  std::vector<PointPair> one;
  std::vector<char> seen(s.planes.size(), 0);
  for (const PointPair& p : s.pairs)
    if (!seen[p.plane]++) one.push_back(p);
  s.pairs = one;
  SolverConfig config = TightConfig(PairSolver::kAnalytic);
  config.max_iterations = 0;  // the report at the start
  SolveState x = s.start;
  x.time_offset_s += 0.002;  // a time offset away from dt_ref: its column and shift nonzero
  SolveState moved = x;
  const SolveReport report = SolvePairs(s.Problem(), config, true, -1.0, 1.0, &moved);
  ASSERT_TRUE(report.usable) << report.message;
  ASSERT_EQ(report.scores.cols(), static_cast<Eigen::Index>(one.size()));
  double cost = 0.0;
  int outside = 0;
  for (std::size_t p = 0; p < one.size(); ++p) {
    const double w = s.planes[one[p].plane].planarity;
    const double r = PairResidual(s, one[p], x, Eigen::Matrix<double, 5, 1>::Zero());
    Eigen::Matrix<double, 5, 1> a;
    constexpr double kStep = 1e-6;
    for (int i = 0; i < 5; ++i) {
      Eigen::Matrix<double, 5, 1> d = Eigen::Matrix<double, 5, 1>::Zero();
      d(i) = kStep;
      a(i) = (PairResidual(s, one[p], x, d) - PairResidual(s, one[p], x, -d)) / (2.0 * kStep);
    }
    double rho[3];
    const ceres::ScaledLoss loss(new ceres::HuberLoss(config.huber_m), w, ceres::TAKE_OWNERSHIP);
    loss.Evaluate(r * r, rho);
    cost += 0.5 * rho[0];
    outside += std::abs(r) > config.huber_m ? 1 : 0;
    const auto col = static_cast<Eigen::Index>(p);
    const Eigen::Matrix<double, 5, 1> score = rho[1] * r * a;
    EXPECT_LE((report.scores.col(col) - score).norm(), 1e-7 * score.norm() + 1e-12) << p;
    const Eigen::Matrix<double, 5, 5> info = rho[1] * a * a.transpose();
    const Eigen::Matrix<double, 5, 5> got =
        Eigen::Map<const Eigen::Matrix<double, 5, 5>>(report.score_information.col(col).data());
    EXPECT_LE((got - info).norm(), 1e-7 * info.norm()) << p;
    EXPECT_EQ(report.score_centroids[p], s.planes[one[p].plane].centroid);
  }
  EXPECT_GT(outside, 0);  // both sides of the Huber core are covered
  EXPECT_LT(outside, static_cast<int>(one.size()));
  EXPECT_NEAR(report.cost_before, cost, 1e-12 * cost);
  EXPECT_EQ(moved.time_offset_s, x.time_offset_s);  // no iterations: the state is kept
}

TEST(SolvePairs, SolveDispatchesToTheAnalyticSolver) {
  const Synthetic s = MakeSynthetic({});
  const Outcome via_solve = SolveFrom(s, PairSolver::kAnalytic, false);
  SolveState state = s.start;
  const SolveReport direct =
      SolvePairs(s.Problem(), TightConfig(PairSolver::kCeres), false, -1.0, 1.0, &state);
  EXPECT_EQ(direct.cost_after, via_solve.report.cost_after);
  EXPECT_EQ(direct.iterations, via_solve.report.iterations);
  EXPECT_EQ(state.q_motor_lidar.coeffs(), via_solve.state.q_motor_lidar.coeffs());
  EXPECT_NE(direct.message.find("pair LM"), std::string::npos) << direct.message;
  const Outcome ceres = SolveFrom(s, PairSolver::kCeres, false);
  EXPECT_EQ(ceres.report.message.find("pair LM"), std::string::npos) << ceres.report.message;
}

TEST(SolvePairs, BitIdenticalForAnyThreadCount) {
  SyntheticOptions o;
  o.planes = 100;  // many parallel blocks
  o.points_per_plane = 30;
  o.varying_speed = true;
  const Synthetic s = MakeSynthetic(o);
  std::vector<SolveReport> reports;
  std::vector<SolveState> states;
  for (int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    SolverConfig config = TightConfig(PairSolver::kAnalytic);
    config.threads = threads;
    SolveState state = s.start;
    reports.push_back(SolvePairs(s.Problem(), config, true, -1.0, 1.0, &state));
    states.push_back(state);
  }
  ASSERT_TRUE(reports[0].usable);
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

TEST(SolvePairs, NoPairsIsNotUsable) {
  Synthetic s = MakeSynthetic({});
  s.pairs.clear();
  SolveState state = s.start;
  const SolveReport report =
      SolvePairs(s.Problem(), TightConfig(PairSolver::kAnalytic), true, -1.0, 1.0, &state);
  EXPECT_FALSE(report.usable);
  EXPECT_EQ(report.residuals, 0u);
  EXPECT_EQ(report.part_residuals, (std::vector<std::size_t>{0}));
  EXPECT_FALSE(report.message.empty());
  EXPECT_EQ(state.q_motor_lidar.coeffs(), s.start.q_motor_lidar.coeffs());
  EXPECT_EQ(state.t_motor_lidar, s.start.t_motor_lidar);
  const Outcome o = SolveFrom(s, PairSolver::kAnalytic, false);
  EXPECT_FALSE(o.report.usable);
}

}  // namespace
}  // namespace limo
