// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/plane_fit.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <cmath>

namespace limo {

PlaneEstimate EstimatePlane(const std::vector<Eigen::Vector3d>& points,
                            const std::uint32_t* index,
                            const float* sq_dist,
                            std::size_t count,
                            bool distance_weighting,
                            Spectrum spectrum) {
  PlaneEstimate e;
  if (count < 3) return e;
  // Eq. 7: d_i are squared distances to the kernel, d_max the largest in the set.
  const double d_max = sq_dist[count - 1];
  const auto weight = [&](std::size_t i) {
    if (!distance_weighting || d_max <= 0.0) return 1.0;
    return 1.0 - std::sqrt(static_cast<double>(sq_dist[i]) / d_max);
  };
  // Weighted mean and covariance, centred on the first point for numerical safety.
  const Eigen::Vector3d origin = points[index[0]];
  double wsum = 0.0;
  Eigen::Vector3d m = Eigen::Vector3d::Zero();
  Eigen::Matrix3d S = Eigen::Matrix3d::Zero();
  for (std::size_t i = 0; i < count; ++i) {
    const double w = weight(i);
    const Eigen::Vector3d q = points[index[i]] - origin;
    wsum += w;
    m += w * q;
    S += w * q * q.transpose();
  }
  if (!(wsum > 0.0)) return e;
  m /= wsum;
  const Eigen::Matrix3d C = S / wsum - m * m.transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(C);
  if (eig.info() != Eigen::Success) return e;
  // Eigen sorts ascending: lambda_2 (smallest) first.
  const Eigen::Vector3d lambda = eig.eigenvalues().cwiseMax(0.0);
  Eigen::Vector3d s(lambda(2), lambda(1), lambda(0));
  if (spectrum == Spectrum::kPointSingularValues) s = s.cwiseSqrt();  // sigma ~ sqrt(lambda)
  const double sum = s.sum();
  if (!(sum > 0.0)) return e;
  e.normal = eig.eigenvectors().col(0).normalized();
  e.centroid = origin + m;
  e.spectrum = s;
  e.planarity = 2.0 * (s(1) - s(2)) / sum;  // eq. 8
  e.thickness_m = std::sqrt(lambda(0));
  e.valid = e.normal.allFinite();
  return e;
}

namespace {

enum class Reject { kNone, kDegenerate, kPlanarity, kCondition, kLinearity, kThickness };

Reject Judge(const PlaneEstimate& e, const PlaneFitConfig& c) {
  if (!e.valid) return Reject::kDegenerate;
  if (e.planarity < c.min_planarity) return Reject::kPlanarity;
  const Eigen::Vector3d& s = e.spectrum;
  if (c.max_condition > 0.0 && !(s(2) > 0.0 && s(0) / s(2) <= c.max_condition))
    return Reject::kCondition;
  if (c.max_linearity > 0.0 && (s(0) - s(1)) / s(0) > c.max_linearity) return Reject::kLinearity;
  if (c.max_thickness_m > 0.0 && e.thickness_m > c.max_thickness_m) return Reject::kThickness;
  return Reject::kNone;
}

}  // namespace

std::vector<Plane> FitPlanes(const std::vector<Eigen::Vector3d>& points,
                             const Neighborhoods& nb,
                             const PlaneFitConfig& config,
                             PlaneFitStats* stats) {
  const std::size_t n = nb.size();
  std::vector<PlaneEstimate> fits(n);
  std::vector<Reject> verdict(n, Reject::kDegenerate);
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (nb.count(i) == 0) continue;
      fits[i] = EstimatePlane(points,
                              nb.index.data() + nb.offsets[i],
                              nb.sq_dist.data() + nb.offsets[i],
                              nb.count(i),
                              config.distance_weighting,
                              config.spectrum);
      verdict[i] = Judge(fits[i], config);
    }
  });
  PlaneFitStats s;
  std::vector<Plane> planes;
  for (std::size_t i = 0; i < n; ++i) {
    if (nb.count(i) == 0) continue;
    ++s.candidates;
    switch (verdict[i]) {
      case Reject::kDegenerate:
        ++s.degenerate;
        continue;
      case Reject::kPlanarity:
        ++s.planarity;
        continue;
      case Reject::kCondition:
        ++s.condition;
        continue;
      case Reject::kLinearity:
        ++s.linearity;
        continue;
      case Reject::kThickness:
        ++s.thickness;
        continue;
      case Reject::kNone:
        break;
    }
    Plane p;
    static_cast<PlaneEstimate&>(p) = fits[i];
    p.neighborhood = static_cast<std::uint32_t>(i);
    planes.push_back(p);
  }
  s.accepted = planes.size();
  if (stats) *stats = s;
  return planes;
}

}  // namespace limo
