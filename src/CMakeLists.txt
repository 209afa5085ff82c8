# SPDX-License-Identifier: Apache-2.0
# The library, one target per layer; a layer links only the layers below it
# (docs/architecture.md):
#   core      types, errors, every parameter struct, the result, data files      (Eigen)
#   pipeline  the paper's stages, the solvers, the uncertainty, Calibrate()      (Ceres, TBB)
#   io        point clouds, encoder CSV, rig / config / result YAML              (yaml-cpp, lzf)
#   sim       the ground-truth simulator                                         (io)
#   eval      planar regions, the paper's evaluation, sweep and stability       (pipeline, io)
# Above them, in their own folders: bag (ROS1 bags), report (HTML), then ros/ and apps/.
add_subdirectory(core)
add_subdirectory(pipeline)
add_subdirectory(io)
add_subdirectory(sim)
add_subdirectory(eval)

# limo::limo, the common path: read files, calibrate, write the result (no simulator, no
# evaluation).
add_library(limo INTERFACE)
add_library(limo::limo ALIAS limo)
target_link_libraries(limo INTERFACE limo::core limo::pipeline limo::io)
