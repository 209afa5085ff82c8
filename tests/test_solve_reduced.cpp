// SPDX-License-Identifier: Apache-2.0
// The reduced point-to-plane solver (SolveReduced) against the Ceres path on a synthetic rig:
// same cost, same minimum, same information, and bit-identical results for any thread count.
#include <ceres/ceres.h>
#include <ceres/sphere_manifold.h>
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <random>

#include "limo/core/types.hpp"
#include "limo/pipeline/solve.hpp"
#include "pipeline/residuals.hpp"

namespace limo {
namespace {

constexpr double kDeg = M_PI / 180.0;

// Points on planar patches around the rig, each seen at random motor angles through a known rig,
// with noise and a few outliers, as the solver receives them (PreparedScan + primitives).
struct Synthetic {
  PreparedScan scan;
  std::vector<Plane> planes;
  Neighborhoods members;
  std::vector<std::uint32_t> selected;
  std::vector<PointPair> pairs;  // unused by the point-to-plane solve
  SolveState truth, start;
  SolveProblem Problem() const { return {&scan, &planes, &members, &selected, &pairs, true}; }
};

struct SyntheticOptions {
  int planes = 8;
  int points_per_plane = 50;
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
  }
  s->members.offsets.push_back(static_cast<std::uint32_t>(s->members.index.size()));
  Plane plane;
  // The starting normal is a little off, as a local fit at the perturbed start would be.
  plane.normal = (n + 0.01 * RandomUnit(rng)).normalized();
  plane.planarity = 0.6 + 0.15 * (u(*rng) + 1.0);
  plane.valid = true;
  plane.neighborhood = static_cast<std::uint32_t>(s->planes.size());
  s->selected.push_back(plane.neighborhood);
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

SolverConfig TightConfig(RefineSolver solver) {
  SolverConfig c;
  c.huber_m = 0.005;  // 2.5 sigma: the outliers (and some noise) fall outside the Huber core
  c.max_iterations = 100;
  c.function_tolerance = 1e-15;
  c.threads = 2;
  c.refine_solver = solver;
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

Outcome SolveFrom(
    const Synthetic& s, RefineSolver solver, bool dt, double lo = -1.0, double hi = 1.0) {
  Outcome o;
  o.state = s.start;
  o.report =
      Solve(s.Problem(), ResidualModel::kPointToPlane, TightConfig(solver), dt, lo, hi, &o.state);
  o.fixed = o.state;
  FixYawGauge(Yaw(s.start), &o.fixed);
  return o;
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

// Angle between two rotations [rad].
double AngleBetween(const Eigen::Quaterniond& a, const Eigen::Quaterniond& b) {
  return Eigen::AngleAxisd(a.normalized() * b.normalized().conjugate()).angle();
}

// Left perturbations about motor x/y are not closed under composition: each solver's path leaves
// its own tiny yaw (the gauge), which turns the tangent (phi_xy, t_xy) about z. `info` of one
// state, expressed in the tangent of the gauge-equivalent state `a` [rad] further in yaw: T^T I T.
Eigen::MatrixXd TurnInformation(const Eigen::MatrixXd& info, double a) {
  const Eigen::Matrix2d Rz = Eigen::Rotation2Dd(a).toRotationMatrix();
  Eigen::MatrixXd T = Eigen::MatrixXd::Identity(info.rows(), info.cols());
  T.block<2, 2>(0, 0) = Rz.transpose();
  T.block<2, 2>(2, 2) = Rz.transpose();
  return T.transpose() * info * T;
}

// The reduced solve against Solve(kCeres) from the same start.
void ExpectSameAsCeres(const Outcome& c, const Outcome& r, bool dt) {
  ASSERT_TRUE(c.report.usable) << c.report.message;
  ASSERT_TRUE(r.report.usable) << r.report.message;
  EXPECT_EQ(c.report.residuals, r.report.residuals);
  // The same cost function: equal at the common start, equal at the end.
  EXPECT_NEAR(c.report.cost_before, r.report.cost_before, 1e-12 * c.report.cost_before);
  EXPECT_NEAR(c.report.cost_after, r.report.cost_after, 1e-8 * c.report.cost_after);
  EXPECT_LT(r.report.cost_after, 0.5 * r.report.cost_before);
  // Solve(kCeres) stops on Ceres' parameter tolerance ~1e-8 short of the minimum; the 1e-9
  // comparison is against CeresReference (ExpectAtReference).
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
      << c.report.information << "\nreduced\n"
      << turned;
  EXPECT_NEAR(c.report.sigma2, r.report.sigma2, 1e-8 * c.report.sigma2);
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

void ExpectNearTruth(const Synthetic& s, const Outcome& o, bool dt) {
  SolveState truth = s.truth;
  FixYawGauge(Yaw(s.start), &truth);
  EXPECT_LT(AngleBetween(o.fixed.q_motor_lidar, truth.q_motor_lidar), 0.05 * kDeg);
  EXPECT_LT((o.fixed.t_motor_lidar - truth.t_motor_lidar).norm(), 0.003);
  if (dt) {
    EXPECT_NEAR(o.state.time_offset_s, s.truth.time_offset_s, 5e-4);
  } else {
    EXPECT_EQ(o.state.time_offset_s, s.start.time_offset_s);
  }
}

TEST(SolveReduced, SameMinimumAsCeres) {
  const Synthetic s = MakeSynthetic({});
  const Outcome c = SolveFrom(s, RefineSolver::kCeres, false);
  const Outcome r = SolveFrom(s, RefineSolver::kReduced, false);
  ExpectSameAsCeres(c, r, false);
  ExpectAtReference(s, r, false, -1.0, 1.0);
  ExpectNearTruth(s, r, false);
}

TEST(SolveReduced, SameMinimumAsCeresWithTimeOffset) {
  SyntheticOptions o;
  o.varying_speed = true;
  o.planes = 10;
  const Synthetic s = MakeSynthetic(o);
  const Outcome c = SolveFrom(s, RefineSolver::kCeres, true);
  const Outcome r = SolveFrom(s, RefineSolver::kReduced, true);
  ExpectSameAsCeres(c, r, true);
  ExpectAtReference(s, r, true, -1.0, 1.0);
  ExpectNearTruth(s, r, true);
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
  SyntheticOptions o;
  o.planes = 64;  // many parallel blocks
  o.points_per_plane = 40;
  o.varying_speed = true;
  const Synthetic s = MakeSynthetic(o);
  std::vector<SolveReport> reports;
  std::vector<SolveState> states;
  for (int threads : {1, 2}) {
    const tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                    static_cast<std::size_t>(threads));
    SolverConfig config = TightConfig(RefineSolver::kReduced);
    config.threads = threads;
    SolveState state = s.start;
    reports.push_back(SolveReduced(s.Problem(), config, true, -1.0, 1.0, &state));
    states.push_back(state);
  }
  ASSERT_TRUE(reports[0].usable);
  EXPECT_EQ(reports[0].cost_before, reports[1].cost_before);
  EXPECT_EQ(reports[0].cost_after, reports[1].cost_after);
  EXPECT_EQ(reports[0].iterations, reports[1].iterations);
  EXPECT_EQ(reports[0].information, reports[1].information);
  EXPECT_EQ(reports[0].sigma2, reports[1].sigma2);
  EXPECT_EQ(states[0].q_motor_lidar.coeffs(), states[1].q_motor_lidar.coeffs());
  EXPECT_EQ(states[0].t_motor_lidar, states[1].t_motor_lidar);
  EXPECT_EQ(states[0].time_offset_s, states[1].time_offset_s);
}

TEST(SolveReduced, TimeOffsetStaysInsideItsBounds) {
  SyntheticOptions o;
  o.varying_speed = true;
  o.planes = 10;
  const Synthetic s = MakeSynthetic(o);
  // The truth (dt - dt_ref = 3 ms) lies outside the box [dt_ref - 1 ms, dt_ref + 1 ms].
  const double lo = s.scan.time_offset_s - 0.001, hi = s.scan.time_offset_s + 0.001;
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

TEST(SolveReduced, NoPrimitivesIsNotUsable) {
  Synthetic s = MakeSynthetic({});
  s.selected.clear();
  SolveState state = s.start;
  const SolveReport report =
      SolveReduced(s.Problem(), TightConfig(RefineSolver::kReduced), true, -1.0, 1.0, &state);
  EXPECT_FALSE(report.usable);
  EXPECT_EQ(report.residuals, 0u);
  EXPECT_FALSE(report.message.empty());
  EXPECT_EQ(state.q_motor_lidar.coeffs(), s.start.q_motor_lidar.coeffs());
  EXPECT_EQ(state.t_motor_lidar, s.start.t_motor_lidar);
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
