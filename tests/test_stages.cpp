// SPDX-License-Identifier: Apache-2.0
// Each pipeline stage on synthetic data with a known answer.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <set>

#include "limo/core/error.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/correspondences.hpp"
#include "limo/pipeline/homogenize.hpp"
#include "limo/pipeline/kernels.hpp"
#include "limo/pipeline/neighbors.hpp"
#include "limo/pipeline/plane_fit.hpp"
#include "limo/pipeline/preprocess.hpp"

namespace limo {
namespace {

std::vector<Eigen::Vector3d> RandomCloud(std::size_t n, double extent, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-extent, extent);
  std::vector<Eigen::Vector3d> pts(n);
  for (auto& p : pts) p = Eigen::Vector3d(u(rng), u(rng), 0.1 * u(rng));
  return pts;
}

std::vector<std::pair<float, std::uint32_t>> BruteKnn(const std::vector<Eigen::Vector3d>& pts,
                                                      const Eigen::Vector3d& c,
                                                      std::size_t k) {
  std::vector<std::pair<float, std::uint32_t>> d;
  for (std::uint32_t i = 0; i < pts.size(); ++i)
    d.emplace_back(static_cast<float>((pts[i] - c).squaredNorm()), i);
  std::sort(d.begin(), d.end());
  d.resize(std::min(k, d.size()));
  return d;
}

TEST(VoxelGrid, GroupsEveryPointIntoItsVoxel) {
  const auto pts = RandomCloud(5000, 3.0, 1);
  const VoxelGrid grid(pts, {}, 0.5);
  std::size_t total = 0;
  for (std::size_t v = 0; v < grid.num_voxels(); ++v) {
    total += grid.count(v);
    EXPECT_EQ(grid.Find(grid.coord(v)), static_cast<std::int64_t>(v));
    for (const std::uint32_t* it = grid.begin(v); it != grid.end(v); ++it)
      EXPECT_EQ(grid.CoordOf(pts[*it]), grid.coord(v));
  }
  EXPECT_EQ(total, pts.size());
  EXPECT_EQ(grid.Find(Eigen::Vector3i(1000, 1000, 1000)), -1);
}

TEST(Kernels, AreCentroidsOfVoxelsWithEnoughPoints) {
  std::vector<Eigen::Vector3d> pts = {
      {0.1, 0.1, 0.1}, {0.3, 0.1, 0.1}, {0.2, 0.4, 0.1}, {5.1, 0.1, 0.1}};
  const VoxelGrid grid(pts, {}, 1.0);
  KernelConfig kc;
  kc.min_points_per_voxel = 2;
  const auto kernels = SelectKernels(grid, pts, kc);
  ASSERT_EQ(kernels.size(), 1u);
  EXPECT_LT((kernels[0].center - Eigen::Vector3d(0.2, 0.2, 0.1)).norm(), 1e-12);
}

TEST(Neighbors, AdaptiveKFollowsEquation6) {
  NeighborConfig c;  // k_max 50, gamma 0.01
  EXPECT_EQ(AdaptiveK(c, 500000), 50);
  EXPECT_EQ(AdaptiveK(c, 3099), 30);
  EXPECT_EQ(AdaptiveK(c, 99), 0);
}

TEST(Neighbors, KnnEqualsBruteForceIncludingSparseRegions) {
  // Dense core plus sparse outskirts, so some searches must widen beyond one shell.
  auto pts = RandomCloud(20000, 2.0, 2);
  const auto sparse = RandomCloud(300, 12.0, 3);
  pts.insert(pts.end(), sparse.begin(), sparse.end());
  NeighborConfig c;
  c.k_max = 30;
  c.k_min = 10;
  for (double voxel : {0.25, 1.0, 3.0}) {
    const VoxelGrid grid(pts, {}, voxel);
    const auto kernels = SelectKernels(grid, pts, KernelConfig{voxel, 1});
    const Neighborhoods nb =
        FindNeighborhoods(grid, kernels, NeighborhoodMode::kAdaptiveKnn, c, pts.size());
    ASSERT_EQ(nb.size(), kernels.size());
    std::size_t checked = 0;
    for (std::size_t i = 0; i < kernels.size(); i += 7) {
      if (nb.count(i) == 0) continue;  // beyond the widest shell: left empty by design
      const auto truth = BruteKnn(pts, kernels[i].center, 30);
      ASSERT_EQ(nb.count(i), 30u);
      for (std::size_t j = 0; j < 30; ++j)
        EXPECT_NEAR(nb.sq_dist[nb.offsets[i] + j], truth[j].first, 1e-5 * (1.0 + truth[j].first))
            << voxel << " " << i;  // float coordinates in the search
      ++checked;
    }
    EXPECT_GT(checked, 5u);
  }
}

TEST(Neighbors, RadiusModeReturnsEveryPointWithinTheRadius) {
  const auto pts = RandomCloud(8000, 3.0, 4);
  NeighborConfig c;
  c.radius_factor = 1.5;
  c.max_radius_points = 100000;
  const VoxelGrid grid(pts, {}, 0.5);
  const auto kernels = SelectKernels(grid, pts, KernelConfig{0.5, 1});
  const Neighborhoods nb =
      FindNeighborhoods(grid, kernels, NeighborhoodMode::kRadius, c, pts.size());
  for (std::size_t i = 0; i < kernels.size(); i += 11) {
    std::size_t expected = 0;
    for (const auto& p : pts) expected += (p - kernels[i].center).norm() <= 0.75;
    EXPECT_EQ(nb.count(i), expected);
  }
}

std::vector<Eigen::Vector3d> NoisyPlanePatch(
    const Eigen::Vector3d& n, double half, double noise, std::size_t count, std::uint32_t seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-half, half);
  std::normal_distribution<double> g(0.0, noise);
  const Eigen::Vector3d a = n.unitOrthogonal(), b = n.cross(a);
  std::vector<Eigen::Vector3d> pts(count);
  for (auto& p : pts) p = Eigen::Vector3d(1, 2, 3) + u(rng) * a + u(rng) * b + g(rng) * n;
  return pts;
}

PlaneEstimate FitAll(const std::vector<Eigen::Vector3d>& pts, bool weighted, Spectrum s) {
  const Eigen::Vector3d c(1, 2, 3);
  std::vector<std::pair<float, std::uint32_t>> d;
  for (std::uint32_t i = 0; i < pts.size(); ++i)
    d.emplace_back(static_cast<float>((pts[i] - c).squaredNorm()), i);
  std::sort(d.begin(), d.end());
  std::vector<std::uint32_t> idx;
  std::vector<float> sq;
  for (const auto& [dist, i] : d) {
    idx.push_back(i);
    sq.push_back(dist);
  }
  return EstimatePlane(pts, idx.data(), sq.data(), idx.size(), weighted, s);
}

TEST(PlaneFit, RecoversTheNormalOfANoisyPlane) {
  const Eigen::Vector3d n = Eigen::Vector3d(0.2, -0.4, 0.9).normalized();
  const auto pts = NoisyPlanePatch(n, 0.3, 0.01, 400, 5);
  for (bool weighted : {false, true}) {
    const PlaneEstimate e = FitAll(pts, weighted, Spectrum::kCovarianceEigenvalues);
    ASSERT_TRUE(e.valid);
    EXPECT_GT(std::abs(e.normal.dot(n)), std::cos(1.0 * M_PI / 180.0));
    EXPECT_NEAR(e.thickness_m, 0.01, 0.002);
    // Isotropic square patch: lambda0 ~ lambda1 >> lambda2, alpha ~ 1 - 3 lambda2 / sum.
    EXPECT_GT(e.planarity, 0.9);
  }
}

TEST(PlaneFit, DistanceWeightsFollowEquation7) {
  // Three points on a line at distances 0, 1, 2 from the kernel plus one off the line at
  // distance 2 (d_max): weights 1, 1 - sqrt(1/4), 0, 0. Only the first two points count, so the
  // weighted centroid is (1 * 0 + 0.5 * 1) / 1.5.
  const std::vector<Eigen::Vector3d> pts = {{0, 0, 0}, {1, 0, 0}, {2, 0, 0}, {0, 2, 0}};
  const std::uint32_t idx[] = {0, 1, 2, 3};
  const float sq[] = {0.f, 1.f, 4.f, 4.f};
  const PlaneEstimate w = EstimatePlane(pts, idx, sq, 4, true, Spectrum::kCovarianceEigenvalues);
  EXPECT_NEAR(w.centroid.x(), 0.5 / 1.5, 1e-12);
  EXPECT_NEAR(w.centroid.y(), 0.0, 1e-12);
  const PlaneEstimate u = EstimatePlane(pts, idx, sq, 4, false, Spectrum::kCovarianceEigenvalues);
  EXPECT_NEAR(u.centroid.x(), 0.75, 1e-12);
  EXPECT_NEAR(u.centroid.y(), 0.5, 1e-12);
}

TEST(PlaneFit, PlanarityEquation8OnEitherSpectrum) {
  // Elongated patch: lambda1 = lambda0 / 4 (half-widths 1 and 0.5), no noise.
  std::vector<Eigen::Vector3d> pts;
  for (int i = -20; i <= 20; ++i)
    for (int j = -20; j <= 20; ++j) pts.emplace_back(1 + i / 20.0, 2 + j / 40.0, 3);
  const PlaneEstimate eig = FitAll(pts, false, Spectrum::kCovarianceEigenvalues);
  const PlaneEstimate sv = FitAll(pts, false, Spectrum::kPointSingularValues);
  EXPECT_NEAR(eig.planarity, 2.0 * 0.25 / 1.25, 1e-3);  // 0.40
  EXPECT_NEAR(sv.planarity, 2.0 * 0.5 / 1.5, 1e-3);     // 0.67
  EXPECT_NEAR(sv.spectrum(0), std::sqrt(eig.spectrum(0)), 1e-12);
  // A line and a blob are not planes.
  std::vector<Eigen::Vector3d> line, blob;
  std::mt19937 rng(1);
  std::normal_distribution<double> g(0, 0.3);
  for (int i = 0; i < 100; ++i) {
    line.emplace_back(1 + i * 0.01, 2 + 0.001 * g(rng), 3 + 0.001 * g(rng));
    blob.emplace_back(1 + g(rng), 2 + g(rng), 3 + g(rng));
  }
  EXPECT_LT(FitAll(line, false, Spectrum::kCovarianceEigenvalues).planarity, 0.05);
  EXPECT_LT(FitAll(blob, false, Spectrum::kCovarianceEigenvalues).planarity, 0.4);
}

TEST(PlaneFit, FiltersCountTheirRejections) {
  std::vector<Eigen::Vector3d> pts;
  Neighborhoods nb;
  // Row 0: a good plane; row 1: a line.
  const auto plane = NoisyPlanePatch(Eigen::Vector3d::UnitZ(), 0.3, 0.005, 50, 7);
  for (std::size_t i = 0; i < 50; ++i) {
    pts.push_back(plane[i]);
    nb.index.push_back(static_cast<std::uint32_t>(i));
    nb.sq_dist.push_back(static_cast<float>(i) * 0.001f);
  }
  nb.offsets.push_back(50);
  for (std::size_t i = 0; i < 50; ++i) {
    pts.emplace_back(static_cast<double>(i) * 0.01, 0, 0);
    nb.index.push_back(static_cast<std::uint32_t>(50 + i));
    nb.sq_dist.push_back(static_cast<float>(i) * 0.001f);
  }
  nb.offsets.push_back(100);
  PlaneFitConfig c;
  c.min_planarity = 0.5;
  PlaneFitStats s;
  const auto planes = FitPlanes(pts, nb, c, &s);
  ASSERT_EQ(planes.size(), 1u);
  EXPECT_EQ(planes[0].neighborhood, 0u);
  EXPECT_EQ(s.candidates, 2u);
  EXPECT_EQ(s.planarity, 1u);
}

TEST(Homogenize, NormalAndItsOppositeShareABin) {
  EXPECT_EQ(NumNormalBins(10.0), 18 * 36);
  std::mt19937 rng(3);
  std::normal_distribution<double> g;
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d n = Eigen::Vector3d(g(rng), g(rng), g(rng)).normalized();
    EXPECT_EQ(NormalBin(n, 10.0), NormalBin(-n, 10.0));
  }
  EXPECT_EQ(NormalBin(Eigen::Vector3d::UnitZ(), 10.0), NormalBin(-Eigen::Vector3d::UnitZ(), 10.0));
  EXPECT_NE(NormalBin(Eigen::Vector3d::UnitX(), 10.0), NormalBin(Eigen::Vector3d::UnitY(), 10.0));
}

TEST(Homogenize, CapsOverFullBinsAtTheMeanCount) {
  // 90 floor planes, 6 on a wall, 3 on another wall: mean of the 3 bins = 33.
  std::vector<Plane> planes;
  const auto add = [&](const Eigen::Vector3d& n, int count) {
    for (int i = 0; i < count; ++i) {
      Plane p;
      p.normal = n;
      planes.push_back(p);
    }
  };
  add(Eigen::Vector3d::UnitZ(), 90);
  add(Eigen::Vector3d::UnitX(), 6);
  add(Eigen::Vector3d::UnitY(), 3);
  HomogenizeStats s;
  const auto sel = Homogenize(planes, HomogenizeConfig{}, 11, &s);
  EXPECT_EQ(s.occupied_bins, 3u);
  EXPECT_EQ(s.cap, 33u);
  EXPECT_EQ(sel.size(), 33u + 6u + 3u);
  std::size_t floor = 0;
  for (auto i : sel) floor += i < 90;
  EXPECT_EQ(floor, 33u);
  EXPECT_EQ(sel, Homogenize(planes, HomogenizeConfig{}, 11, nullptr));  // seeded
  EXPECT_NE(sel, Homogenize(planes, HomogenizeConfig{}, 12, nullptr));
  HomogenizeConfig off;
  off.enabled = false;
  EXPECT_EQ(Homogenize(planes, off, 11, nullptr).size(), planes.size());
}

TEST(Correspondences, AngleGapIsWrapAware) {
  const double gap = 60.0 * M_PI / 180.0;
  EXPECT_FALSE(AnglesApart(350.0 * M_PI / 180.0, 10.0 * M_PI / 180.0, gap));  // 20 deg apart
  EXPECT_TRUE(AnglesApart(0.0, 90.0 * M_PI / 180.0, gap));
  EXPECT_FALSE(AnglesApart(0.1, 0.1 + 2.0 * M_PI, gap));  // one turn later: same angle
  EXPECT_TRUE(AnglesApart(0.0, 179.0 * M_PI / 180.0, gap));
}

TEST(Correspondences, PairsRespectTheGapAndNeverRepeat) {
  PreparedScan scan;
  Neighborhoods nb;
  for (int i = 0; i < 40; ++i) {
    scan.p_lidar.emplace_back(i, 0, 0);
    scan.theta.push_back(i * 0.2);  // spans 7.8 rad: wraps
    nb.index.push_back(static_cast<std::uint32_t>(i));
    nb.sq_dist.push_back(static_cast<float>(i));
  }
  nb.offsets.push_back(40);
  std::vector<Plane> planes(1);
  const std::vector<std::uint32_t> selected = {0};
  for (PairStrategy strategy : {PairStrategy::kStar, PairStrategy::kRandom}) {
    CorrespondenceConfig c;
    c.pairing = strategy;
    c.pairs_per_point = 2;
    const auto pairs = BuildPairs(planes, selected, nb, scan, c, 5);
    ASSERT_FALSE(pairs.empty());
    std::set<std::pair<std::uint32_t, std::uint32_t>> seen;
    for (const auto& p : pairs) {
      EXPECT_TRUE(AnglesApart(scan.theta[p.m], scan.theta[p.n], 60.0 * M_PI / 180.0));
      EXPECT_TRUE(seen.insert({std::min(p.m, p.n), std::max(p.m, p.n)}).second);
      if (strategy == PairStrategy::kStar) {
        EXPECT_EQ(p.m, 0u);
      }
    }
  }
}

TEST(Preprocess, DropsPointsOutsideRangeAndEncoderSpan) {
  EncoderSamples enc;
  for (int i = 0; i <= 100; ++i) {
    enc.times.push_back(10.0 + i * 0.01);
    enc.angles.push_back(i * 0.01);
  }
  const MotorTrajectory motor(enc, MotorModel{});
  Scan scan;
  const auto add = [&](const Eigen::Vector3d& p, double t) {
    scan.points.push_back(p);
    scan.times.push_back(t);
  };
  add({5, 0, 0}, 10.5);    // kept
  add({0.2, 0, 0}, 10.5);  // too close
  add({50, 0, 0}, 10.5);   // too far
  add({5, 0, 0}, 9.0);     // before the encoder
  add({5, 0, 0}, 10.995);  // inside the span but within the time-offset margin
  add({NAN, 0, 0}, 10.5);  // non-finite
  PreprocessStats s;
  const PreparedScan p = Preprocess(scan, motor, 0.0, 0.01, PreprocessConfig{}, Extrinsic{}, &s);
  ASSERT_EQ(p.size(), 1u);
  EXPECT_EQ(s.range, 2u);
  EXPECT_EQ(s.no_encoder, 2u);
  EXPECT_EQ(s.nonfinite, 1u);
  EXPECT_NEAR(p.theta[0], 0.5, 1e-12);
  EXPECT_NEAR(p.omega[0], 1.0, 1e-9);
}

TEST(Assemble, MapsPointsWithEquation1) {
  PreparedScan scan;
  scan.p_lidar = {{1, 2, 3}, {-4, 0.5, 2}};
  scan.theta = {0.0, M_PI / 2.0};
  scan.cos_theta = {1.0, std::cos(M_PI / 2.0)};
  scan.sin_theta = {0.0, 1.0};
  const Eigen::Matrix3d R =
      Eigen::AngleAxisd(-M_PI / 3.0, Eigen::Vector3d::UnitY()).toRotationMatrix();
  const Eigen::Vector3d t(0.1, 0.2, 0.3);
  std::vector<Eigen::Vector3d> out;
  AssembleBase(scan, R, t, &out);
  for (std::size_t i = 0; i < 2; ++i) {
    const Eigen::Vector3d expected =
        Eigen::AngleAxisd(scan.theta[i], Eigen::Vector3d::UnitZ()) * (R * scan.p_lidar[i] + t);
    EXPECT_LT((out[i] - expected).norm(), 1e-12);
  }
}

}  // namespace
}  // namespace limo

namespace limo {
namespace {

Scan LineScan(std::size_t n, double t0, double dt) {
  Scan s;
  for (std::size_t i = 0; i < n; ++i) {
    s.points.emplace_back(1.0 + static_cast<double>(i), 0.0, 0.0);
    s.times.push_back(t0 + dt * static_cast<double>(i));
    s.intensity.push_back(static_cast<float>(i));
  }
  return s;
}

MotorTrajectory Encoder(double t0, double t1) {
  EncoderSamples e;
  for (double t = t0; t <= t1 + 1e-12; t += 0.01) {
    e.times.push_back(t);
    e.angles.push_back(2.0 * t);
  }
  return MotorTrajectory(e, MotorModel{});
}

TEST(Window, SelectsStartDurationAndTheFirstPoints) {
  const Scan s = LineScan(100, 10.0, 0.1);  // 10.0 .. 19.9 s
  InputConfig c;
  c.max_points = 0;
  EXPECT_EQ(SelectWindow(s, c).size(), 100u);
  c.max_points = 7;
  const Scan first = SelectWindow(s, c);
  ASSERT_EQ(first.size(), 7u);
  EXPECT_EQ(first.times.back(), s.times[6]);
  EXPECT_EQ(first.intensity.back(), 6.0f);
  c.max_points = 0;
  c.start_s = 2.05;
  c.duration_s = 1.0;
  const Scan mid = SelectWindow(s, c);
  ASSERT_EQ(mid.size(), 10u);  // 12.1 .. 13.0
  EXPECT_DOUBLE_EQ(mid.times.front(), s.times[21]);
  c.max_points = 4;
  EXPECT_EQ(SelectWindow(s, c).size(), 4u);
  // origin: an explicit t0 instead of the first point's time
  c = InputConfig{};
  c.start_s = 1.0;
  EXPECT_EQ(SelectWindow(s, c, 18.95).size(), 0u);
  EXPECT_EQ(SelectWindow(s, c, 9.95).size(), 90u);  // from 10.95 s
}

TEST(Window, CoverageNamesBothSpans) {
  const Scan s = LineScan(100, 10.0, 0.1);  // 10.0 .. 19.9 s
  const MotorTrajectory full = Encoder(9.0, 21.0);
  EXPECT_NO_THROW(CheckCoverage(s, full, 0.0, 0.01));
  const Coverage half = MeasureCoverage(s, Encoder(9.0, 14.95), 0.0);
  EXPECT_EQ(half.points, 100u);
  EXPECT_EQ(half.before, 0u);
  EXPECT_EQ(half.after, 50u);
  EXPECT_DOUBLE_EQ(half.uncovered_fraction(), 0.5);
  try {
    CheckCoverage(s, Encoder(9.0, 14.95), 0.0, 0.01);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), ErrorCode::kInvalidInput);
    const std::string m = e.what();
    EXPECT_NE(m.find("does not cover"), std::string::npos) << m;
    EXPECT_NE(m.find("10.000000..19.900000"), std::string::npos) << m;
    EXPECT_NE(m.find("50 of 100"), std::string::npos) << m;
  }
  EXPECT_NO_THROW(CheckCoverage(s, Encoder(9.0, 14.95), 0.0, 0.6));  // the limit is a setting
  // the time offset shifts the lookup
  std::size_t after = 0;
  for (double t : s.times) after += t + 5.0 > full.end_time() ? 1 : 0;
  EXPECT_GT(after, 30u);
  EXPECT_EQ(MeasureCoverage(s, full, 5.0).after, after);
  // disjoint spans: a clock problem, said so
  try {
    CheckCoverage(s, Encoder(1000.0, 1010.0), 0.0, 0.01);
    ADD_FAILURE() << "no error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("different clocks"), std::string::npos) << e.what();
  }
}

TEST(Assemble, ScanIntoTheBaseFrameFollowsEquation1) {
  const Scan s = LineScan(20, 10.0, 0.1);
  Rig rig;
  rig.extrinsic.pitch_rad = 0.3;
  rig.extrinsic.translation = {0.1, -0.2, 0.05};
  const MotorTrajectory motor = Encoder(10.05, 12.0);  // the first point has no angle
  std::size_t dropped = 0;
  std::vector<std::uint32_t> kept;
  const Scan b = AssembleScan(s, motor, rig, 0.1, &dropped, &kept);
  EXPECT_EQ(dropped, 1u);
  ASSERT_EQ(b.size(), 19u);
  EXPECT_EQ(kept.front(), 1u);
  for (std::size_t k = 0; k < b.size(); ++k) {
    const std::size_t i = kept[k];
    double theta = 0, omega = 0;
    ASSERT_TRUE(motor.Interpolate(s.times[i], 0.1, &theta, &omega));
    const Eigen::Vector3d want = RotZ(theta) * (rig.extrinsic.Transform() * s.points[i]);
    EXPECT_LT((b.points[k] - want).norm(), 1e-12);
    EXPECT_EQ(b.times[k], s.times[i]);
    EXPECT_EQ(b.intensity[k], s.intensity[i]);
  }
}

}  // namespace
}  // namespace limo
