# SPDX-License-Identifier: Apache-2.0
# limo-calib "vanilla" configuration: the paper's baseline (limo::MakeVanillaConfig()).
# Every planar primitive enters, unweighted, on 1.0 m voxels with radius neighbourhoods of
# 1.5 voxels, unweighted covariance via point singular values, star pairs, no homogenization.
# Keys marked "vanilla" differ from config/default.yaml; see that file for units and meanings.

method: vanilla                     # vanilla
seed: 1

input:
  start_s: 0.0                      # [s]
  duration_s: 0.0                   # [s] 0 = to the end
  max_points: 500000
  max_uncovered_fraction: 0.01

preprocess:
  min_range_m: 1.0                  # [m]
  max_range_m: 40.0                 # [m]
  max_encoder_gap_s: 0.1            # [s]
  max_motor_speed_rad_s: 0.0        # [rad/s] 0 = off

kernels:
  voxel_size_m: 1.0                 # vanilla: [m] 1.0 m voxels
  min_points_per_voxel: 10

neighbors:
  k_max: 50
  gamma: 0.01
  k_min: 10
  radius_factor: 1.5                # radius = 1.5 voxels
  max_voxel_points: 256             # (unused: voxel mode)
  max_radius_points: 400

plane:
  distance_weighting: false         # vanilla: unweighted covariance
  spectrum: point_singular_values   # vanilla: as the published code
  min_planarity: 0.0                # vanilla: every planar primitive enters
  max_condition: 0.0                # vanilla: off
  max_linearity: 0.5                # vanilla: discard (s0 - s1)/s0 above 0.5
  max_thickness_m: 0.0              # [m] off
  trim_sigma: 0.0                   # off: every neighbour stays a member
  trim_floor_m: 0.002               # [m] (unused when trim_sigma is 0)
  max_trimmed_fraction: 0.3         # (unused when trim_sigma is 0)
  max_relative_thickness: 0.0       # off
  planarity_weights: false          # vanilla: w_i = 1

homogenize:
  enabled: false                    # vanilla: no normal homogenization
  bin_deg: 10.0                     # [deg]

correspondences:
  min_angle_gap_deg: 60.0           # [deg]
  pairing: star                     # vanilla: every point against the point nearest the kernel
  pairs_per_point: 1
  max_pairs_per_plane: 0

solver:
  huber_m: 0.05                     # [m]
  max_iterations: 50
  function_tolerance: 1.0e-06
  step_sigma_tolerance: 0.0
  threads: 0
  time_offset: auto
  min_speed_variation: 0.05
  max_time_offset_step_s: 0.05      # [s]
  refine_solver: reduced            # point-to-plane levels only: reduced | ceres (same cost)
  pair_solver: ceres                # point-pair levels: ceres (as published) | analytic

outer:
  levels:                           # vanilla: a single level on 1.0 m voxels
    - voxel_size_m: 1.0
      sample_fraction: 1.0
      max_outer_iterations: 8
      residual: point_pair
      neighborhood: radius          # all points within radius_factor * voxel (capped)
      homogenize: false
  relative_cost_tolerance: 1.0e-06
  rotation_tolerance_deg: 0.0001    # [deg]
  translation_tolerance_m: 1.0e-05  # [m]
  sigma_tolerance: 0.5              # stop when a pass moves every parameter < this x its 1-sigma

observability:
  weak_rotation_deg: 0.01           # [deg]
  weak_translation_m: 0.0005        # [m]
  weak_time_offset_s: 0.001         # [s]
  unconstrained_factor: 20.0
  min_translation_sensitivity: 0.001
  min_rotation_sensitivity: 0.001
  min_rotation_deg: 300.0
