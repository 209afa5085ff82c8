# SPDX-License-Identifier: Apache-2.0
# limo-calib default configuration: LiMo-Calib as in the paper.
# Mirrors limo::CalibrationConfig (include/limo/core/config.hpp) one to one: section = struct,
# key = field. The structs' initialisers are the defaults; a test checks this file against them.
# Units in brackets. Load with `--config`; keys left out keep their defaults, unknown keys fail.

method: limo                        # "limo" or "vanilla" (informational; see vanilla.yaml)
seed: 1                             # seeds every random choice (sub-sampling, pairing, bins)

input:                              # which part of a recording is read (bags and files)
  start_s: 0.0                      # [s] skip this much of the recording (bags: from the bag's start,
                                    # files: from the first point's time)
  duration_s: 0.0                   # [s] read this much from start_s; 0 = to the end
  max_points: 500000                # keep the first this many points (paper: 500k); 0 = all
  max_uncovered_fraction: 0.01      # error if more of the points fall outside the
                                    # encoder's time span (the motor stream must cover them)

preprocess:                         # stage 0: which points enter the calibration
  min_range_m: 1.0                  # [m] drop closer points (robot body, mount, slip ring)
  max_range_m: 40.0                 # [m] drop farther points (Mid-360: 40 m at 10 % reflectivity)
  max_encoder_gap_s: 0.1            # [s] drop points whose bracketing encoder samples are
                                    # farther apart than this (encoder dropouts)
  max_motor_speed_rad_s: 0.0        # [rad/s] drop points where |omega| exceeds this; 0 = off
  max_plausible_speed_rad_s: 60.0   # [rad/s] a mean encoder speed above this (570
                                    # rpm) is an input error (units?)
  # Points inside any of these boxes are dropped. frame base: fixed to the robot (body, legs),
  # tested at Rz(theta) (R p_L + t) with the INITIAL rig (give a few cm of margin); frame lidar:
  # turns with the LiDAR (mount, cable), tested at p_L. min_range_m already removes everything
  # within 1 m; a box is for a larger robot, or with a lower min_range_m. A quadruped's body and
  # legs under the motor (x forward, z up, motor axis at the origin):
  # crop_boxes: [{frame: base, min_m: [-0.55, -0.35, -1.0], max_m: [0.55, 0.35, -0.1]}]
  crop_boxes: []

kernels:                            # stage 2 (paper IV-A): voxel kernels
  voxel_size_m: 1.0                 # [m] voxel edge; a kernel is the centroid of one voxel
  min_points_per_voxel: 10          # voxels with fewer points give no kernel

neighbors:                          # stage 3 (paper eq. 6): neighbourhood of each kernel
  # adaptive_knn: eq. 6, the k nearest points, k = min(k_max, floor(gamma * |P|))
  # radius: vanilla baseline, all points within radius_factor * voxel (capped)
  k_max: 50                         # upper bound on k (paper: 50)
  gamma: 0.01                       # k = floor(gamma * |P|), |P| = points entering this pass
  k_min: 10                         # fewer neighbours than this: no primitive
  radius_factor: 1.5                # radius mode: radius = factor * voxel_size_m
  max_radius_points: 400            # radius mode: nearest points kept at most
  max_voxel_points: 256             # voxel mode: nearest points to the kernel kept at most

plane:                              # stages 4-5 (paper eqs. 7-9): plane fit, planarity, filters
  distance_weighting: true          # eq. 7: w = 1 - sqrt(d_i / d_max) on squared distances
  # the s_i of eq. 8: covariance_eigenvalues (of the weighted 3x3 covariance, as the paper)
  # | point_singular_values (of the centred point matrix, as the published code)
  spectrum: covariance_eigenvalues
  min_planarity: 0.5                # keep alpha = 2(s1 - s2)/(s0 + s1 + s2) >= this (eq. 8)
  max_condition: 0.0                # discard s0/s2 above this; 0 = off
  max_linearity: 0.0                # discard (s0 - s1)/s0 above this; 0 = off (vanilla: 0.5)
  max_thickness_m: 0.0              # [m] discard planes whose rms thickness exceeds this; 0 = off
  trim_sigma: 3.0                   # drop members beyond this many robust sigmas from the plane, refit; 0 = off
  trim_floor_m: 0.002               # [m] members this close to the plane are never dropped
  max_trimmed_fraction: 0.3         # discard primitives that lose more of their members
  max_relative_thickness: 2.0       # discard planes thicker than this x the median candidate; 0 = off
  planarity_weights: true           # eq. 9: w_i = alpha_i in the cost (false: w_i = 1)

homogenize:                         # stage 6: normal homogenization over (theta, phi) bins
  enabled: true                     # false: every primitive is kept
  bin_deg: 10.0                     # [deg] bin edge for theta = acos(n_z) and phi = atan2(n_y, n_x)

correspondences:                    # stage 7 (paper eq. 4): point pairs of each primitive
  min_angle_gap_deg: 60.0           # [deg] |wrap(theta_m - theta_n)| must reach this
  # random: every point against a random (seeded) partner, no shared reference
  # star: every point against the point nearest the kernel (the published code)
  pairing: random
  pairs_per_point: 1                # random pairing: partners drawn per point
  max_pairs_per_plane: 0            # cap per primitive; 0 = no cap

solver:                             # stage 8: the Ceres problem
  huber_m: 0.05                     # [m] Huber scale: ~2.5 sigma of a pair residual at 2 cm noise
  max_iterations: 50                # Levenberg-Marquardt iterations per solve
  function_tolerance: 1.0e-06       # relative cost change that ends a solve (paper)
  step_sigma_tolerance: 0.1         # analytic solvers: a solve also ends when its next step
                                    # would move no parameter by more than this x its 1-sigma
                                    # (independent residuals); 0 = off
  threads: 0                        # 0 = hardware concurrency
  # when the encoder-to-LiDAR time offset is estimated: "off" (held at the rig's
  # motor.time_offset_s) | "on" (always) | auto (when the motor speed varies enough)
  time_offset: auto
  min_speed_variation: 0.05         # auto: std(omega)/mean|omega| needed to estimate dt
  max_time_offset_step_s: 0.05      # [s] bound of |dt - dt_initial|
  # which solver minimises the point-to-plane levels; both minimise the same cost:
  # reduced (normals eliminated analytically, faster) | ceres (DENSE_SCHUR)
  refine_solver: reduced
  # which solver minimises the point-pair levels; both minimise the same cost:
  # analytic (its <= 5x5 system summed in parallel, deterministic, faster) | ceres
  pair_solver: analytic
  score_bin_deg: 5.0                # [deg] reduced: scores also per motor-angle bin of this
                                    # width (the covariance's time clusters); 0 = none

outer:                              # stage 9: outer loop (re-assemble, re-extract, re-solve)
  levels:                           # run in order; [] = one level at kernels.voxel_size_m
    - voxel_size_m: 2.0             # [m] kernel voxel edge at this level
      sample_fraction: 0.125        # fraction of the points the neighbourhoods are taken from
      max_outer_iterations: 12      # re-extractions at this level at most (a safety net)
      residual: point_pair          # point_pair (paper eq. 4) | point_to_plane (refinement)
      neighborhood: adaptive_knn    # adaptive_knn (eq. 6) | radius (vanilla) | voxel
      homogenize: true              # normal homogenization at this level
      sigma_tolerance: 3.0          # the level's test: converged when its last pass moved every
                                    # parameter <= this x its 1-sigma (a coarse level re-draws
                                    # its sub-sample and pairs: it only has to reach the basin)
    - voxel_size_m: 0.5             # refinement on the selected primitives
      sample_fraction: 1.0
      max_outer_iterations: 8
      residual: point_to_plane
      neighborhood: voxel
      homogenize: false             # every planar primitive: more data, lower variance
      sigma_tolerance: 0.5          # converged: the result's `converged`
  rotation_tolerance_deg: 0.0001    # [deg] a roll/pitch change below this counts as none
  translation_tolerance_m: 1.0e-05  # [m] the same for x/y
  relative_cost_tolerance: 0.0      # paper's test: a level also converges when its solve changed
                                    # the cost by less than this (relative); 0 = off

starts:                            # several starts of the first level (wide basin)
  count: 3                          # the initial guess and count - 1 displaced ones; 1 = off
  spread_deg: 5.0                   # [deg] roll/pitch displacement of the extra starts
  spread_m: 0.05                    # [m] x/y displacement of the extra starts
  agree_deg: 0.1                    # [deg] ends agree when roll and pitch differ less than this
  agree_m: 0.01                     # [m] ... and x and y less than this (coarse level)
  confirm_sigmas: 3.0               # a start that did not agree runs the finer levels too and
                                    # agrees when within this x the result's 1-sigma of it

observability:                      # the 1-sigma (docs/trust.md) and the verdict's thresholds
  # cluster_robust (the sandwich over clusters of primitives and motor-angle bins) |
  # independent (sigma^2 H^-1: every residual independent; too small)
  covariance: cluster_robust
  cluster_size_m: 0.0               # [m] primitives in one cube of this edge: one cluster;
                                    # 0 = one per primitive
  sigma_scale: 1.6                 # factor on every 1-sigma, calibrated on the benchmark matrix
  weak_rotation_deg: 0.01           # [deg] 1-sigma of roll/pitch above this: "weak"
  weak_translation_m: 0.0005        # [m] 1-sigma of x/y above this: "weak"
  weak_time_offset_s: 0.001         # [s] 1-sigma of the time offset above this: "weak"
  unconstrained_factor: 20.0        # 1-sigma above factor * weak threshold: "unconstrained"
  min_translation_sensitivity: 0.001  # [1/m^2] x/y whose sensitivity (the mean squared
                                    # horizontal part of the normals a residual sees) is below
                                    # this are "unconstrained" (floor only: ~1e-5; scenes with
                                    # walls: 0.07 to 0.3), below 10x this "weak"
  min_rotation_sensitivity: 0.001   # [m^2 / rad^2] roll/pitch with a sensitivity below this are
                                    # "unconstrained", below 10x "weak"
  min_rotation_deg: 300.0           # [deg] less motor travel over the scan adds a hint
