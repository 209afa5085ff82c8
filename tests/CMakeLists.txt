# SPDX-License-Identifier: Apache-2.0
include(GoogleTest)
set(LIMO_TESTS
  test_config
  test_io
  test_rig_io
  test_motor
  test_stages
  test_residuals
  test_solve_reduced
  test_simulate
  test_calibrate
)
foreach(name IN LISTS LIMO_TESTS)
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE limo::limo GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE LIMO_DATA_DIR="${LIMO_DATA_DIR}"
                                              LIMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  limo_set_warnings(${name})
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endforeach()
# test_residuals checks analytic Jacobians against Ceres' automatic differentiation.
target_link_libraries(test_residuals PRIVATE Ceres::ceres)
# test_solve_reduced limits the thread count with tbb::global_control and compares with a
# Ceres solve of the same residual blocks run to machine precision.
target_link_libraries(test_solve_reduced PRIVATE Ceres::ceres TBB::tbb)
# The YAML tests parse files with yaml-cpp directly.
target_link_libraries(test_config PRIVATE yaml-cpp)
target_link_libraries(test_rig_io PRIVATE yaml-cpp)
