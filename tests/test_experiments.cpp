// SPDX-License-Identifier: Apache-2.0
// The paper's experiments (sweep, stability), the diagnostics the report shows, and the result
// file read back.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>

#include "limo/core/config.hpp"
#include "limo/core/error.hpp"
#include "limo/eval/evaluate.hpp"
#include "limo/eval/experiments.hpp"
#include "limo/io/result_yaml.hpp"
#include "limo/io/rig_yaml.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/calibrate.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/sim/simulate.hpp"

namespace limo {
namespace {

namespace fs = std::filesystem;

std::string Temp(const std::string& name) {
  const fs::path dir = fs::path(::testing::TempDir()) / "limo_test_experiments";
  fs::create_directories(dir);
  return (dir / name).string();
}

/// 200k points over 5 s (two motor turns): batches of 40k still span 144 degrees.
const Simulation& Sim() {
  static const Simulation sim = [] {
    SimulationConfig sc;
    sc.num_points = 200000;
    sc.point_rate_hz = 40000;
    sc.seed = 5;
    return Simulate(sc);
  }();
  return sim;
}

const RegionSelection& Regions() {
  static const RegionSelection sel = [] {
    const Simulation& s = Sim();
    const MotorTrajectory motor(s.encoder, s.truth.motor);
    const EvaluationConfig ec;
    const auto regions = FindPlaneRegions(AssembleScan(s.scan, motor, s.truth, 0.1).points, ec);
    return SelectRegionPoints(s.scan, motor, s.truth, regions, ec);
  }();
  return sel;
}

TEST(PaperConfig, IsOneLevelOfThePapersMethod) {
  const CalibrationConfig c = MakePaperConfig(2.0, 0.7);
  EXPECT_NO_THROW(Validate(c));
  ASSERT_EQ(c.outer.levels.size(), 1u);
  const LevelConfig& l = c.outer.levels.front();
  EXPECT_EQ(l.voxel_size_m, 2.0);
  EXPECT_EQ(l.sample_fraction, 1.0);
  EXPECT_EQ(l.residual, ResidualModel::kPointPair);
  EXPECT_EQ(l.neighborhood, NeighborhoodMode::kAdaptiveKnn);
  EXPECT_TRUE(l.homogenize);
  EXPECT_EQ(c.plane.min_planarity, 0.7);
  EXPECT_EQ(c.kernels.voxel_size_m, 2.0);
  EXPECT_TRUE(c.homogenize.enabled);
  EXPECT_TRUE(c.plane.planarity_weights);
}

TEST(NormalHistogram, BinsNormalAndItsOppositeTogether) {
  const std::vector<Eigen::Vector3f> n = {
      {0, 0, 1}, {0, 0, -1}, {1, 0, 0}, {-1, 0, 0}, {0, 1, 0.01f}, {std::nanf(""), 0, 0}};
  const NormalHistogram h = HistogramOfNormals(n, 10.0);
  EXPECT_EQ(h.theta_bins, 9);
  EXPECT_EQ(h.phi_bins, 36);
  ASSERT_EQ(h.counts.size(), 9u * 36u);
  EXPECT_EQ(h.total, 5u);  // the NaN normal is skipped
  // +z and -z: theta 0; phi of (0, 0, 1) is atan2(0, 0) = 0 -> bin 18
  EXPECT_EQ(h.counts[0 * 36 + 18], 2);
  // +x and -x: -x flips to (1, 0, 0) only through n_z < 0; with n_z = 0 both stay, phi 0 and
  // 180 deg (the last bin)
  EXPECT_EQ(h.counts[8 * 36 + 18], 1);
  EXPECT_EQ(h.counts[8 * 36 + 35], 1);
  // +y slightly up: theta just under 90, phi 90 -> bin 27
  EXPECT_EQ(h.counts[8 * 36 + 27], 1);
}

TEST(Diagnostics, FirstPassNormalsAndIterationCostsAreRecorded) {
  const Simulation& s = Sim();
  for (const RefineSolver solver : {RefineSolver::kReduced, RefineSolver::kCeres}) {
    CalibrationConfig c;
    c.solver.refine_solver = solver;
    const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, c);
    ASSERT_FALSE(r.passes.empty());
    EXPECT_EQ(r.diagnostics.kernels, r.passes.front().kernels);
    EXPECT_EQ(r.diagnostics.normals_before.size(), r.passes.front().planes);
    EXPECT_EQ(r.diagnostics.normals_after.size(), r.passes.front().selected);
    EXPECT_LT(r.diagnostics.normals_after.size(), r.diagnostics.normals_before.size());
    for (const Eigen::Vector3f& n : r.diagnostics.normals_before)
      EXPECT_NEAR(n.norm(), 1.0f, 1e-4f);
    for (const PassReport& p : r.passes) {
      ASSERT_EQ(p.iteration_costs.size(), static_cast<std::size_t>(p.solver_iterations) + 1);
      EXPECT_DOUBLE_EQ(p.iteration_costs.front(), p.cost_before);
      EXPECT_DOUBLE_EQ(p.iteration_costs.back(), p.cost_after);
      for (std::size_t i = 1; i < p.iteration_costs.size(); ++i)
        EXPECT_LE(p.iteration_costs[i], p.iteration_costs[i - 1] * (1 + 1e-12));  // LM never
                                                                                  // accepts worse
    }
  }
}

TEST(ResultFile, ReadsBackWhatTheReportNeeds) {
  const Simulation& s = Sim();
  const CalibrationConfig c;
  const CalibrationResult r = Calibrate(s.scan, s.encoder, s.initial, c);
  const std::string path = Temp("result.yaml");
  WriteResult(path, r, c);
  const CalibrationResult b = ReadResult(path);
  EXPECT_EQ(b.rig.extrinsic.roll_rad, r.rig.extrinsic.roll_rad);
  EXPECT_EQ(b.rig.extrinsic.translation, r.rig.extrinsic.translation);
  EXPECT_NEAR(b.initial.extrinsic.pitch_rad, r.initial.extrinsic.pitch_rad, 1e-15);
  EXPECT_EQ(b.passes.size(), r.passes.size());
  for (std::size_t i = 0; i < r.passes.size(); ++i) {
    EXPECT_EQ(b.passes[i].iteration_costs, r.passes[i].iteration_costs);
    EXPECT_EQ(b.passes[i].level, r.passes[i].level);
    EXPECT_EQ(b.passes[i].selected, r.passes[i].selected);
  }
  EXPECT_EQ(b.uncertainty.parameters, r.uncertainty.parameters);
  EXPECT_EQ(b.uncertainty.stddev, r.uncertainty.stddev);
  EXPECT_EQ(b.uncertainty.verdict, r.uncertainty.verdict);
  EXPECT_EQ(b.converged, r.converged);
  EXPECT_EQ(b.used_points, r.used_points);
  EXPECT_EQ(b.warnings, r.warnings);
  EXPECT_EQ(b.starts.total, r.starts.total);
  EXPECT_EQ(b.starts.agreed, r.starts.agreed);
  EXPECT_EQ(b.starts.chosen, r.starts.chosen);
  EXPECT_EQ(b.dropped_crop, r.dropped_crop);
  // the normals come back at their bins' centres: the same histogram
  EXPECT_EQ(HistogramOfNormals(b.diagnostics.normals_before, 10.0).counts,
            HistogramOfNormals(r.diagnostics.normals_before, 10.0).counts);
  EXPECT_EQ(HistogramOfNormals(b.diagnostics.normals_after, 10.0).counts,
            HistogramOfNormals(r.diagnostics.normals_after, 10.0).counts);
  EXPECT_EQ(b.diagnostics.kernels, r.diagnostics.kernels);
  // a rig file is not a result
  const std::string rig_path = Temp("rig.yaml");
  WriteRig(rig_path, s.initial);
  EXPECT_THROW(ReadResult(rig_path), Error);
}

TEST(Sweep, CoversTheGridInVoxelMajorOrderAndRoundTrips) {
  const Simulation& s = Sim();
  ASSERT_FALSE(Regions().regions.empty());
  SweepConfig sc;
  sc.voxel_sizes_m = {1.0, 2.0};
  sc.planarities = {0.5, 0.7, 0.9};
  std::size_t calls = 0;
  const SweepResult r = RunSweep(s.scan,
                                 s.encoder,
                                 s.initial,
                                 CalibrationConfig{},
                                 sc,
                                 Regions(),
                                 &s.truth,
                                 EvaluationConfig{},
                                 [&](std::size_t done, std::size_t total) {
                                   EXPECT_EQ(done, ++calls);
                                   EXPECT_EQ(total, 6u);
                                 });
  EXPECT_EQ(calls, 6u);
  ASSERT_EQ(r.cells.size(), 6u);
  for (std::size_t v = 0; v < 2; ++v) {
    for (std::size_t p = 0; p < 3; ++p) {
      const SweepCell& c = r.at(v, p);
      EXPECT_EQ(c.voxel_size_m, sc.voxel_sizes_m[v]);
      EXPECT_EQ(c.min_planarity, sc.planarities[p]);
      ASSERT_TRUE(c.ok) << c.error;
      EXPECT_GT(c.mse_m2, 0.0);
      EXPECT_GT(c.runtime_s, 0.0);
      ASSERT_TRUE(c.truth_error.has_value());
      EXPECT_LT(std::abs(c.truth_error->roll_deg), 0.2);
    }
  }
  // a stricter planarity threshold keeps fewer primitives
  EXPECT_GE(r.at(0, 0).planes, r.at(0, 2).planes);
  const std::string json = Temp("sweep.json");
  WriteSweepJson(json, r);
  const SweepResult b = ReadSweepJson(json);
  ASSERT_EQ(b.cells.size(), r.cells.size());
  EXPECT_EQ(b.voxel_sizes_m, r.voxel_sizes_m);
  EXPECT_EQ(b.planarities, r.planarities);
  for (std::size_t i = 0; i < r.cells.size(); ++i) {
    EXPECT_EQ(b.cells[i].mse_m2, r.cells[i].mse_m2);
    EXPECT_EQ(b.cells[i].runtime_s, r.cells[i].runtime_s);
    EXPECT_EQ(b.cells[i].planes, r.cells[i].planes);
    EXPECT_NEAR(b.cells[i].rig.extrinsic.roll_rad, r.cells[i].rig.extrinsic.roll_rad, 1e-15);
    EXPECT_EQ(b.cells[i].truth_error->x_mm, r.cells[i].truth_error->x_mm);
  }
  const std::string csv = Temp("sweep.csv");
  WriteSweepCsv(csv, r);
  std::ifstream in(csv);
  std::size_t lines = 0;
  for (std::string line; std::getline(in, line);) ++lines;
  EXPECT_EQ(lines, 7u);
}

TEST(Stability, SplitsIntoConsecutiveEqualBatches) {
  const Simulation& s = Sim();
  const std::vector<std::pair<std::string, CalibrationConfig>> methods = {
      {"limo", CalibrationConfig{}}, {"vanilla", MakeVanillaConfig()}};
  const StabilityResult r = RunStability(s.scan, s.encoder, s.initial, methods, 4, &s.truth);
  EXPECT_EQ(r.batches, 4);
  ASSERT_EQ(r.results.size(), 8u);
  ASSERT_EQ(r.spread.size(), 2u);
  const std::size_t n = s.scan.size();
  for (std::size_t m = 0; m < 2; ++m) {
    std::size_t total = 0;
    std::vector<double> roll;
    for (int b = 0; b < 4; ++b) {
      const BatchResult& br = r.results[m * 4 + static_cast<std::size_t>(b)];
      EXPECT_EQ(br.method, methods[m].first);
      EXPECT_EQ(br.batch, b);
      EXPECT_EQ(br.points, n * (b + 1) / 4 - n * b / 4);
      total += br.points;
      ASSERT_TRUE(br.ok) << br.error;
      ASSERT_FALSE(br.iteration_costs.empty());
      ASSERT_FALSE(br.pass_starts.empty());
      EXPECT_EQ(br.pass_starts.front(), 0u);
      ASSERT_TRUE(br.truth_error.has_value());
      roll.push_back(br.rig.extrinsic.roll_rad * 180.0 / M_PI);
    }
    EXPECT_EQ(total, n);
    double mean = 0, ss = 0;
    for (double v : roll) mean += v / 4;
    for (double v : roll) ss += (v - mean) * (v - mean) / 4;
    EXPECT_NEAR(r.spread[m].roll_std_deg, std::sqrt(ss), 1e-12);
    EXPECT_EQ(r.spread[m].batches, 4u);
  }
  // the batches are different data: their estimates differ
  EXPECT_NE(r.results[0].rig.extrinsic.roll_rad, r.results[1].rig.extrinsic.roll_rad);
  const std::string json = Temp("stability.json");
  WriteStabilityJson(json, r);
  const StabilityResult b = ReadStabilityJson(json);
  ASSERT_EQ(b.results.size(), r.results.size());
  for (std::size_t i = 0; i < r.results.size(); ++i) {
    EXPECT_EQ(b.results[i].iteration_costs, r.results[i].iteration_costs);
    EXPECT_EQ(b.results[i].pass_starts, r.results[i].pass_starts);
    EXPECT_EQ(b.results[i].method, r.results[i].method);
  }
  EXPECT_EQ(b.spread[1].x_std_mm, r.spread[1].x_std_mm);
  EXPECT_THROW(RunStability(s.scan, s.encoder, s.initial, methods, 0, nullptr), Error);
}

}  // namespace
}  // namespace limo
