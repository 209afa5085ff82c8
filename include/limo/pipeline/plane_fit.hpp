// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief Stages 4-5 (paper eqs. 7-9): distance-weighted local plane fit, planarity and filters.

#include <cstdint>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/pipeline/neighbors.hpp"

namespace limo {

/// @brief A local plane fitted to one neighbourhood.
struct PlaneEstimate {
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();   ///< unit; eigenvector of the smallest s
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();  ///< [m] weighted mean
  Eigen::Vector3d spectrum = Eigen::Vector3d::Zero();  ///< s0 >= s1 >= s2 (see Spectrum)
  double planarity = 0.0;    ///< eq. 8: alpha = 2 (s1 - s2) / (s0 + s1 + s2)
  double thickness_m = 0.0;  ///< [m] weighted rms distance of the points to the plane
  bool valid = false;        ///< false for degenerate input (too few points, zero weights)
};

/// @brief Fits a plane to points[index[i]], i < count, with squared distances sq_dist to the
/// kernel (ascending, so the last is d_max).
/// @param distance_weighting eq. 7: w_i = 1 - sqrt(d_i / d_max); otherwise w_i = 1.
PlaneEstimate EstimatePlane(const std::vector<Eigen::Vector3d>& points,
                            const std::uint32_t* index,
                            const float* sq_dist,
                            std::size_t count,
                            bool distance_weighting,
                            Spectrum spectrum);

/// @brief An accepted primitive.
struct Plane : PlaneEstimate {
  std::uint32_t neighborhood = 0;  ///< row in Neighborhoods (= kernel index)
};

/// @brief How many candidates each filter removed.
struct PlaneFitStats {
  std::size_t candidates = 0;  ///< non-empty neighbourhoods
  std::size_t degenerate = 0;
  std::size_t planarity = 0;  ///< alpha < min_planarity
  std::size_t condition = 0;  ///< s0 / s2 > max_condition
  std::size_t linearity = 0;  ///< (s0 - s1) / s0 > max_linearity
  std::size_t thickness = 0;  ///< thickness > max_thickness_m or max_relative_thickness x median
  std::size_t trimmed = 0;    ///< lost more than max_trimmed_fraction of their members
  std::size_t trimmed_points = 0;  ///< members dropped from accepted primitives
  std::size_t accepted = 0;
};

/// @brief Fits every non-empty neighbourhood and keeps those passing the filters of `config`.
/// With trimming on, members farther than max(trim_sigma * 1.4826 * MAD, trim_floor_m) from the
/// fitted plane are dropped and the plane refitted (eqs. 7-8 on the rest); `members`, if given,
/// receives the neighbourhoods with those points removed (same rows, same order).
std::vector<Plane> FitPlanes(const std::vector<Eigen::Vector3d>& points,
                             const Neighborhoods& neighborhoods,
                             const PlaneFitConfig& config,
                             PlaneFitStats* stats,
                             Neighborhoods* members = nullptr);

}  // namespace limo
