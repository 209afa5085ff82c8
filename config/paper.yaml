# The paper's method alone (LiMo-Calib, Sec. IV) with no refinement: adaptive kNN kernels,
# distance-weighted planes, planarity weights, normal homogenization and the pair residual of
# eq. 4, coarse-to-fine 2.0 m (1/8 of the points) then 1.0 m voxels. Used by the benchmark to
# compare against the default (`limo`), which refines with the point-to-plane residual.
# Keys absent here keep the defaults of config/default.yaml.
method: limo
outer:
  levels:
    - voxel_size_m: 2.0
      sample_fraction: 0.125
      max_outer_iterations: 4
      residual: point_pair
      neighborhood: adaptive_knn
      homogenize: true
    - voxel_size_m: 1.0
      sample_fraction: 1.0
      max_outer_iterations: 6
      residual: point_pair
      neighborhood: adaptive_knn
      homogenize: true
starts:
  count: 1                          # one start, as the paper
