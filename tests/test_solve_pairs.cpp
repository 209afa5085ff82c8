// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
// The analytic point-pair solver (SolvePairs) against the Ceres path on a synthetic rig: same
// cost, same minimum (time offset free, held, at its bound; a part holding the translation), the
// same information, variances and scores, rows against numeric differentiation of the residual,
// and bit-identical results for any thread count.
#include <ceres/ceres.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "limo/pipeline/solve.hpp"
#include "pipeline/residuals.hpp"
#include "solve_fixtures.hpp"

namespace limo {
namespace {

using namespace solve_fixtures;  // NOLINT(build/namespaces): the shared rig and checks

// The shared rig with normals nearly right (fixed in the pair cost, they bias its minimum) and
// not quite unit (the pair residual uses them as given).
Synthetic MakePairRig(SyntheticOptions o) {
  o.normal_error = 0.001;
  o.normal_scale = 1.001;
  return solve_fixtures::MakeSynthetic(o);
}

SolverConfig TightConfig(PairSolver solver) {
  SolverConfig c;
  c.huber_m = 0.005;  // about 1.8 sigma of a pair residual: outliers and some noise outside
  c.max_iterations = 100;
  c.function_tolerance = 1e-15;
  c.step_sigma_tolerance = 0.0;  // to the minimum itself: compared with Ceres
  c.threads = 2;
  c.pair_solver = solver;
  return c;
}

Outcome SolveFrom(const std::vector<SolveProblem>& parts,
                  const SolveState& start,
                  PairSolver solver,
                  bool dt,
                  double lo = -1.0,
                  double hi = 1.0,
                  int max_iterations = 100) {
  SolverConfig config = TightConfig(solver);
  config.max_iterations = max_iterations;  // 0: the report at the start
  return SolveOutcome(parts, ResidualModel::kPointPair, config, start, dt, lo, hi);
}

Outcome SolveFrom(
    const Synthetic& s, PairSolver solver, bool dt, double lo = -1.0, double hi = 1.0) {
  return SolveFrom({s.Problem()}, s.start, solver, dt, lo, hi);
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
  solve_fixtures::ExpectSameSolution(c, r, dt, 1e-9, 1e-6);
  EXPECT_LE(r.report.cost_after, c.report.cost_after * (1.0 + 1e-12));
  EXPECT_LT(r.report.cost_after, 0.8 * r.report.cost_before);
  // At the same state everything agrees to rounding.
  ExpectSameReportAt(parts, c.state, dt, lo, hi);
}

// The pair cost's own minimum (fixed, slightly wrong normals; few planes): near the truth.
void ExpectNearTruth(const Synthetic& s, const Outcome& o, bool dt) {
  solve_fixtures::ExpectNearTruth(s, o, dt, 0.2 * kDeg, 0.005);
}

// Both solvers from the same start on one scene: the same minimum, near the truth.
void ExpectSameMinimum(const SyntheticOptions& o, bool dt) {
  const Synthetic s = MakePairRig(o);
  const Outcome c = SolveFrom(s, PairSolver::kCeres, dt);
  const Outcome r = SolveFrom(s, PairSolver::kAnalytic, dt);
  ExpectSameAsCeres({s.Problem()}, c, r, dt);
  ExpectNearTruth(s, r, dt);
}

TEST(SolvePairs, SameMinimumAsCeres) { ExpectSameMinimum({}, false); }

TEST(SolvePairs, SameMinimumAsCeresWithTimeOffset) {
  ExpectSameMinimum(solve_fixtures::TimeOffsetOptions(), true);
}

TEST(SolvePairs, SameMinimumAsCeresWithAPartHoldingTheTranslation) {
  SyntheticOptions o;
  o.varying_speed = true;
  const Synthetic a = MakePairRig(o);
  o.seed = 11;
  o.planes = 6;
  const Synthetic b = MakePairRig(o);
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
  const Synthetic s = MakePairRig(solve_fixtures::TimeOffsetOptions());
  const auto [lo, hi] = solve_fixtures::BoxWithoutTheTruth(s);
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
  Synthetic s = MakePairRig(o);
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
  const SolveReport report = SolvePairs({s.Problem()}, config, true, -1.0, 1.0, &moved);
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
  const Synthetic s = MakePairRig({});
  const Outcome via_solve = SolveFrom(s, PairSolver::kAnalytic, false);
  SolveState state = s.start;
  const SolveReport direct =
      SolvePairs({s.Problem()}, TightConfig(PairSolver::kCeres), false, -1.0, 1.0, &state);
  EXPECT_EQ(direct.cost_after, via_solve.report.cost_after);
  EXPECT_EQ(direct.iterations, via_solve.report.iterations);
  EXPECT_EQ(state.q_motor_lidar.coeffs(), via_solve.state.q_motor_lidar.coeffs());
  EXPECT_NE(direct.message.find("pair LM"), std::string::npos) << direct.message;
  const Outcome ceres = SolveFrom(s, PairSolver::kCeres, false);
  EXPECT_EQ(ceres.report.message.find("pair LM"), std::string::npos) << ceres.report.message;
}

TEST(SolvePairs, BitIdenticalForAnyThreadCount) {
  const Synthetic s = MakePairRig(solve_fixtures::ManyPlanesOptions(100, 30));
  solve_fixtures::ExpectSameForAnyThreadCount(
      s.start, TightConfig(PairSolver::kAnalytic), [&](const SolverConfig& c, SolveState* x) {
        return SolvePairs({s.Problem()}, c, true, -1.0, 1.0, x);
      });
}

TEST(SolvePairs, NoPairsIsNotUsable) {
  Synthetic s = MakePairRig({});
  s.pairs.clear();
  SolveState state = s.start;
  const SolveReport report =
      SolvePairs({s.Problem()}, TightConfig(PairSolver::kAnalytic), true, -1.0, 1.0, &state);
  solve_fixtures::ExpectNothingSolved(report, state, s.start);
  EXPECT_EQ(report.part_residuals, (std::vector<std::size_t>{0}));
  const Outcome o = SolveFrom(s, PairSolver::kAnalytic, false);
  EXPECT_FALSE(o.report.usable);
}

}  // namespace
}  // namespace limo
