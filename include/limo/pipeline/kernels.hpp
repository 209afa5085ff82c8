// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stage 2 (paper IV-A, kernel selection): a voxel grid over the base-frame cloud whose
/// occupied voxels give one kernel (their centroid) each.

#include <cstdint>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/core/types.hpp"

namespace limo {

/// @brief Points grouped by voxel, with a hash lookup from voxel coordinates to voxel index.
class VoxelGrid {
 public:
  /// @brief Groups `points[subset[i]]` (all points if subset is empty) by voxel of edge
  /// voxel_size. Voxel order is the order of first appearance, so the grid is deterministic.
  VoxelGrid(const std::vector<Eigen::Vector3d>& points,
            const std::vector<std::uint32_t>& subset,
            double voxel_size);

  double voxel_size() const { return voxel_size_; }
  std::size_t num_voxels() const { return coords_.size(); }
  /// @brief Integer coordinates of the voxel holding p.
  Eigen::Vector3i CoordOf(const Eigen::Vector3d& p) const;
  /// @brief Index of the voxel with these coordinates, or -1 if it holds no point.
  std::int64_t Find(const Eigen::Vector3i& coord) const;
  const Eigen::Vector3i& coord(std::size_t v) const { return coords_[v]; }
  /// @brief Point indices of voxel v: [begin, end).
  const std::uint32_t* begin(std::size_t v) const { return order_.data() + start_[v]; }
  const std::uint32_t* end(std::size_t v) const { return order_.data() + start_[v + 1]; }
  std::size_t count(std::size_t v) const { return start_[v + 1] - start_[v]; }
  /// @brief Coordinates of voxel v's points, contiguous and in the order of begin(v) (float,
  /// for cache-friendly neighbour searches).
  const Eigen::Vector3f* coords_begin(std::size_t v) const { return sorted_.data() + start_[v]; }

 private:
  static std::uint64_t Key(const Eigen::Vector3i& c);
  std::size_t Slot(std::uint64_t key) const;
  double voxel_size_;
  double inv_size_;
  std::vector<Eigen::Vector3i> coords_;
  std::vector<std::uint32_t> start_;  // size num_voxels + 1
  std::vector<std::uint32_t> order_;
  std::vector<Eigen::Vector3f> sorted_;    // points[order_[i]] as float
  std::vector<std::uint64_t> table_keys_;  // open addressing, linear probing
  std::vector<std::int64_t> table_values_;
};

/// @brief A kernel: the centroid of one occupied voxel (paper IV-A).
struct Kernel {
  Eigen::Vector3d center;  ///< [m] in B
  std::uint32_t voxel = 0;
};

/// @brief One kernel per voxel holding at least config.min_points_per_voxel points.
std::vector<Kernel> SelectKernels(const VoxelGrid& grid,
                                  const std::vector<Eigen::Vector3d>& points,
                                  const KernelConfig& config);

}  // namespace limo
