// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stage 7 (paper eq. 4): pairs of points of one primitive seen at different motor angles.

#include <cstdint>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/pipeline/plane_fit.hpp"
#include "limo/pipeline/preprocess.hpp"

namespace limo {

/// @brief Points m and n (indices into the PreparedScan) of primitive `plane`.
struct PointPair {
  std::uint32_t m = 0;
  std::uint32_t n = 0;
  std::uint32_t plane = 0;  ///< index into the planes vector
};

/// @brief True if |wrap(theta_a - theta_b)| >= gap: the motor angles differ by at least the gap
/// on the circle (a full turn apart counts as the same angle).
bool AnglesApart(double theta_a, double theta_b, double gap_rad);

/// @brief Pairs within every selected primitive, per config.pairing (kStar: against the point
/// nearest the kernel; kRandom: each point against pairs_per_point random partners).
std::vector<PointPair> BuildPairs(const std::vector<Plane>& planes,
                                  const std::vector<std::uint32_t>& selected,
                                  const Neighborhoods& neighborhoods,
                                  const PreparedScan& scan,
                                  const CorrespondenceConfig& config,
                                  std::uint64_t seed);

/// @brief Selected primitives whose points span at least the angle gap (the others cannot
/// constrain anything): the primitives of the point-to-plane residual.
std::vector<std::uint32_t> PlanesWithAngleSpread(const std::vector<Plane>& planes,
                                                 const std::vector<std::uint32_t>& selected,
                                                 const Neighborhoods& neighborhoods,
                                                 const PreparedScan& scan,
                                                 const CorrespondenceConfig& config);

}  // namespace limo
