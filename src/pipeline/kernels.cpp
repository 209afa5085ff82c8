// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#include "limo/pipeline/kernels.hpp"

#include <cmath>

namespace limo {

namespace {
constexpr std::uint64_t kEmpty = ~std::uint64_t{0};
}  // namespace

std::uint64_t VoxelGrid::Key(const Eigen::Vector3i& c) {
  // 21 bits per axis (+-1e6 voxels) packed; the offset keeps every component non-negative.
  constexpr std::int64_t kOffset = 1 << 20;
  const auto u = [](std::int64_t v) { return static_cast<std::uint64_t>(v + kOffset) & 0x1FFFFF; };
  return u(c.x()) | (u(c.y()) << 21) | (u(c.z()) << 42);
}

std::size_t VoxelGrid::Slot(std::uint64_t key) const {
  std::uint64_t h = key * 0x9E3779B97F4A7C15ull;  // Fibonacci hashing
  h ^= h >> 29;
  return static_cast<std::size_t>(h) & (table_keys_.size() - 1);
}

Eigen::Vector3i VoxelGrid::CoordOf(const Eigen::Vector3d& p) const {
  return Eigen::Vector3i(static_cast<int>(std::floor(p.x() * inv_size_)),
                         static_cast<int>(std::floor(p.y() * inv_size_)),
                         static_cast<int>(std::floor(p.z() * inv_size_)));
}

std::int64_t VoxelGrid::Find(const Eigen::Vector3i& coord) const {
  const std::uint64_t key = Key(coord);
  for (std::size_t s = Slot(key);; s = (s + 1) & (table_keys_.size() - 1)) {
    if (table_keys_[s] == key) return table_values_[s];
    if (table_keys_[s] == kEmpty) return -1;
  }
}

VoxelGrid::VoxelGrid(const std::vector<Eigen::Vector3d>& points,
                     const std::vector<std::uint32_t>& subset,
                     double voxel_size)
    : voxel_size_(voxel_size), inv_size_(1.0 / voxel_size) {
  const bool all = subset.empty();
  const std::size_t n = all ? points.size() : subset.size();
  const auto index = [&](std::size_t i) { return all ? static_cast<std::uint32_t>(i) : subset[i]; };
  std::size_t capacity = 1024;
  while (capacity < 2 * n / 8 + 16) capacity <<= 1;  // grows below if voxels are many
  table_keys_.assign(capacity, kEmpty);
  table_values_.assign(capacity, -1);
  std::vector<std::uint32_t> voxel_of(n);
  std::vector<std::uint32_t> counts;
  for (std::size_t i = 0; i < n; ++i) {
    const Eigen::Vector3i c = CoordOf(points[index(i)]);
    const std::uint64_t key = Key(c);
    std::size_t s = Slot(key);
    while (table_keys_[s] != key && table_keys_[s] != kEmpty) s = (s + 1) & (capacity - 1);
    if (table_keys_[s] == kEmpty) {
      table_keys_[s] = key;
      table_values_[s] = static_cast<std::int64_t>(coords_.size());
      coords_.push_back(c);
      counts.push_back(0);
      if (2 * coords_.size() > capacity) {  // keep the load factor below 1/2
        capacity <<= 1;
        std::vector<std::uint64_t> old_keys(capacity, kEmpty);
        std::vector<std::int64_t> old_values(capacity, -1);
        old_keys.swap(table_keys_);
        old_values.swap(table_values_);
        for (std::size_t o = 0; o < old_keys.size(); ++o) {
          if (old_keys[o] == kEmpty) continue;
          std::size_t t = Slot(old_keys[o]);
          while (table_keys_[t] != kEmpty) t = (t + 1) & (capacity - 1);
          table_keys_[t] = old_keys[o];
          table_values_[t] = old_values[o];
        }
        s = Slot(key);
        while (table_keys_[s] != key) s = (s + 1) & (capacity - 1);
      }
    }
    const auto v = static_cast<std::uint32_t>(table_values_[s]);
    voxel_of[i] = v;
    ++counts[v];
  }
  // Counting sort of the point indices by voxel (stable: keeps the input order inside a voxel).
  start_.assign(coords_.size() + 1, 0);
  for (std::size_t v = 0; v < coords_.size(); ++v) start_[v + 1] = start_[v] + counts[v];
  order_.resize(n);
  std::vector<std::uint32_t> fill(start_.begin(), start_.end() - 1);
  for (std::size_t i = 0; i < n; ++i) order_[fill[voxel_of[i]]++] = index(i);
  sorted_.resize(n);
  for (std::size_t i = 0; i < n; ++i) sorted_[i] = points[order_[i]].cast<float>();
}

std::vector<Kernel> SelectKernels(const VoxelGrid& grid,
                                  const std::vector<Eigen::Vector3d>& points,
                                  const KernelConfig& config) {
  std::vector<Kernel> kernels;
  kernels.reserve(grid.num_voxels());
  for (std::size_t v = 0; v < grid.num_voxels(); ++v) {
    const std::size_t count = grid.count(v);
    if (count < static_cast<std::size_t>(config.min_points_per_voxel)) continue;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
    for (const std::uint32_t* it = grid.begin(v); it != grid.end(v); ++it) sum += points[*it];
    kernels.push_back({sum / static_cast<double>(count), static_cast<std::uint32_t>(v)});
  }
  return kernels;
}

}  // namespace limo
