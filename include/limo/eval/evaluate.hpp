// SPDX-License-Identifier: Apache-2.0
// Copyright (c) 2026 the limo-calib authors
#pragma once

/// @file
/// @brief The paper's metric (Sec. V-B): the plane-fitting error, the mean squared distance of
/// the points of a planar region to their least-squares plane, in the assembled base-frame
/// cloud, for several rigs on the same regions.
///
/// Fairness: a region is selected once, as the points inside an oriented box in the cloud
/// assembled with a reference rig (the truth when known, else the calibrated rig); the same
/// points (by index) are then assembled with every rig and fitted again. A wrong rig smears
/// them off their plane (the doubled walls) and its error grows; no rig gets its own,
/// favourable, selection.

#include <Eigen/Core>
#include <optional>
#include <string>
#include <vector>

#include "limo/core/config.hpp"
#include "limo/core/types.hpp"
#include "limo/pipeline/motor.hpp"

namespace limo {

/// @brief An oriented box in the base frame B that holds one planar region.
struct PlaneRegion {
  std::string name;                                  ///< e.g. "r1" or a name from the file
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< [m] in B
  Eigen::Matrix3d axes =
      Eigen::Matrix3d::Identity();  ///< columns: in-plane u, in-plane v, normal n
  Eigen::Vector3d half_size = Eigen::Vector3d::Zero();  ///< [m] half extents along u, v, n
  /// @brief True when p (in B) lies inside the box.
  bool Contains(const Eigen::Vector3d& p) const;
};

/// @brief Automatic region finding and the box thickness (YAML section `evaluation`).
struct EvaluationConfig {
  double voxel_size_m = 1.0;             ///< [m] voxels whose planes are grown into regions
  int min_voxel_points = 30;             ///< fewer points: the voxel is not a plane candidate
  double max_voxel_thickness_m = 0.03;   ///< [m] rms distance to the voxel's plane at most
  double merge_angle_deg = 8.0;          ///< [deg] neighbouring voxel planes merge below this angle
  double merge_offset_m = 0.06;          ///< [m] ... and when each centroid is this close to the
                                         ///< other's plane
  std::size_t min_region_points = 2000;  ///< smaller regions are not used
  double min_region_area_m2 = 2.0;       ///< [m^2] smaller regions (u x v extent) are not used
  int max_regions = 10;                  ///< the largest this many regions, by point count
  double box_half_thickness_m = 0.15;    ///< [m] half thickness of a region's box along n
  std::size_t max_region_points = 20000;  ///< points evaluated per region at most (seeded
                                          ///< subsample of the box's points)
  double max_encoder_gap_s = 0.1;         ///< [s] points in longer encoder gaps are not assembled
  std::uint64_t seed = 1;
};

/// @brief Checks the config; throws limo::Error(kInvalidConfig) listing every problem.
void Validate(const EvaluationConfig& config);

/// @brief Finds large planar regions in a base-frame cloud: voxel planes grown over neighbouring
/// voxels with similar planes, then one box per region from its points' principal axes.
/// Deterministic. Regions are sorted by point count, largest first, and named r1, r2, ...
std::vector<PlaneRegion> FindPlaneRegions(const std::vector<Eigen::Vector3d>& p_base,
                                          const EvaluationConfig& config);

/// @brief Reads / writes regions as YAML:
/// `regions: [{name, center: [x, y, z], axes: [[ux, uy, uz], [vx, vy, vz], [nx, ny, nz]],
/// half_size: [hu, hv, hn]}]`, or for boxes picked by hand `{name, min: [x, y, z],
/// max: [x, y, z]}` (axis-aligned; the normal is the box's thinnest axis). Throws limo::Error.
std::vector<PlaneRegion> ReadRegions(const std::string& path);
void WriteRegions(const std::string& path, const std::vector<PlaneRegion>& regions);

/// @brief The points of each region: indices into the scan, chosen once (see the file comment).
struct RegionSelection {
  std::vector<PlaneRegion> regions;
  std::vector<std::vector<std::uint32_t>> members;  ///< per region, indices into the scan
};

/// @brief Assembles `scan` with `reference` (eq. 1) and takes the points inside each region's
/// box (at most max_region_points, seeded subsample). Regions with fewer than 10 points are
/// kept with no members and reported with zero points.
RegionSelection SelectRegionPoints(const Scan& scan,
                                   const MotorTrajectory& motor,
                                   const Rig& reference,
                                   const std::vector<PlaneRegion>& regions,
                                   const EvaluationConfig& config);

/// @brief The plane-fitting error of one region under one rig.
struct RegionError {
  std::string name;
  std::size_t points = 0;
  double mse_m2 = 0.0;  ///< [m^2] mean squared distance to the least-squares plane
  double rms_m = 0.0;   ///< [m] sqrt(mse)
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();  ///< fitted plane normal in B
};

/// @brief Errors of a rig against a known truth (simulated data), in the rig's gauge (the
/// truth's yaw and z replaced by the rig's, which a single-axis spin cannot observe).
struct TruthError {
  double roll_deg = 0.0, pitch_deg = 0.0;  ///< signed, rig - truth
  double x_mm = 0.0, y_mm = 0.0;
  double time_offset_ms = 0.0;
};

/// @brief One rig's evaluation.
struct RigEvaluation {
  std::string label;  ///< e.g. the rig file's name, or "initial", "vanilla", "limo"
  Rig rig;
  std::vector<RegionError> regions;  ///< in the order of RegionSelection::regions
  double mean_mse_m2 = 0.0;          ///< over all region points (point-weighted)
  double mean_region_mse_m2 = 0.0;   ///< mean of the regions' mse (each region counts once)
  std::optional<TruthError> truth_error;
  /// Signed point-to-plane distances [m] of every evaluated point (for residual histograms).
  std::vector<float> distances;
};

/// @brief Evaluates every rig on the same selection. `truth` (optional) adds TruthError.
std::vector<RigEvaluation> EvaluateRigs(const Scan& scan,
                                        const MotorTrajectory& motor,
                                        const RegionSelection& selection,
                                        const std::vector<std::pair<std::string, Rig>>& rigs,
                                        const Rig* truth,
                                        const EvaluationConfig& config);

/// @brief The TruthError of `rig` (see TruthError for the gauge).
TruthError CompareWithTruth(const Rig& rig, const Rig& truth);

}  // namespace limo
