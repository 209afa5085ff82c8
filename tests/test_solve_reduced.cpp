// SPDX-License-Identifier: Apache-2.0
// The reduced point-to-plane solver (SolveReduced) against the Ceres path on a synthetic rig:
// same cost, same minimum, same information, and bit-identical results for any thread count.
#include <ceres/ceres.h>
#include <ceres/sphere_manifold.h>
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "limo/core/types.hpp"
#include "limo/pipeline/solve.hpp"
#include "pipeline/residuals.hpp"
#include "solve_fixtures.hpp"

namespace limo {
namespace {

using solve_fixtures::AngleBetween;
using solve_fixtures::ExpectNearTruth;
using solve_fixtures::kDeg;
using solve_fixtures::MakeSynthetic;
using solve_fixtures::Outcome;
using solve_fixtures::SolveOutcome;
using solve_fixtures::Synthetic;
using solve_fixtures::SyntheticOptions;
using solve_fixtures::TurnInformation;
using solve_fixtures::Yaw;

SolverConfig TightConfig(RefineSolver solver) {
  SolverConfig c;
  c.huber_m = 0.005;  // 2.5 sigma: the outliers (and some noise) fall outside the Huber core
  c.max_iterations = 100;
  c.function_tolerance = 1e-15;
  c.step_sigma_tolerance = 0.0;  // to the minimum itself: compared with Ceres
  c.threads = 2;
  c.refine_solver = solver;
  return c;
}

Outcome SolveFrom(
    const Synthetic& s, RefineSolver solver, bool dt, double lo = -1.0, double hi = 1.0) {
  return SolveOutcome(
      {s.Problem()}, ResidualModel::kPointToPlane, TightConfig(solver), s.start, dt, lo, hi);
}

// The Ceres path's problem (the blocks and manifolds of solve.cpp's AddPlaneResiduals) solved to
// machine precision. Solve() keeps Ceres' default parameter_tolerance (1e-8 relative to |x|,
// which counts every unit normal), so it stops ~1e-8 short of the minimum; this reference shows
// where the minimum of the same cost is.
SolveState CeresReference(
    const Synthetic& s, bool dt, double lo, double hi, const SolveState& from, double* cost) {
  const SolverConfig config = TightConfig(RefineSolver::kCeres);
  double q[4], t[3], d[1] = {from.time_offset_s};
  Eigen::Map<Eigen::Quaterniond> q_map(q);
  q_map = from.q_motor_lidar.normalized();
  Eigen::Map<Eigen::Vector3d> t_map(t);
  t_map = from.t_motor_lidar;
  std::vector<Eigen::Vector3d> normals;
  normals.reserve(s.selected.size());
  ceres::Problem problem;
  for (const std::uint32_t p : s.selected) {
    const Plane& plane = s.planes[p];
    std::vector<detail::PointObservation> obs;
    for (std::uint32_t k = s.members.offsets[p]; k < s.members.offsets[p + 1]; ++k) {
      const std::uint32_t i = s.members.index[k];
      obs.push_back(detail::MakeObservation(
          s.scan.p_lidar[i], s.scan.theta[i], s.scan.omega[i] - s.scan.mean_omega));
    }
    normals.push_back(plane.normal);
    problem.AddResidualBlock(
        new detail::PointToPlaneResidual(
            std::move(obs), plane.planarity, config.huber_m, s.scan.time_offset_s),
        nullptr,
        {q, t, d, normals.back().data()});
    problem.SetManifold(normals.back().data(), new ceres::SphereManifold<3>);
  }
  problem.SetManifold(q, new detail::MotorRollPitchManifold);
  problem.SetManifold(t, new ceres::SubsetManifold(3, {2}));
  if (dt) {
    problem.SetParameterLowerBound(d, 0, lo);
    problem.SetParameterUpperBound(d, 0, hi);
  } else {
    problem.SetParameterBlockConstant(d);
  }
  ceres::Solver::Options options;
  options.linear_solver_type = ceres::DENSE_QR;
  options.max_num_iterations = 200;
  options.function_tolerance = 1e-18;
  options.parameter_tolerance = 1e-18;
  options.gradient_tolerance = 1e-24;
  options.logging_type = ceres::SILENT;
  ceres::Solver::Summary summary;
  ceres::Solve(options, &problem, &summary);
  EXPECT_TRUE(summary.IsSolutionUsable()) << summary.BriefReport();
  *cost = summary.final_cost;
  SolveState out;
  out.q_motor_lidar = Eigen::Map<const Eigen::Quaterniond>(q).normalized();
  out.t_motor_lidar = Eigen::Map<const Eigen::Vector3d>(t);
  out.time_offset_s = d[0];
  FixYawGauge(Yaw(s.start), &out);
  return out;
}

// The reduced solve against Solve(kCeres) from the same start.
void ExpectSameAsCeres(const Outcome& c, const Outcome& r, bool dt) {
  // The 1e-9 comparison of the minimum is against CeresReference (ExpectAtReference).
  solve_fixtures::ExpectSameSolution(c, r, dt, 1e-8, 1e-8);
  EXPECT_LT(r.report.cost_after, 0.5 * r.report.cost_before);
}

// The reduced solve at the minimum of the same cost found by Ceres run to machine precision.
void ExpectAtReference(const Synthetic& s, const Outcome& r, bool dt, double lo, double hi) {
  double cost = 0.0;
  const SolveState ref = CeresReference(s, dt, lo, hi, s.start, &cost);
  EXPECT_NEAR(r.report.cost_after, cost, 1e-12 * cost);
  EXPECT_LT(AngleBetween(ref.q_motor_lidar, r.fixed.q_motor_lidar), 1e-9);
  EXPECT_LT((ref.t_motor_lidar - r.fixed.t_motor_lidar).norm(), 1e-9);
  EXPECT_NEAR(ref.time_offset_s, r.state.time_offset_s, 1e-9);
}

TEST(SolveReduced, SameMinimumAsCeres) {
  const Synthetic s = MakeSynthetic({});
  const Outcome c = SolveFrom(s, RefineSolver::kCeres, false);
  const Outcome r = SolveFrom(s, RefineSolver::kReduced, false);
  ExpectSameAsCeres(c, r, false);
  ExpectAtReference(s, r, false, -1.0, 1.0);
  ExpectNearTruth(s, r, false, 0.05 * kDeg, 0.003);
}

TEST(SolveReduced, SameMinimumAsCeresWithTimeOffset) {
  const Synthetic s = MakeSynthetic(solve_fixtures::TimeOffsetOptions());
  const Outcome c = SolveFrom(s, RefineSolver::kCeres, true);
  const Outcome r = SolveFrom(s, RefineSolver::kReduced, true);
  ExpectSameAsCeres(c, r, true);
  ExpectAtReference(s, r, true, -1.0, 1.0);
  ExpectNearTruth(s, r, true, 0.05 * kDeg, 0.003);
}

TEST(SolveReduced, SolveDispatchesToTheReducedSolver) {
  const Synthetic s = MakeSynthetic({});
  const Outcome via_solve = SolveFrom(s, RefineSolver::kReduced, false);
  SolveState state = s.start;
  const SolveReport direct =
      SolveReduced(s.Problem(), TightConfig(RefineSolver::kCeres), false, -1.0, 1.0, &state);
  EXPECT_EQ(direct.cost_after, via_solve.report.cost_after);
  EXPECT_EQ(direct.iterations, via_solve.report.iterations);
  EXPECT_EQ(state.q_motor_lidar.coeffs(), via_solve.state.q_motor_lidar.coeffs());
}

TEST(SolveReduced, BitIdenticalForAnyThreadCount) {
  const Synthetic s = MakeSynthetic(solve_fixtures::ManyPlanesOptions(64, 40));
  solve_fixtures::ExpectSameForAnyThreadCount(
      s.start, TightConfig(RefineSolver::kReduced), [&](const SolverConfig& c, SolveState* x) {
        return SolveReduced(s.Problem(), c, true, -1.0, 1.0, x);
      });
}

TEST(SolveReduced, TimeOffsetStaysInsideItsBounds) {
  const Synthetic s = MakeSynthetic(solve_fixtures::TimeOffsetOptions());
  const auto [lo, hi] = solve_fixtures::BoxWithoutTheTruth(s);
  const Outcome r = SolveFrom(s, RefineSolver::kReduced, true, lo, hi);
  ASSERT_TRUE(r.report.usable) << r.report.message;
  EXPECT_EQ(r.state.time_offset_s, hi);
  // The constrained minimum is the minimum with the time offset held at the bound.
  Synthetic held = s;
  held.start.time_offset_s = hi;
  const Outcome h = SolveFrom(held, RefineSolver::kReduced, false);
  EXPECT_NEAR(r.report.cost_after, h.report.cost_after, 1e-12 * h.report.cost_after);
  EXPECT_LT(AngleBetween(h.fixed.q_motor_lidar, r.fixed.q_motor_lidar), 1e-9);
  EXPECT_LT((h.fixed.t_motor_lidar - r.fixed.t_motor_lidar).norm(), 1e-9);
  ExpectAtReference(held, h, false, lo, hi);
  // Ceres projects its steps onto the box and stops no lower.
  const Outcome c = SolveFrom(s, RefineSolver::kCeres, true, lo, hi);
  EXPECT_NEAR(c.state.time_offset_s, hi, 1e-12);
  EXPECT_LE(r.report.cost_after, c.report.cost_after * (1.0 + 1e-12));
}

// SolverConfig::step_sigma_tolerance ends the solve once its next step is below that fraction of
// the 1-sigma: fewer iterations, and an answer that far from the minimum at most.
TEST(SolveReduced, EndsWithinItsStepSigmaTolerance) {
  const Synthetic s = MakeSynthetic(solve_fixtures::TimeOffsetOptions());
  const Outcome tight = SolveFrom(s, RefineSolver::kReduced, true);
  SolverConfig loose = TightConfig(RefineSolver::kReduced);
  loose.step_sigma_tolerance = 0.1;
  const Outcome r =
      SolveOutcome({s.Problem()}, ResidualModel::kPointToPlane, loose, s.start, true, -1.0, 1.0);
  ASSERT_TRUE(r.report.usable) << r.report.message;
  EXPECT_NE(r.report.message.find("tolerance in sigmas"), std::string::npos) << r.report.message;
  EXPECT_LT(r.report.iterations, tight.report.iterations);
  // The 1-sigma (independent residuals) of the tangent parameters at the minimum.
  const Eigen::MatrixXd cov = tight.report.sigma2 * tight.report.information.inverse();
  const Eigen::Vector3d dphi =
      2.0 * (r.fixed.q_motor_lidar * tight.fixed.q_motor_lidar.conjugate()).vec();
  const double d[5] = {dphi.x(),
                       dphi.y(),
                       r.fixed.t_motor_lidar.x() - tight.fixed.t_motor_lidar.x(),
                       r.fixed.t_motor_lidar.y() - tight.fixed.t_motor_lidar.y(),
                       r.state.time_offset_s - tight.state.time_offset_s};
  for (int i = 0; i < 5; ++i) {
    const double sd = std::sqrt(cov(i, i));
    EXPECT_LT(std::abs(d[i]), 0.2 * sd) << "parameter " << i;  // a step of 0.1 sigma was left
    EXPECT_GT(sd, 0.0);
  }
  // Off, the solve goes on to the function tolerance.
  EXPECT_EQ(tight.report.message.find("tolerance in sigmas"), std::string::npos);
}

TEST(SolveReduced, NoPrimitivesIsNotUsable) {
  Synthetic s = MakeSynthetic({});
  s.selected.clear();
  SolveState state = s.start;
  const SolveReport report =
      SolveReduced(s.Problem(), TightConfig(RefineSolver::kReduced), true, -1.0, 1.0, &state);
  solve_fixtures::ExpectNothingSolved(report, state, s.start);
  // Primitives whose member lists are empty count as none, through Solve() as well.
  Synthetic empty = MakeSynthetic({});
  empty.members.offsets.assign(empty.members.offsets.size(), 0);
  empty.members.index.clear();
  const Outcome o = SolveFrom(empty, RefineSolver::kReduced, false);
  EXPECT_FALSE(o.report.usable);
  EXPECT_EQ(o.report.residuals, 0u);
}

}  // namespace
}  // namespace limo
