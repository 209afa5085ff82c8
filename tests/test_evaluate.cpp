// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
//
// Tests of the evaluation (paper Sec. V-B): the plane-fitting metric on planes with known noise,
// automatic region finding, the regions file, the shared selection across rigs on a simulated
// recording, and the truth comparison in the rig's gauge.

#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "limo/core/error.hpp"
#include "limo/core/types.hpp"
#include "limo/eval/evaluate.hpp"
#include "limo/pipeline/assemble.hpp"
#include "limo/pipeline/motor.hpp"
#include "limo/sim/simulate.hpp"

namespace limo {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

std::string ErrorOf(const std::function<void()>& f, ErrorCode code) {
  try {
    f();
  } catch (const Error& e) {
    EXPECT_EQ(e.code(), code) << e.what();
    return e.what();
  }
  ADD_FAILURE() << "no limo::Error thrown";
  return "";
}

std::string TempDir(const std::string& tag) {
  const std::string dir = testing::TempDir() + "limo_evaluate_" + tag;
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

void WriteFile(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

double AngleDeg(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::acos(std::clamp(std::abs(a.normalized().dot(b.normalized())), 0.0, 1.0)) / kDeg;
}

/// A unit right-handed basis (u, v, n) with normal n.
Eigen::Matrix3d BasisFor(const Eigen::Vector3d& n_in) {
  const Eigen::Vector3d n = n_in.normalized();
  const Eigen::Vector3d a =
      std::abs(n.x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  const Eigen::Vector3d u = (a - a.dot(n) * n).normalized();
  Eigen::Matrix3d m;
  m.col(0) = u;
  m.col(1) = n.cross(u);
  m.col(2) = n;
  return m;
}

// ---------------------------------------------------------------------------------------------
// A tiny recording: a spinning motor with a linear encoder (interpolation is exact), points
// given in B and mapped back to L with the inverse of eq. 1 for a known rig.
// ---------------------------------------------------------------------------------------------

constexpr double kOmega = 1.3;  // [rad/s]

EncoderSamples LinearEncoder(double t0, double t1) {
  EncoderSamples e;
  for (double t = t0; t <= t1 + 1e-9; t += 0.01) {
    e.times.push_back(t);
    e.angles.push_back(kOmega * t);
  }
  return e;
}

Rig TestRig() {
  Rig rig;
  rig.extrinsic.roll_rad = 20.0 * kDeg;
  rig.extrinsic.pitch_rad = -55.0 * kDeg;
  rig.extrinsic.yaw_rad = 5.0 * kDeg;
  rig.extrinsic.translation = Eigen::Vector3d(0.05, -0.02, 0.1);
  return rig;
}

/// Appends base-frame point p_B at time t to `scan` in the LiDAR frame of `rig`.
void AddPoint(const Eigen::Vector3d& p_base, double t, const Rig& rig, Scan* scan) {
  const double theta = kOmega * (t + rig.motor.time_offset_s);
  const Eigen::Vector3d p_motor = RotZ(-theta) * p_base;
  scan->points.push_back(rig.extrinsic.Transform().inverse() * p_motor);
  scan->times.push_back(t);
}

/// n points uniformly on a size x size patch of the plane through `center` with normal n, with
/// Gaussian noise sigma along the normal; times spread over [0, 10).
void AddPlane(const Eigen::Vector3d& center,
              const Eigen::Vector3d& normal,
              double size,
              double sigma,
              std::size_t n,
              std::uint64_t seed,
              const Rig& rig,
              Scan* scan) {
  const Eigen::Matrix3d B = BasisFor(normal);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(-0.5 * size, 0.5 * size), T(0.0, 10.0);
  std::normal_distribution<double> N(0.0, sigma);
  for (std::size_t i = 0; i < n; ++i) {
    const double a = U(rng), b = U(rng), d = N(rng);
    AddPoint(center + a * B.col(0) + b * B.col(1) + d * B.col(2), T(rng), rig, scan);
  }
}

PlaneRegion BoxAround(const std::string& name,
                      const Eigen::Vector3d& center,
                      const Eigen::Vector3d& normal,
                      double size) {
  PlaneRegion r;
  r.name = name;
  r.center = center;
  r.axes = BasisFor(normal);
  r.half_size = Eigen::Vector3d(0.5 * size + 0.01, 0.5 * size + 0.01, 0.2);
  return r;
}

TEST(PlaneRegion, ContainsIsAnOrientedBoxTest) {
  PlaneRegion r;
  r.center = Eigen::Vector3d(1.0, 2.0, 3.0);
  r.axes = Eigen::AngleAxisd(30.0 * kDeg, Eigen::Vector3d(1.0, 1.0, 0.0).normalized())
               .toRotationMatrix();
  r.half_size = Eigen::Vector3d(2.0, 1.0, 0.1);
  const auto at = [&](double a, double b, double c) {
    return Eigen::Vector3d(r.center + a * r.axes.col(0) + b * r.axes.col(1) + c * r.axes.col(2));
  };
  EXPECT_TRUE(r.Contains(r.center));
  EXPECT_TRUE(r.Contains(at(1.99, -0.99, 0.099)));
  EXPECT_TRUE(r.Contains(at(-1.99, 0.99, -0.099)));
  EXPECT_FALSE(r.Contains(at(2.01, 0.0, 0.0)));
  EXPECT_FALSE(r.Contains(at(0.0, -1.01, 0.0)));
  EXPECT_FALSE(r.Contains(at(0.0, 0.0, 0.101)));
  EXPECT_FALSE(r.Contains(at(0.0, 0.0, -0.101)));
  // An axis-aligned test would accept this point (inside the box's axis-aligned hull).
  EXPECT_FALSE(r.Contains(at(1.9, 0.9, 0.3)));
}

// ---------------------------------------------------------------------------------------------
// The metric
// ---------------------------------------------------------------------------------------------

TEST(EvaluateRigs, MetricOnPlanesWithKnownNoise) {
  const Rig rig = TestRig();
  Scan scan;
  const double s1 = 0.01, s2 = 0.03;
  const Eigen::Vector3d c1(0.0, 0.0, -1.5), n1 = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d c2(4.0, 1.0, 0.5), n2 = Eigen::Vector3d(-1.0, 0.4, 0.7).normalized();
  AddPlane(c1, n1, 4.0, s1, 30000, 1, rig, &scan);
  AddPlane(c2, n2, 3.0, s2, 10000, 2, rig, &scan);
  const MotorTrajectory motor(LinearEncoder(-1.0, 11.0), rig.motor);
  EvaluationConfig config;
  config.max_region_points = 100000;
  const std::vector<PlaneRegion> regions = {BoxAround("floor", c1, n1, 4.0),
                                            BoxAround("tilted", c2, n2, 3.0)};
  const RegionSelection sel = SelectRegionPoints(scan, motor, rig, regions, config);
  ASSERT_EQ(sel.members.size(), 2u);
  EXPECT_EQ(sel.members[0].size(), 30000u);
  EXPECT_EQ(sel.members[1].size(), 10000u);
  const auto evals = EvaluateRigs(scan, motor, sel, {{"rig", rig}}, nullptr, config);
  ASSERT_EQ(evals.size(), 1u);
  const RigEvaluation& e = evals[0];
  EXPECT_EQ(e.label, "rig");
  ASSERT_EQ(e.regions.size(), 2u);
  const RegionError& r1 = e.regions[0];
  const RegionError& r2 = e.regions[1];
  EXPECT_EQ(r1.name, "floor");
  EXPECT_EQ(r2.name, "tilted");
  EXPECT_EQ(r1.points, 30000u);
  EXPECT_EQ(r2.points, 10000u);
  // Sample variance of N Gaussian draws: relative 1-sigma sqrt(2 / N) (0.8 % and 1.4 %).
  EXPECT_NEAR(r1.mse_m2 / (s1 * s1), 1.0, 0.04);
  EXPECT_NEAR(r2.mse_m2 / (s2 * s2), 1.0, 0.05);
  EXPECT_NEAR(r1.rms_m / s1, 1.0, 0.02);
  EXPECT_NEAR(r2.rms_m / s2, 1.0, 0.025);
  EXPECT_DOUBLE_EQ(r1.rms_m * r1.rms_m, r1.mse_m2);
  EXPECT_LT(AngleDeg(r1.normal, n1), 0.05);
  EXPECT_LT(AngleDeg(r2.normal, n2), 0.2);
  EXPECT_GT(r1.normal.dot(n1), 0.0);  // oriented like the box's normal
  EXPECT_GT(r2.normal.dot(n2), 0.0);
  const double weighted = (30000.0 * r1.mse_m2 + 10000.0 * r2.mse_m2) / 40000.0;
  EXPECT_NEAR(e.mean_mse_m2, weighted, 1e-15);
  EXPECT_NEAR(e.mean_region_mse_m2, 0.5 * (r1.mse_m2 + r2.mse_m2), 1e-15);
  ASSERT_EQ(e.distances.size(), 40000u);
  double sum = 0.0, sq = 0.0;
  for (std::size_t i = 0; i < 30000; ++i) {
    sum += e.distances[i];
    sq += static_cast<double>(e.distances[i]) * e.distances[i];
  }
  EXPECT_NEAR(sum / 30000.0, 0.0, 1e-6);
  EXPECT_NEAR(sq / 30000.0, r1.mse_m2, 1e-3 * r1.mse_m2);
  EXPECT_FALSE(e.truth_error.has_value());
}

TEST(EvaluateRigs, WrongRigSmearsThePlane) {
  // A plane seen under a wrong extrinsic: the spin smears it and the error grows with the error.
  const Rig rig = TestRig();
  Scan scan;
  AddPlane(
      Eigen::Vector3d(0.0, 0.0, -1.5), Eigen::Vector3d::UnitZ(), 6.0, 0.005, 20000, 3, rig, &scan);
  AddPlane(
      Eigen::Vector3d(3.5, 0.0, 0.0), Eigen::Vector3d::UnitX(), 5.0, 0.005, 20000, 4, rig, &scan);
  const MotorTrajectory motor(LinearEncoder(-1.0, 11.0), rig.motor);
  EvaluationConfig config;
  const std::vector<PlaneRegion> regions = {
      BoxAround("floor", Eigen::Vector3d(0.0, 0.0, -1.5), Eigen::Vector3d::UnitZ(), 6.0)};
  const RegionSelection sel = SelectRegionPoints(scan, motor, rig, regions, config);
  Rig small = rig, large = rig;
  small.extrinsic.roll_rad += 0.2 * kDeg;
  large.extrinsic.roll_rad += 1.0 * kDeg;
  const auto evals = EvaluateRigs(
      scan, motor, sel, {{"true", rig}, {"small", small}, {"large", large}}, &rig, config);
  ASSERT_EQ(evals.size(), 3u);
  EXPECT_LT(evals[0].mean_mse_m2, evals[1].mean_mse_m2);
  EXPECT_LT(evals[1].mean_mse_m2, evals[2].mean_mse_m2);
  EXPECT_GT(evals[2].mean_mse_m2, 10.0 * evals[0].mean_mse_m2);
  for (const auto& e : evals) EXPECT_EQ(e.regions[0].points, sel.members[0].size());
  ASSERT_TRUE(evals[1].truth_error.has_value());
  EXPECT_NEAR(evals[1].truth_error->roll_deg, 0.2, 1e-9);
  EXPECT_NEAR(evals[2].truth_error->roll_deg, 1.0, 1e-9);
}

TEST(EvaluateRigs, BadSelectionsAndSkippedPoints) {
  const Rig rig = TestRig();
  Scan scan;
  const Eigen::Vector3d c(0.0, 0.0, -1.5), n = Eigen::Vector3d::UnitZ();
  AddPlane(c, n, 4.0, 0.01, 2000, 5, rig, &scan);
  // Encoder covering only half of the points' times: the others are skipped.
  const MotorTrajectory motor(LinearEncoder(-1.0, 5.0), rig.motor);
  EvaluationConfig config;
  RegionSelection sel;
  sel.regions = {BoxAround("floor", c, n, 4.0), BoxAround("empty", c, n, 4.0)};
  sel.members.resize(2);
  for (std::uint32_t i = 0; i < scan.size(); ++i) sel.members[0].push_back(i);
  const auto e = EvaluateRigs(scan, motor, sel, {{"rig", rig}}, nullptr, config);
  std::size_t covered = 0;
  for (double t : scan.times) covered += t <= 5.0 ? 1 : 0;
  EXPECT_EQ(e[0].regions[0].points, covered);
  EXPECT_EQ(e[0].regions[1].points, 0u);
  EXPECT_EQ(e[0].regions[1].name, "empty");
  EXPECT_DOUBLE_EQ(e[0].mean_mse_m2, e[0].regions[0].mse_m2);  // empty regions don't count
  EXPECT_DOUBLE_EQ(e[0].mean_region_mse_m2, e[0].regions[0].mse_m2);
  EXPECT_EQ(e[0].distances.size(), covered);

  RegionSelection bad = sel;
  bad.members.pop_back();
  ErrorOf(
      [&] {
        EvaluateRigs(scan, motor, bad, {{"rig", rig}}, nullptr, config);
      },
      ErrorCode::kInvalidInput);
  bad = sel;
  bad.members[1].push_back(static_cast<std::uint32_t>(scan.size()));
  ErrorOf(
      [&] {
        EvaluateRigs(scan, motor, bad, {{"rig", rig}}, nullptr, config);
      },
      ErrorCode::kInvalidInput);
  bad = sel;
  bad.members[0].clear();
  ErrorOf(
      [&] {
        EvaluateRigs(scan, motor, bad, {{"rig", rig}}, nullptr, config);
      },
      ErrorCode::kInvalidInput);
}

TEST(SelectRegionPoints, SeededSubsampleAndSmallRegions) {
  const Rig rig = TestRig();
  Scan scan;
  const Eigen::Vector3d c(0.0, 0.0, -1.5), n = Eigen::Vector3d::UnitZ();
  AddPlane(c, n, 4.0, 0.01, 5000, 6, rig, &scan);
  const MotorTrajectory motor(LinearEncoder(-1.0, 11.0), rig.motor);
  PlaneRegion tiny = BoxAround("tiny", c, n, 0.02);  // a handful of points at most
  const std::vector<PlaneRegion> regions = {BoxAround("floor", c, n, 4.0), tiny};
  EvaluationConfig config;
  const RegionSelection all = SelectRegionPoints(scan, motor, rig, regions, config);
  ASSERT_EQ(all.regions.size(), 2u);
  EXPECT_EQ(all.regions[1].name, "tiny");
  EXPECT_EQ(all.members[0].size(), 5000u);
  EXPECT_TRUE(all.members[1].empty());
  config.max_region_points = 700;
  const RegionSelection a = SelectRegionPoints(scan, motor, rig, regions, config);
  const RegionSelection b = SelectRegionPoints(scan, motor, rig, regions, config);
  config.seed = 2;
  const RegionSelection c2 = SelectRegionPoints(scan, motor, rig, regions, config);
  ASSERT_EQ(a.members[0].size(), 700u);
  EXPECT_TRUE(std::is_sorted(a.members[0].begin(), a.members[0].end()));
  EXPECT_EQ(std::adjacent_find(a.members[0].begin(), a.members[0].end()), a.members[0].end());
  EXPECT_EQ(a.members[0], b.members[0]);
  EXPECT_NE(a.members[0], c2.members[0]);
  EXPECT_EQ(c2.members[0].size(), 700u);
  // Spread over the whole index range, not the first 700.
  EXPECT_GT(a.members[0].back(), 4000u);
  EXPECT_LT(a.members[0].front(), 1000u);
  config.max_region_points = 5;
  ErrorOf([&] { SelectRegionPoints(scan, motor, rig, regions, config); },
          ErrorCode::kInvalidConfig);
}

// ---------------------------------------------------------------------------------------------
// Region finding
// ---------------------------------------------------------------------------------------------

struct Face {
  Eigen::Vector3d normal;
  std::vector<Eigen::Vector3d> points;
};

/// A room [lo, hi] with `per_face[k]` points on each face (x-, x+, y-, y+, floor, ceiling),
/// Gaussian noise sigma, plus uniform clutter inside.
struct Room {
  std::vector<Face> faces;
  std::vector<Eigen::Vector3d> cloud;
};

Room MakeRoom(const std::array<std::size_t, 6>& per_face, std::size_t clutter, std::uint64_t seed) {
  const Eigen::Vector3d lo(-3.7, -2.85, -1.3), hi(4.2, 3.35, 1.9);
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 0.005);
  Room room;
  for (int k = 0; k < 6; ++k) {
    const int axis = k / 2;
    Face f;
    f.normal = Eigen::Vector3d::Zero();
    f.normal[axis] = 1.0;
    for (std::size_t i = 0; i < per_face[k]; ++i) {
      Eigen::Vector3d p;
      for (int j = 0; j < 3; ++j) p[j] = lo[j] + U(rng) * (hi[j] - lo[j]);
      p[axis] = (k % 2 == 0 ? lo[axis] : hi[axis]) + N(rng);
      f.points.push_back(p);
      room.cloud.push_back(p);
    }
    room.faces.push_back(std::move(f));
  }
  for (std::size_t i = 0; i < clutter; ++i) {
    Eigen::Vector3d p;
    for (int j = 0; j < 3; ++j) p[j] = lo[j] + 0.2 + U(rng) * (hi[j] - lo[j] - 0.4);
    room.cloud.push_back(p);
  }
  std::shuffle(room.cloud.begin(), room.cloud.end(), rng);
  return room;
}

constexpr std::array<std::size_t, 6> kFaces = {5000, 5000, 6000, 6000, 9000, 8000};

/// The face whose normal is within 1 deg of the region's, or -1.
int MatchFace(const Room& room, const PlaneRegion& r) {
  for (std::size_t k = 0; k < room.faces.size(); ++k) {
    const Face& f = room.faces[k];
    if (AngleDeg(r.axes.col(2), f.normal) > 1.0) continue;
    std::size_t in = 0;
    for (const auto& p : f.points) in += r.Contains(p) ? 1 : 0;
    if (in > f.points.size() / 2) return static_cast<int>(k);
  }
  return -1;
}

bool SameRegions(const std::vector<PlaneRegion>& a, const std::vector<PlaneRegion>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (a[i].name != b[i].name || a[i].center != b[i].center || a[i].axes != b[i].axes ||
        a[i].half_size != b[i].half_size) {
      return false;
    }
  }
  return true;
}

TEST(FindPlaneRegions, FindsTheSixFacesOfARoom) {
  const Room room = MakeRoom(kFaces, 2000, 7);
  EvaluationConfig config;
  const std::vector<PlaneRegion> regions = FindPlaneRegions(room.cloud, config);
  ASSERT_EQ(regions.size(), 6u);
  std::vector<int> seen(6, 0);
  for (std::size_t i = 0; i < regions.size(); ++i) {
    const PlaneRegion& r = regions[i];
    EXPECT_EQ(r.name, "r" + std::to_string(i + 1));
    // Orthonormal, right-handed, the normal facing the origin (inside the room).
    EXPECT_LT((r.axes.transpose() * r.axes - Eigen::Matrix3d::Identity()).norm(), 1e-12);
    EXPECT_NEAR(r.axes.determinant(), 1.0, 1e-12);
    EXPECT_LT(r.axes.col(2).dot(r.center), 0.0);
    EXPECT_DOUBLE_EQ(r.half_size.z(), config.box_half_thickness_m);
    EXPECT_GE(4.0 * r.half_size.x() * r.half_size.y(), config.min_region_area_m2);
    EXPECT_GE(r.half_size.x(), r.half_size.y() - 0.5);  // u: the long axis (roughly)
    const int k = MatchFace(room, r);
    ASSERT_GE(k, 0) << r.name;
    ++seen[static_cast<std::size_t>(k)];
    const Face& f = room.faces[static_cast<std::size_t>(k)];
    EXPECT_LT(AngleDeg(r.axes.col(2), f.normal), 1.0);
    std::size_t in = 0;
    for (const auto& p : f.points) in += r.Contains(p) ? 1 : 0;
    // The box covers the face but a margin of box_half_thickness_m along its border ...
    EXPECT_GT(static_cast<double>(in), 0.8 * static_cast<double>(f.points.size())) << r.name;
    for (int a = 0; a < 2; ++a) {  // ... and no more
      double lo = 1e9, hi = -1e9;
      for (const auto& p : f.points) {
        lo = std::min(lo, r.axes.col(a).dot(p - r.center));
        hi = std::max(hi, r.axes.col(a).dot(p - r.center));
      }
      EXPECT_NEAR(r.half_size[a], 0.5 * (hi - lo) - config.box_half_thickness_m, 0.03) << r.name;
      EXPECT_NEAR(0.5 * (hi + lo), 0.0, 0.03) << r.name;
    }
    // ... and no point of any other face.
    for (std::size_t j = 0; j < room.faces.size(); ++j) {
      if (static_cast<int>(j) == k) continue;
      std::size_t other = 0;
      for (const auto& p : room.faces[j].points) other += r.Contains(p) ? 1 : 0;
      EXPECT_EQ(other, 0u) << r.name << " holds points of face " << j;
    }
  }
  for (int k = 0; k < 6; ++k) EXPECT_EQ(seen[static_cast<std::size_t>(k)], 1) << "face " << k;
  // Largest first: the floor (9000 points), then the ceiling.
  EXPECT_EQ(MatchFace(room, regions[0]), 4);
  EXPECT_EQ(MatchFace(room, regions[1]), 5);
  // Deterministic.
  EXPECT_TRUE(SameRegions(regions, FindPlaneRegions(room.cloud, config)));
}

TEST(FindPlaneRegions, RespectsMinPointsAndMaxRegions) {
  const Room room = MakeRoom({2500, 2500, 6000, 6000, 9000, 8000}, 1000, 8);
  EvaluationConfig config;
  const std::vector<PlaneRegion> all = FindPlaneRegions(room.cloud, config);
  ASSERT_EQ(all.size(), 6u);
  config.min_region_points = 3000;  // the x walls have fewer points than this
  const std::vector<PlaneRegion> big = FindPlaneRegions(room.cloud, config);
  ASSERT_EQ(big.size(), 4u);
  for (const auto& r : big) {
    const int k = MatchFace(room, r);
    EXPECT_GE(k, 2) << r.name;
  }
  config = EvaluationConfig{};
  config.max_regions = 3;
  const std::vector<PlaneRegion> three = FindPlaneRegions(room.cloud, config);
  EXPECT_TRUE(SameRegions(three, {all[0], all[1], all[2]}));
  config = EvaluationConfig{};
  config.min_region_area_m2 = 30.0;  // only the floor and ceiling (7.9 x 6.2 m) are larger
  const std::vector<PlaneRegion> wide = FindPlaneRegions(room.cloud, config);
  ASSERT_EQ(wide.size(), 2u);
  EXPECT_EQ(MatchFace(room, wide[0]), 4);
  EXPECT_EQ(MatchFace(room, wide[1]), 5);
  EXPECT_TRUE(FindPlaneRegions({}, config).empty());
}

TEST(FindPlaneRegions, CurvedSurfacesGiveNoRegions) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::normal_distribution<double> N(0.0, 0.005);
  std::vector<Eigen::Vector3d> cloud;
  // Spheres.
  for (const auto& [c, radius] : std::vector<std::pair<Eigen::Vector3d, double>>{
           {Eigen::Vector3d(0.3, 0.2, 0.1), 1.5}, {Eigen::Vector3d(6.0, -4.0, 1.0), 2.5}}) {
    for (int i = 0; i < 40000; ++i) {
      const double z = 2.0 * U(rng) - 1.0, a = 2.0 * kPi * U(rng);
      const double s = std::sqrt(1.0 - z * z);
      cloud.push_back(c + (radius + N(rng)) * Eigen::Vector3d(s * std::cos(a), s * std::sin(a), z));
    }
  }
  // Vertical and horizontal cylinders (pipes, columns).
  struct Cyl {
    Eigen::Vector3d base, axis;
    double radius, length;
  };
  for (const Cyl& c :
       {Cyl{{-5.0, 3.0, -2.0}, {0.0, 0.0, 1.0}, 0.5, 6.0},
        Cyl{{5.0, 5.0, -2.0}, {0.0, 0.0, 1.0}, 1.0, 6.0},
        Cyl{{-6.0, -6.0, 2.5}, Eigen::Vector3d(1.0, 0.3, 0.0).normalized(), 0.3, 10.0}}) {
    const Eigen::Matrix3d B = BasisFor(c.axis);
    for (int i = 0; i < 40000; ++i) {
      const double a = 2.0 * kPi * U(rng), h = c.length * U(rng), r = c.radius + N(rng);
      cloud.push_back(c.base + h * c.axis + r * (std::cos(a) * B.col(0) + std::sin(a) * B.col(1)));
    }
  }
  EvaluationConfig config;
  EXPECT_TRUE(FindPlaneRegions(cloud, config).empty());
  // The same scene with a floor added: exactly that one region.
  const Eigen::Vector3d lo(-9.0, -9.0, -2.6);
  for (int i = 0; i < 30000; ++i) {
    cloud.emplace_back(lo.x() + 18.0 * U(rng), lo.y() + 18.0 * U(rng), lo.z() + N(rng));
  }
  const auto regions = FindPlaneRegions(cloud, config);
  ASSERT_EQ(regions.size(), 1u);
  EXPECT_LT(AngleDeg(regions[0].axes.col(2), Eigen::Vector3d::UnitZ()), 0.5);
  EXPECT_GT(regions[0].axes.col(2).z(), 0.0);  // towards the origin, above the floor
  EXPECT_NEAR(regions[0].center.z(), -2.6, 0.01);
}

TEST(FindPlaneRegions, RejectsBadInput) {
  EvaluationConfig config;
  std::vector<Eigen::Vector3d> cloud(100, Eigen::Vector3d::Zero());
  cloud[50].x() = std::nan("");
  ErrorOf([&] { FindPlaneRegions(cloud, config); }, ErrorCode::kInvalidInput);
  cloud[50].x() = 1e12;
  ErrorOf([&] { FindPlaneRegions(cloud, config); }, ErrorCode::kInvalidInput);
  cloud[50].x() = 0.0;
  config.voxel_size_m = 0.0;
  ErrorOf([&] { FindPlaneRegions(cloud, config); }, ErrorCode::kInvalidConfig);
}

// ---------------------------------------------------------------------------------------------
// The regions file
// ---------------------------------------------------------------------------------------------

TEST(Regions, OrientedRoundTripIsExact) {
  const std::string dir = TempDir("roundtrip");
  const std::string path = dir + "/regions.yaml";
  std::vector<PlaneRegion> regions(3);
  regions[0].name = "r1";
  regions[0].center = Eigen::Vector3d(0.1, -2.0 / 3.0, 1e-7);
  regions[0].axes =
      Eigen::AngleAxisd(0.3, Eigen::Vector3d(1.0, 2.0, 3.0).normalized()).toRotationMatrix();
  regions[0].half_size = Eigen::Vector3d(2.5, 1.0 / 3.0, 0.15);
  regions[1].name = "wall: \"north\" #2";  // needs quoting
  regions[1].center = Eigen::Vector3d(12345.678901234567, 3.0, -4.0);
  regions[1].half_size = Eigen::Vector3d(1.0, 2.0, 0.1);
  regions[2].name = "null";
  regions[2].axes = BasisFor(Eigen::Vector3d(0.2, -0.9, 0.1));
  regions[2].half_size = Eigen::Vector3d(3.0, 2.0, 0.2);
  WriteRegions(path, regions);
  EXPECT_TRUE(SameRegions(ReadRegions(path), regions));
  // Atomic write: nothing but the file is left in the directory; a rewrite replaces it.
  WriteRegions(path, {regions[1]});
  EXPECT_TRUE(SameRegions(ReadRegions(path), {regions[1]}));
  std::size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    ++files;
    EXPECT_EQ(entry.path().filename(), "regions.yaml");
  }
  EXPECT_EQ(files, 1u);
  WriteRegions(path, {});
  EXPECT_TRUE(ReadRegions(path).empty());
}

TEST(Regions, FoundRegionsRoundTrip) {
  const Room room = MakeRoom(kFaces, 500, 10);
  const auto regions = FindPlaneRegions(room.cloud, EvaluationConfig{});
  ASSERT_FALSE(regions.empty());
  const std::string path = TempDir("found") + "/regions.yaml";
  WriteRegions(path, regions);
  EXPECT_TRUE(SameRegions(ReadRegions(path), regions));
}

TEST(Regions, MinMaxBoxesAndHandWrittenAxes) {
  const std::string path = TempDir("minmax") + "/regions.yaml";
  WriteFile(path,
            "regions:\n"
            "  - name: floor\n"
            "    min: [-1, -2, -0.1]\n"
            "    max: [3, 2, 0.1]\n"
            "  - min: [0.9, -2, 0]\n"  // no name: r2
            "    max: [1.1, 2, 3]\n"
            "  - {name: side, min: [0, 5, 0], max: [2, 5.2, 1]}\n"
            "  - name: tilted\n"
            "    center: [1, 2, 3]\n"
            "    axes: [[0.7071, 0.7071, 0], [-0.7071, 0.7071, 0], [0, 0, 1]]\n"
            "    half_size: [1, 2, 0.1]\n");
  const auto r = ReadRegions(path);
  ASSERT_EQ(r.size(), 4u);
  EXPECT_EQ(r[0].name, "floor");
  EXPECT_EQ(r[1].name, "r2");
  EXPECT_EQ(r[2].name, "side");
  EXPECT_EQ(r[0].center, Eigen::Vector3d(1.0, 0.0, 0.0));
  EXPECT_EQ(r[0].axes, Eigen::Matrix3d::Identity());
  EXPECT_EQ(r[0].half_size, Eigen::Vector3d(2.0, 2.0, 0.1));
  EXPECT_EQ(r[1].axes.col(2), Eigen::Vector3d::UnitX());  // thinnest axis: x
  EXPECT_EQ(r[2].axes.col(2), Eigen::Vector3d::UnitY());
  for (const auto& g : r) {
    EXPECT_NEAR(g.axes.determinant(), 1.0, 1e-12) << g.name;
    EXPECT_LT((g.axes.transpose() * g.axes - Eigen::Matrix3d::Identity()).norm(), 1e-12);
  }
  EXPECT_NEAR(r[1].half_size.z(), 0.1, 1e-15);
  EXPECT_NEAR(r[1].half_size.x(), 2.0, 1e-15);
  EXPECT_NEAR(r[1].half_size.y(), 1.5, 1e-15);
  EXPECT_TRUE(r[1].Contains(Eigen::Vector3d(1.05, 1.9, 2.9)));
  EXPECT_FALSE(r[1].Contains(Eigen::Vector3d(1.15, 0.0, 1.0)));
  EXPECT_NEAR(r[2].half_size.z(), 0.1, 1e-12);
  EXPECT_TRUE(r[2].Contains(Eigen::Vector3d(1.9, 5.15, 0.9)));
  EXPECT_LT(AngleDeg(r[3].axes.col(0), Eigen::Vector3d(1.0, 1.0, 0.0)), 1e-6);
}

TEST(Regions, BadFilesGiveTheRightErrors) {
  const std::string dir = TempDir("bad");
  ErrorOf([&] { ReadRegions(dir + "/missing.yaml"); }, ErrorCode::kIo);
  ErrorOf([&] { ReadRegions(dir); }, ErrorCode::kIo);
  const std::string ok_box = "    min: [0, 0, 0]\n    max: [1, 1, 0.1]\n";
  const auto check = [&](const std::string& text, ErrorCode code, const std::string& needle) {
    const std::string path = dir + "/r.yaml";
    WriteFile(path, text);
    const std::string what = ErrorOf([&] { ReadRegions(path); }, code);
    EXPECT_NE(what.find(needle), std::string::npos) << what;
    EXPECT_NE(what.find(path), std::string::npos) << what;
  };
  check("regions: [\n", ErrorCode::kParse, "line");
  check("walls: []\n", ErrorCode::kParse, "regions");
  check("regions: 3\n", ErrorCode::kParse, "list");
  check("regions:\n  - 3\n", ErrorCode::kParse, "regions[0]");
  check("regions:\n  - name: a\n" + ok_box +
            "  - name: b\n    center: [0, 0]\n"
            "    axes: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n    half_size: [1, 1, 1]\n",
        ErrorCode::kParse,
        "regions[1] ('b').center");
  check("regions:\n  - name: a\n    min: [0, x, 0]\n    max: [1, 1, 1]\n",
        ErrorCode::kParse,
        "regions[0] ('a').min[1]");
  check("regions:\n  - name: a\n    min: [0, .nan, 0]\n    max: [1, 1, 1]\n",
        ErrorCode::kParse,
        "finite");
  check("regions:\n  - name: a\n    min: [0, 0, 0]\n", ErrorCode::kParse, "both");
  check(
      "regions:\n  - name: a\n" + ok_box + "    center: [0, 0, 0]\n", ErrorCode::kParse, "either");
  check("regions:\n  - name: a\n    center: [0, 0, 0]\n    half_size: [1, 1, 1]\n",
        ErrorCode::kParse,
        "axes");
  check("regions:\n  - name: a\n" + ok_box + "    colour: red\n", ErrorCode::kParse, "colour");
  check("regions:\n  - name: a\n    min: [0, 2, 0]\n    max: [1, 1, 1]\n",
        ErrorCode::kInvalidInput,
        "max[1]");
  check("regions:\n  - name: a\n    min: [0, 0, 0]\n    max: [1, 1, 0]\n",
        ErrorCode::kInvalidInput,
        "max[2]");
  check(
      "regions:\n  - name: a\n    center: [0, 0, 0]\n"
      "    axes: [[1, 0, 0], [0.1, 1, 0], [0, 0, 1]]\n    half_size: [1, 1, 1]\n",
      ErrorCode::kInvalidInput,
      "orthonormal");
  check(
      "regions:\n  - name: a\n    center: [0, 0, 0]\n"
      "    axes: [[1, 0, 0], [0, 1, 0], [0, 0, 1]]\n    half_size: [1, 0, 1]\n",
      ErrorCode::kInvalidInput,
      "half_size[1]");
  check("regions:\n  - name: a\n" + ok_box + "  - name: a\n" + ok_box,
        ErrorCode::kInvalidInput,
        "duplicate");

  // Writing: unusable regions and unwritable paths.
  PlaneRegion r;
  r.name = "a";
  r.half_size = Eigen::Vector3d(1.0, 1.0, 0.0);
  ErrorOf([&] { WriteRegions(dir + "/w.yaml", {r}); }, ErrorCode::kInvalidInput);
  r.half_size.z() = 0.1;
  r.axes(0, 1) = 0.5;
  ErrorOf([&] { WriteRegions(dir + "/w.yaml", {r}); }, ErrorCode::kInvalidInput);
  r.axes = Eigen::Matrix3d::Identity();
  ErrorOf([&] { WriteRegions(dir + "/w.yaml", {r, r}); }, ErrorCode::kInvalidInput);
  ErrorOf([&] { WriteRegions(dir + "/no/such/dir/w.yaml", {r}); }, ErrorCode::kIo);
  EXPECT_FALSE(std::filesystem::exists(dir + "/w.yaml"));
}

// ---------------------------------------------------------------------------------------------
// Truth comparison
// ---------------------------------------------------------------------------------------------

TEST(CompareWithTruth, IgnoresTheUnobservableYawAndZ) {
  Rig truth;
  truth.extrinsic.roll_rad = 1.5 * kDeg;
  truth.extrinsic.pitch_rad = -58.0 * kDeg;
  truth.extrinsic.yaw_rad = 10.0 * kDeg;
  truth.extrinsic.translation = Eigen::Vector3d(0.02, -0.015, 0.05);
  truth.motor.time_offset_s = 0.004;
  Rig rig = truth;
  rig.extrinsic.yaw_rad = -20.0 * kDeg;
  rig.extrinsic.translation.z() = -0.1;
  // The same rig in the other gauge: x, y turned with the yaw change.
  const Eigen::Vector3d t = RotZ(-30.0 * kDeg) * truth.extrinsic.translation;
  rig.extrinsic.translation.x() = t.x();
  rig.extrinsic.translation.y() = t.y();
  TruthError e = CompareWithTruth(rig, truth);
  EXPECT_NEAR(e.roll_deg, 0.0, 1e-9);
  EXPECT_NEAR(e.pitch_deg, 0.0, 1e-9);
  EXPECT_NEAR(e.x_mm, 0.0, 1e-9);
  EXPECT_NEAR(e.y_mm, 0.0, 1e-9);
  EXPECT_NEAR(e.time_offset_ms, 0.0, 1e-12);
  // The same translation numbers without the turn are an error in x and y.
  Rig unturned = rig;
  unturned.extrinsic.translation.x() = truth.extrinsic.translation.x();
  unturned.extrinsic.translation.y() = truth.extrinsic.translation.y();
  e = CompareWithTruth(unturned, truth);
  EXPECT_GT(std::hypot(e.x_mm, e.y_mm), 5.0);
  // Signed errors, rig - truth.
  rig.extrinsic.roll_rad += 0.3 * kDeg;
  rig.extrinsic.pitch_rad -= 0.1 * kDeg;
  rig.extrinsic.translation.x() += 0.002;
  rig.extrinsic.translation.y() -= 0.004;
  rig.motor.time_offset_s -= 0.0015;
  e = CompareWithTruth(rig, truth);
  EXPECT_NEAR(e.roll_deg, 0.3, 1e-9);
  EXPECT_NEAR(e.pitch_deg, -0.1, 1e-9);
  EXPECT_NEAR(e.x_mm, 2.0, 1e-9);
  EXPECT_NEAR(e.y_mm, -4.0, 1e-9);
  EXPECT_NEAR(e.time_offset_ms, -1.5, 1e-9);
  // Roll near +-180 deg: the difference is wrapped.
  Rig a = truth, b = truth;
  a.extrinsic.roll_rad = 179.9 * kDeg;
  b.extrinsic.roll_rad = -179.9 * kDeg;
  EXPECT_NEAR(CompareWithTruth(a, b).roll_deg, -0.2, 1e-9);
}

// ---------------------------------------------------------------------------------------------
// Validation
// ---------------------------------------------------------------------------------------------

TEST(EvaluationConfig, ValidateRejectsBadValues) {
  EXPECT_NO_THROW(Validate(EvaluationConfig{}));
  const auto bad = [](const std::function<void(EvaluationConfig&)>& edit,
                      const std::string& field) {
    EvaluationConfig c;
    edit(c);
    const std::string what = ErrorOf([&] { Validate(c); }, ErrorCode::kInvalidConfig);
    EXPECT_NE(what.find(field), std::string::npos) << what;
  };
  bad([](auto& c) { c.voxel_size_m = 0.0; }, "voxel_size_m");
  bad([](auto& c) { c.voxel_size_m = std::nan(""); }, "voxel_size_m");
  bad([](auto& c) { c.min_voxel_points = 2; }, "min_voxel_points");
  bad([](auto& c) { c.max_voxel_thickness_m = -0.01; }, "max_voxel_thickness_m");
  bad([](auto& c) { c.merge_angle_deg = 0.0; }, "merge_angle_deg");
  bad([](auto& c) { c.merge_angle_deg = 91.0; }, "merge_angle_deg");
  bad([](auto& c) { c.merge_offset_m = -1.0; }, "merge_offset_m");
  bad([](auto& c) { c.min_region_points = 2; }, "min_region_points");
  bad([](auto& c) { c.min_region_area_m2 = -1.0; }, "min_region_area_m2");
  bad([](auto& c) { c.max_regions = 0; }, "max_regions");
  bad([](auto& c) { c.box_half_thickness_m = 0.0; }, "box_half_thickness_m");
  bad([](auto& c) { c.box_half_thickness_m = INFINITY; }, "box_half_thickness_m");
  bad([](auto& c) { c.max_region_points = 9; }, "max_region_points");
  bad([](auto& c) { c.max_encoder_gap_s = 0.0; }, "max_encoder_gap_s");
  // Every problem is listed.
  EvaluationConfig c;
  c.voxel_size_m = -1.0;
  c.max_regions = -3;
  const std::string what = ErrorOf([&] { Validate(c); }, ErrorCode::kInvalidConfig);
  EXPECT_NE(what.find("voxel_size_m"), std::string::npos) << what;
  EXPECT_NE(what.find("max_regions"), std::string::npos) << what;
}

// ---------------------------------------------------------------------------------------------
// A simulated recording: one selection, three rigs
// ---------------------------------------------------------------------------------------------

TEST(EvaluateRigs, SimulatedRecordingRanksTheRigs) {
  SimulationConfig sc;
  sc.seed = 3;
  sc.num_points = 150000;
  // 150k points are 0.75 s: a faster motor makes it a full turn (every surface seen from
  // several motor angles, where a wrong rig doubles it), less noise makes 0.2 deg visible.
  sc.motor_speed_rad_s = 8.0;
  sc.range_noise_m = 0.01;
  const Simulation sim = Simulate(sc);
  const MotorTrajectory motor(sim.encoder, sim.truth.motor);
  EvaluationConfig config;
  const Scan base = AssembleScan(sim.scan, motor, sim.truth, config.max_encoder_gap_s);
  const std::vector<PlaneRegion> regions = FindPlaneRegions(base.points, config);
  ASSERT_GE(regions.size(), 3u);
  const RegionSelection sel = SelectRegionPoints(sim.scan, motor, sim.truth, regions, config);
  ASSERT_EQ(sel.members.size(), regions.size());
  std::size_t selected = 0;
  for (const auto& m : sel.members) {
    EXPECT_LE(m.size(), config.max_region_points);
    selected += m.size();
  }
  EXPECT_GT(selected, 10000u);

  Rig perturbed = sim.truth;
  perturbed.extrinsic.roll_rad += 0.2 * kDeg;
  const auto evals =
      EvaluateRigs(sim.scan,
                   motor,
                   sel,
                   {{"initial", sim.initial}, {"truth", sim.truth}, {"perturbed", perturbed}},
                   &sim.truth,
                   config);
  ASSERT_EQ(evals.size(), 3u);
  const RigEvaluation& initial = evals[0];
  const RigEvaluation& truth = evals[1];
  const RigEvaluation& off = evals[2];
  EXPECT_EQ(truth.label, "truth");
  EXPECT_LT(truth.mean_mse_m2, off.mean_mse_m2);
  EXPECT_LT(off.mean_mse_m2, initial.mean_mse_m2);
  EXPECT_LT(truth.mean_region_mse_m2, off.mean_region_mse_m2);
  EXPECT_LT(off.mean_region_mse_m2, initial.mean_region_mse_m2);
  EXPECT_GT(off.mean_mse_m2, 1.04 * truth.mean_mse_m2);
  EXPECT_GT(initial.mean_mse_m2, 10.0 * truth.mean_mse_m2);
  // The truth's error is the noise: 1 cm range noise (at most, on surfaces seen head-on).
  EXPECT_LT(truth.mean_mse_m2, 0.014 * 0.014);
  // The same points for every rig.
  for (std::size_t g = 0; g < regions.size(); ++g) {
    for (const auto& e : evals) {
      EXPECT_EQ(e.regions[g].name, regions[g].name);
      EXPECT_EQ(e.regions[g].points, truth.regions[g].points);
    }
    EXPECT_EQ(truth.regions[g].points, sel.members[g].size());
    EXPECT_LE(truth.regions[g].mse_m2, off.regions[g].mse_m2) << regions[g].name;
    EXPECT_LT(truth.regions[g].mse_m2, initial.regions[g].mse_m2) << regions[g].name;
  }
  for (const auto& e : evals) EXPECT_EQ(e.distances.size(), truth.distances.size());
  ASSERT_TRUE(truth.truth_error && off.truth_error && initial.truth_error);
  EXPECT_NEAR(truth.truth_error->roll_deg, 0.0, 1e-9);
  EXPECT_NEAR(truth.truth_error->pitch_deg, 0.0, 1e-9);
  EXPECT_NEAR(truth.truth_error->x_mm, 0.0, 1e-9);
  EXPECT_NEAR(truth.truth_error->y_mm, 0.0, 1e-9);
  EXPECT_NEAR(truth.truth_error->time_offset_ms, 0.0, 1e-12);
  EXPECT_NEAR(off.truth_error->roll_deg, 0.2, 1e-9);
  EXPECT_NEAR(off.truth_error->pitch_deg, 0.0, 1e-9);
  EXPECT_GT(std::abs(initial.truth_error->roll_deg) + std::abs(initial.truth_error->pitch_deg),
            0.2);
}

}  // namespace
}  // namespace limo
