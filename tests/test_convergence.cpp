// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Issue 15 items 2 and 5 on fixed seeds: "converged" means what it says (the last pass moved no
// parameter by more than the level's sigma_tolerance of its 1-sigma), each level runs until its
// own test holds, the starts of a well-posed scene agree, and the reported 1-sigma covers the
// error (every |error| within 3 sigma on a fixed set of scenes under the adverse conditions of
// bench/conditions.hpp). Scenes are cut to 200k points to stay fast.

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "conditions.hpp"
#include "limo/core/config.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/pipeline/uncertainty.hpp"
#include "limo/sim/simulate.hpp"

namespace limo {
namespace {

constexpr double kRadToDeg = 180.0 / M_PI;

Simulation SimOf(const std::string& condition,
                 const std::string& scene,
                 std::uint64_t seed,
                 std::size_t points = 200000) {
  std::vector<bench::Condition> one;
  EXPECT_TRUE(bench::SelectConditions({condition}, &one));
  SimulationConfig c = bench::ConditionConfig(
      one.front(),
      scene,
      seed,
      scene == "real" ? std::string(LIMO_DATA_DIR) + "/real/pjlab_factory_room_pandar64_1.pcd"
                      : "");
  c.num_points = points;
  return Simulate(c);
}

/// |calibrated - true| of roll, pitch [deg], x, y [m].
std::array<double, 4> Errors(const CalibrationResult& r, const Rig& truth) {
  const Extrinsic& a = r.rig.extrinsic;
  const Extrinsic& t = truth.extrinsic;
  return {std::abs(a.roll_rad - t.roll_rad) * kRadToDeg,
          std::abs(a.pitch_rad - t.pitch_rad) * kRadToDeg,
          std::abs(a.translation.x() - t.translation.x()),
          std::abs(a.translation.y() - t.translation.y())};
}

// The flag is exactly the last pass's test, and a run that settles says so.
TEST(Converged, MeansTheLastPassMovedLessThanItsSigmaTolerance) {
  const Simulation s = SimOf("issue15", "room", 101);
  const CalibrationConfig config;
  const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, config);
  ASSERT_FALSE(r.passes.empty());
  const PassReport& last = r.passes.back();
  const LevelConfig& final_level = config.outer.levels.back();
  EXPECT_TRUE(r.converged);
  EXPECT_TRUE(last.unchanged || last.step_sigmas <= final_level.sigma_tolerance)
      << last.step_sigmas;
  EXPECT_EQ(last.level, static_cast<int>(config.outer.levels.size()) - 1);
  for (const std::string& w : r.warnings) EXPECT_EQ(w.find("passes"), std::string::npos) << w;
  // Every level ended on its own test, well before its pass limit.
  std::vector<int> per_level(config.outer.levels.size(), 0);
  for (const PassReport& p : r.passes) ++per_level[static_cast<std::size_t>(p.level)];
  for (std::size_t l = 0; l < per_level.size(); ++l)
    EXPECT_LT(per_level[l], config.outer.levels[l].max_outer_iterations) << "level " << l;
}

// Cut the final level to one pass: it starts from the coarse level's end, moves by many of its
// sigma, and the result must not claim convergence.
TEST(Converged, IsFalseWhenThePassLimitStopsALevelThatStillMoves) {
  const Simulation s = SimOf("issue15", "room", 101);
  CalibrationConfig config;
  config.outer.levels.back().max_outer_iterations = 1;
  const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, config);
  ASSERT_FALSE(r.passes.empty());
  EXPECT_GT(r.passes.back().step_sigmas, config.outer.levels.back().sigma_tolerance);
  EXPECT_FALSE(r.converged);
  bool warned = false;
  for (const std::string& w : r.warnings) warned |= w.find("did not settle") != std::string::npos;
  EXPECT_TRUE(warned);
}

// From a guess 2-3 deg / 2-3 cm off (the hall), the three starts reach one answer.
TEST(Starts, AgreeOnAWellPosedSceneUnderAdverseConditions) {
  for (const char* scene : {"room", "trees"}) {
    const Simulation s = SimOf("issue15far", scene, 102);
    const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
    EXPECT_EQ(r.starts.total, 3) << scene;
    EXPECT_EQ(r.starts.agreed, 3) << scene;
    for (const std::string& w : r.warnings)
      EXPECT_EQ(w.find("starts agreed"), std::string::npos) << scene << ": " << w;
  }
}

// A fifth of a turn of a 100k-point corridor (the matrix's weak scene under its `100k`
// condition, seed 103): the displaced starts end apart even after the finer levels (a flat
// cost), and the result says so.
TEST(Starts, ReallyDisagreeingStartsAreReported) {
  const Simulation s = SimOf("100k", "corridor", 103, 100000);
  const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
  EXPECT_EQ(r.starts.total, 3);
  EXPECT_LT(r.starts.agreed, 3);
  bool warned = false;
  for (const std::string& w : r.warnings) warned |= w.find("starts agreed") != std::string::npos;
  EXPECT_TRUE(warned);
  EXPECT_NE(r.verdict, Verdict::kOk);  // and the scene is called weak
}

// The 1-sigma covers the error: every estimated parameter within 3 sigma, on a fixed set of
// seeds and scenes under the conditions that broke the independent-residual sigma.
TEST(Sigma, CoversTheErrorOnFixedSeeds) {
  struct Case {
    const char* condition;
    const char* scene;
    std::uint64_t seed;
  };
  const Case cases[] = {{"issue15", "room", 103},
                        {"issue15", "pipes", 101},
                        {"fast3.5", "trees", 102},
                        {"enc12bit100Hz", "real", 103},
                        {"vibration", "corridor", 101},
                        {"rough", "room", 102}};
  int checked = 0;
  for (const Case& c : cases) {
    const Simulation s = SimOf(c.condition, c.scene, c.seed);
    const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, CalibrationConfig{});
    const std::array<double, 4> err = Errors(r, s.truth);
    ASSERT_GE(r.uncertainty.stddev.size(), 4u);
    EXPECT_EQ(r.uncertainty.covariance_model, "cluster_robust");
    for (std::size_t i = 0; i < 4; ++i) {
      if (r.uncertainty.verdict[i] == ParameterVerdict::kUnconstrained) continue;
      const double sigma = r.uncertainty.stddev[i];
      EXPECT_LE(err[i], 3.0 * sigma)
          << c.condition << " " << c.scene << " " << ToString(r.uncertainty.parameters[i]);
      // The sandwich may be a little below the independent 1-sigma (residuals better than their
      // pooled variance), never far from it on these scenes.
      const double ratio = sigma / (CalibrationConfig{}.observability.sigma_scale *
                                    r.uncertainty.stddev_independent[i]);
      EXPECT_GT(ratio, 0.6);
      EXPECT_LT(ratio, 5.0);
      ++checked;
    }
  }
  EXPECT_GE(checked, 20);
}

// The sandwich itself, on scores drawn as the model says: independent primitives give the
// independent covariance; scores shared by every primitive of a motor-angle bin make it larger,
// as much as the bins' own scatter says.
TEST(Sigma, SandwichMatchesTheModelAndGrowsWithSharedErrors) {
  constexpr int kN = 4, kPrimitives = 4000, kBins = 80;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  SolveReport rep;
  rep.information = Eigen::MatrixXd::Zero(kN, kN);
  rep.scores.resize(kN, kPrimitives);
  rep.score_information.resize(kN * kN, kPrimitives);
  std::vector<Eigen::MatrixXd> H_p;
  for (int p = 0; p < kPrimitives; ++p) {
    Eigen::MatrixXd A(kN, 3);
    for (int i = 0; i < kN; ++i)
      for (int j = 0; j < 3; ++j) A(i, j) = normal(rng);
    const Eigen::MatrixXd H = A * A.transpose() + 0.1 * Eigen::MatrixXd::Identity(kN, kN);
    H_p.push_back(H);
    rep.information += H;
    rep.score_information.col(p) = Eigen::Map<const Eigen::VectorXd>(H.data(), kN * kN);
    // s_p ~ N(0, sigma^2 H_p), sigma = 0.01
    Eigen::VectorXd z(kN);
    for (int i = 0; i < kN; ++i) z(i) = normal(rng);
    const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(H).matrixL();
    rep.scores.col(p) = 0.01 * (L * z);
  }
  rep.sigma2 = 1e-4;
  rep.residuals = 100000;
  ObservabilityConfig c;
  c.sigma_scale = 1.0;
  const Uncertainty u = EstimateUncertainty(rep, SolveState{}, 0.0, false, c);
  ASSERT_EQ(u.stddev.size(), 4u);
  EXPECT_EQ(u.covariance_model, "cluster_robust");
  EXPECT_EQ(u.clusters, static_cast<std::size_t>(kPrimitives));
  for (int i = 0; i < kN; ++i) {
    EXPECT_NEAR(u.stddev[i] / u.stddev_independent[i], 1.0, 0.1) << i;
  }
  // Each primitive seen in one bin; every bin adds a shared error of the size of its own noise.
  rep.bin_scores = rep.scores;
  std::vector<Eigen::VectorXd> shared(kBins, Eigen::VectorXd::Zero(kN));
  for (auto& v : shared)
    for (int i = 0; i < kN; ++i) v(i) = normal(rng);
  for (int p = 0; p < kPrimitives; ++p) {
    const int bin = p % kBins;
    rep.bin_index.push_back(bin);
    rep.bin_primitive.push_back(static_cast<std::uint32_t>(p));
    // a common error of the bin, scaled to its share of the information
    const Eigen::MatrixXd L = Eigen::LLT<Eigen::MatrixXd>(H_p[p]).matrixL();
    const Eigen::VectorXd add = 0.01 * (L * shared[bin]);
    rep.bin_scores.col(p) += add;
    rep.scores.col(p) += add;
  }
  const Uncertainty w = EstimateUncertainty(rep, SolveState{}, 0.0, false, c);
  EXPECT_EQ(w.bins, static_cast<std::size_t>(kBins));
  for (int i = 0; i < kN; ++i) EXPECT_GT(w.stddev[i], 1.5 * u.stddev[i]) << i;
  // Off: the independent covariance, whatever the scores.
  c.covariance = CovarianceModel::kIndependent;
  const Uncertainty v = EstimateUncertainty(rep, SolveState{}, 0.0, false, c);
  EXPECT_EQ(v.covariance_model, "independent");
  for (int i = 0; i < kN; ++i) EXPECT_EQ(v.stddev[i], v.stddev_independent[i]);
}

}  // namespace
}  // namespace limo
