// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stage 3 (paper eq. 6): the neighbourhood of every kernel.

#include <cstdint>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/pipeline/kernels.hpp"

namespace limo {

/// @brief Neighbourhoods in compressed rows: kernel i owns entries [offsets[i], offsets[i+1]),
/// sorted by ascending distance to the kernel.
struct Neighborhoods {
  std::vector<std::uint32_t> offsets{0};
  std::vector<std::uint32_t> index;  ///< point indices
  std::vector<float> sq_dist;        ///< [m^2] squared distance to the kernel centre
  std::size_t size() const { return offsets.size() - 1; }
  std::size_t count(std::size_t i) const { return offsets[i + 1] - offsets[i]; }
};

/// @brief Eq. 6: k = min(k_max, floor(gamma * |P|)), |P| = the points the neighbourhoods are
/// drawn from in this pass (after preprocessing and the level's sub-sampling).
int AdaptiveK(const NeighborConfig& config, std::size_t num_points);

/// @brief Exact k nearest neighbours (kAdaptiveKnn, k from AdaptiveK), the points within
/// radius_factor * voxel (kRadius, nearest max_radius_points kept) or the points of the kernel's
/// own voxel (kVoxel, nearest max_voxel_points kept) of every kernel centre, searched over the
/// voxel grid the kernels came from. Neighbourhoods smaller than k_min are
/// left empty.
/// @note The kNN search widens its shell of voxels until the k-th distance is provably inside
/// it, so the result equals a brute-force search (tested).
Neighborhoods FindNeighborhoods(const VoxelGrid& grid,
                                const std::vector<Kernel>& kernels,
                                NeighborhoodMode mode,
                                const NeighborConfig& config,
                                std::size_t num_points);

}  // namespace limo
