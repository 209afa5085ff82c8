// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/neighbors.hpp"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace limo {

namespace {

// Widest shell (in voxels) a kNN search grows to; beyond it the neighbourhood is too sparse to
// be a plane patch of this level anyway.
constexpr int kMaxShell = 4;

using Candidate = std::pair<float, std::uint32_t>;  // squared distance, point index

// Appends the points of every voxel at Chebyshev distance exactly `shell` from `c`.
void GatherShell(const VoxelGrid& grid,
                 const Eigen::Vector3i& c,
                 int shell,
                 const Eigen::Vector3d& center,
                 std::vector<Candidate>* out) {
  const Eigen::Vector3f cf = center.cast<float>();
  for (int dx = -shell; dx <= shell; ++dx) {
    for (int dy = -shell; dy <= shell; ++dy) {
      for (int dz = -shell; dz <= shell; ++dz) {
        if (std::max({std::abs(dx), std::abs(dy), std::abs(dz)}) != shell) continue;
        const std::int64_t v = grid.Find(c + Eigen::Vector3i(dx, dy, dz));
        if (v < 0) continue;
        const std::uint32_t* idx = grid.begin(v);
        const Eigen::Vector3f* xyz = grid.coords_begin(v);
        const std::size_t count = grid.count(v);
        for (std::size_t i = 0; i < count; ++i)
          out->emplace_back((xyz[i] - cf).squaredNorm(), idx[i]);
      }
    }
  }
}

// Distance from `center` to the outside of the block of voxels within `shell` of `c`.
double BlockClearance(const Eigen::Vector3d& center,
                      const Eigen::Vector3i& c,
                      int shell,
                      double size) {
  double clearance = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double lo = (c[a] - shell) * size, hi = (c[a] + shell + 1) * size;
    clearance = std::min({clearance, center[a] - lo, hi - center[a]});
  }
  return clearance;
}

void Knn(const VoxelGrid& grid,
         const Eigen::Vector3d& center,
         std::size_t k,
         std::vector<Candidate>* out) {
  std::vector<Candidate>& cand = *out;
  cand.clear();
  const Eigen::Vector3i c = grid.CoordOf(center);
  bool exact = false;
  for (int shell = 0; shell <= kMaxShell && !exact; ++shell) {
    GatherShell(grid, c, shell, center, &cand);
    if (cand.size() < k) continue;
    std::nth_element(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(k - 1), cand.end());
    const double kth = cand[k - 1].first;
    const double clear = BlockClearance(center, c, shell, grid.voxel_size());
    exact = kth <= clear * clear;
  }
  // Not provably the k nearest within kMaxShell voxels: too sparse to be a local plane patch.
  if (!exact) {
    cand.clear();
    return;
  }
  std::partial_sort(cand.begin(), cand.begin() + static_cast<std::ptrdiff_t>(k), cand.end());
  cand.resize(k);
}

void InRadius(const VoxelGrid& grid,
              const Eigen::Vector3d& center,
              double radius,
              std::size_t max_points,
              std::vector<Candidate>* out) {
  std::vector<Candidate>& cand = *out;
  cand.clear();
  const Eigen::Vector3i c = grid.CoordOf(center);
  const int shells = static_cast<int>(std::ceil(radius / grid.voxel_size()));
  for (int shell = 0; shell <= shells; ++shell) GatherShell(grid, c, shell, center, &cand);
  const auto r2 = static_cast<float>(radius * radius);
  cand.erase(std::remove_if(cand.begin(), cand.end(), [&](const auto& x) { return x.first > r2; }),
             cand.end());
  std::sort(cand.begin(), cand.end());
  if (cand.size() > max_points) cand.resize(max_points);
}

// The kernel's own voxel, nearest max_points first.
void OwnVoxel(const VoxelGrid& grid,
              const Kernel& kernel,
              std::size_t max_points,
              std::vector<Candidate>* out) {
  out->clear();
  const Eigen::Vector3f cf = kernel.center.cast<float>();
  const std::uint32_t* idx = grid.begin(kernel.voxel);
  const Eigen::Vector3f* xyz = grid.coords_begin(kernel.voxel);
  for (std::size_t i = 0; i < grid.count(kernel.voxel); ++i)
    out->emplace_back((xyz[i] - cf).squaredNorm(), idx[i]);
  if (out->size() > max_points) {
    std::nth_element(
        out->begin(), out->begin() + static_cast<std::ptrdiff_t>(max_points), out->end());
    out->resize(max_points);
  }
  std::sort(out->begin(), out->end());
}

}  // namespace

int AdaptiveK(const NeighborConfig& config, std::size_t num_points) {
  const double k = std::floor(config.gamma * static_cast<double>(num_points));
  return static_cast<int>(std::min<double>(config.k_max, k));
}

Neighborhoods FindNeighborhoods(const VoxelGrid& grid,
                                const std::vector<Kernel>& kernels,
                                NeighborhoodMode mode,
                                const NeighborConfig& config,
                                std::size_t num_points) {
  const std::size_t n = kernels.size();
  std::vector<std::vector<Candidate>> found(n);
  const int k = AdaptiveK(config, num_points);
  const auto min_count = static_cast<std::size_t>(config.k_min);
  const bool too_few = mode == NeighborhoodMode::kAdaptiveKnn && k < config.k_min;
  tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n, 16), [&](const auto& r) {
    std::vector<Candidate> cand;  // reused across the kernels of this range
    for (std::size_t i = r.begin(); i != r.end(); ++i) {
      if (too_few) continue;  // eq. 6 gives fewer than k_min: every neighbourhood stays empty
      if (mode == NeighborhoodMode::kAdaptiveKnn) {
        Knn(grid, kernels[i].center, static_cast<std::size_t>(k), &cand);
      } else if (mode == NeighborhoodMode::kVoxel) {
        OwnVoxel(grid, kernels[i], static_cast<std::size_t>(config.max_voxel_points), &cand);
      } else {
        InRadius(grid,
                 kernels[i].center,
                 config.radius_factor * grid.voxel_size(),
                 static_cast<std::size_t>(config.max_radius_points),
                 &cand);
      }
      if (cand.size() >= min_count) found[i].assign(cand.begin(), cand.end());
    }
  });
  Neighborhoods out;
  out.offsets.resize(n + 1);
  out.offsets[0] = 0;
  for (std::size_t i = 0; i < n; ++i)
    out.offsets[i + 1] = out.offsets[i] + static_cast<std::uint32_t>(found[i].size());
  out.index.resize(out.offsets[n]);
  out.sq_dist.resize(out.offsets[n]);
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = 0; j < found[i].size(); ++j) {
      out.sq_dist[out.offsets[i] + j] = found[i][j].first;
      out.index[out.offsets[i] + j] = found[i][j].second;
    }
  }
  return out;
}

}  // namespace limo
