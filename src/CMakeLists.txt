# SPDX-License-Identifier: Apache-2.0
# The core library: one file per pipeline stage, plus I/O and the simulator.
add_library(limo
  # foundations
  error.cpp
  types.cpp
  config.cpp
  # I/O
  io_pcd.cpp
  io_ply.cpp
  io_encoder.cpp
  io_fields.cpp
  io_stream.cpp
  rig_io.cpp
  # pipeline stages (paper section IV)
  motor.cpp
  preprocess.cpp
  assemble.cpp
  kernels.cpp
  neighbors.cpp
  plane_fit.cpp
  homogenize.cpp
  correspondences.cpp
  residuals.cpp
  solve.cpp
  solve_reduced.cpp
  uncertainty.cpp
  calibrate.cpp
  # evaluation and the paper's experiments (Sec. V)
  evaluate.cpp
  experiments.cpp
  # simulator
  sim_mid360.cpp
  sim_scene.cpp
  sim_disturbances.cpp
  sim_real_scene.cpp
  simulate.cpp
)
add_library(limo::limo ALIAS limo)
target_compile_features(limo PUBLIC cxx_std_17)
set_target_properties(limo PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_include_directories(limo
  PUBLIC $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include> $<INSTALL_INTERFACE:include>
  PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(limo
  PUBLIC Eigen3::Eigen
  PRIVATE Ceres::ceres TBB::tbb yaml-cpp liblzf::liblzf)
target_compile_definitions(limo PRIVATE
  LIMO_DEFAULT_BEAM_TABLE="${LIMO_DATA_DIR}/livox/mid360_first10000.csv")
limo_set_warnings(limo)
