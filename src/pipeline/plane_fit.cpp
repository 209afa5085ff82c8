// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/plane_fit.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>

#include "pipeline/drop_counts.hpp"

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

/// Where FitPlanes counts each reason (kNone: accepted).
constexpr detail::DropCounter<Reject, PlaneFitStats> kRejectCounters[] = {
    {Reject::kDegenerate, &PlaneFitStats::degenerate},
    {Reject::kPlanarity, &PlaneFitStats::planarity},
    {Reject::kCondition, &PlaneFitStats::condition},
    {Reject::kLinearity, &PlaneFitStats::linearity},
    {Reject::kThickness, &PlaneFitStats::thickness},
};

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

namespace {

// Drops members far from the plane (another surface at an edge, outliers) and refits.
// The kept row (indices and squared distances) stays sorted by distance.
PlaneEstimate TrimAndRefit(const std::vector<Eigen::Vector3d>& points,
                           const std::uint32_t* index,
                           const float* sq_dist,
                           std::size_t count,
                           const PlaneEstimate& first,
                           const PlaneFitConfig& c,
                           std::vector<std::uint32_t>* kept_index,
                           std::vector<float>* kept_sq) {
  std::vector<double> r(count), a(count);
  for (std::size_t i = 0; i < count; ++i) {
    r[i] = std::abs(first.normal.dot(points[index[i]] - first.centroid));
    a[i] = r[i];
  }
  std::nth_element(a.begin(), a.begin() + static_cast<std::ptrdiff_t>(count / 2), a.end());
  const double sigma = 1.4826 * a[count / 2];
  const double limit = std::max(c.trim_sigma * sigma, c.trim_floor_m);
  kept_index->clear();
  kept_sq->clear();
  for (std::size_t i = 0; i < count; ++i) {
    if (r[i] > limit) continue;
    kept_index->push_back(index[i]);
    kept_sq->push_back(sq_dist[i]);
  }
  if (kept_index->size() == count) return first;
  return EstimatePlane(points,
                       kept_index->data(),
                       kept_sq->data(),
                       kept_index->size(),
                       c.distance_weighting,
                       c.spectrum);
}

}  // namespace

std::vector<Plane> FitPlanes(const std::vector<Eigen::Vector3d>& points,
                             const Neighborhoods& nb,
                             const PlaneFitConfig& config,
                             PlaneFitStats* stats,
                             Neighborhoods* members) {
  const std::size_t n = nb.size();
  std::vector<PlaneEstimate> fits(n);
  std::vector<Reject> verdict(n, Reject::kDegenerate);
  std::vector<std::vector<std::uint32_t>> kept_index(n);
  std::vector<std::vector<float>> kept_sq(n);
  std::vector<std::uint8_t> trimmed_out(n, 0);
  const bool trim = config.trim_sigma > 0.0;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 64), [&](const auto& r) {
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      const std::size_t count = nb.count(i);
      if (count == 0) continue;
      const std::uint32_t* idx = nb.index.data() + nb.offsets[i];
      const float* sq = nb.sq_dist.data() + nb.offsets[i];
      fits[i] = EstimatePlane(points, idx, sq, count, config.distance_weighting, config.spectrum);
      if (trim && fits[i].valid) {
        fits[i] =
            TrimAndRefit(points, idx, sq, count, fits[i], config, &kept_index[i], &kept_sq[i]);
        trimmed_out[i] = static_cast<double>(count - kept_index[i].size()) >
                         config.max_trimmed_fraction * static_cast<double>(count);
      } else {
        kept_index[i].assign(idx, idx + count);
        kept_sq[i].assign(sq, sq + count);
      }
      verdict[i] = Judge(fits[i], config);
    }
  });
  // Thickness relative to the typical plane of this cloud: edge and corner patches are thicker
  // than the sensor noise that sets the median.
  if (config.max_relative_thickness > 0.0) {
    std::vector<double> th;
    for (std::size_t i = 0; i < n; ++i)
      if (verdict[i] == Reject::kNone && !trimmed_out[i]) th.push_back(fits[i].thickness_m);
    if (!th.empty()) {
      std::nth_element(
          th.begin(), th.begin() + static_cast<std::ptrdiff_t>(th.size() / 2), th.end());
      const double limit =
          std::max(config.max_relative_thickness * th[th.size() / 2], config.trim_floor_m);
      for (std::size_t i = 0; i < n; ++i)
        if (verdict[i] == Reject::kNone && fits[i].thickness_m > limit)
          verdict[i] = Reject::kThickness;
    }
  }
  PlaneFitStats s;
  std::vector<Plane> planes;
  if (members) *members = Neighborhoods{};
  for (std::size_t i = 0; i < n; ++i) {
    if (members) {
      members->index.insert(members->index.end(), kept_index[i].begin(), kept_index[i].end());
      members->sq_dist.insert(members->sq_dist.end(), kept_sq[i].begin(), kept_sq[i].end());
      members->offsets.push_back(static_cast<std::uint32_t>(members->index.size()));
    }
    if (nb.count(i) == 0) continue;
    ++s.candidates;
    if (trimmed_out[i]) {
      ++s.trimmed;
      continue;
    }
    if (detail::CountDropped(kRejectCounters, verdict[i], &s)) continue;
    s.trimmed_points += nb.count(i) - kept_index[i].size();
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
