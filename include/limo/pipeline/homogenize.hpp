// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stage 6 (paper IV-A, normal homogenization): keep at most the mean count of the
/// non-empty (theta, phi) normal bins from every bin, chosen at random (seeded).

#include <cstdint>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/pipeline/plane_fit.hpp"

namespace limo {

/// @brief Bin of a normal: theta = acos(n_z) in [0, pi], phi = atan2(n_y, n_x) in [-pi, pi),
/// after flipping n into the hemisphere n_z > 0 (ties broken by n_y, then n_x) so that n and -n,
/// which describe one plane, share a bin.
/// @return flat bin index theta_bin * num_phi_bins + phi_bin.
int NormalBin(const Eigen::Vector3d& normal, double bin_deg);

/// @brief Number of (theta, phi) bins for a bin width: 18 x 36 = 648 for 10 degrees.
int NumNormalBins(double bin_deg);

struct HomogenizeStats {
  std::size_t input = 0;
  std::size_t occupied_bins = 0;
  std::size_t cap = 0;  ///< per-bin maximum: ceil(mean count of the non-empty bins)
  std::size_t selected = 0;
};

/// @brief Indices (ascending) into `planes` of the primitives that enter the solver.
/// With config.enabled false every plane is selected.
std::vector<std::uint32_t> Homogenize(const std::vector<Plane>& planes,
                                      const HomogenizeConfig& config,
                                      std::uint64_t seed,
                                      HomogenizeStats* stats);

}  // namespace limo
