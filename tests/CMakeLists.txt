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
  test_evaluate
  test_experiments
  test_trust
  test_robustness
  test_bad_input
  test_fuzz_regressions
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
# test_rig_io also runs the built `limo` on a bad rig (exit code and message).
if(TARGET limo_cli)
  target_compile_definitions(test_rig_io PRIVATE LIMO_CLI="$<TARGET_FILE:limo_cli>")
  add_dependencies(test_rig_io limo_cli)
endif()

# ROS1 bags: the bag layer (test_bag: bags written with the rosbag C++ writer, read back) and the
# commands on bags (test_bag_cli: runs the built `limo`, and reads a bag written by Debian's
# python3-rosbag).
if(LIMO_HAVE_ROSBAG)
  add_executable(test_bag test_bag.cpp bag_fixtures.cpp)
  add_executable(test_bag_cli test_bag_cli.cpp)
  add_executable(test_eval_cli test_eval_cli.cpp)
  foreach(name test_bag test_bag_cli test_eval_cli)
    target_link_libraries(${name} PRIVATE limo::limo limo::bag RosbagStorage::RosbagStorage
                                          GTest::gtest GTest::gtest_main)
    target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
    target_compile_definitions(${name} PRIVATE LIMO_DATA_DIR="${LIMO_DATA_DIR}"
                                                LIMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    limo_set_warnings(${name})
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endforeach()
  if(TARGET limo_cli)
    foreach(name test_bag_cli test_eval_cli)
      target_compile_definitions(${name} PRIVATE LIMO_CLI="$<TARGET_FILE:limo_cli>")
      add_dependencies(${name} limo_cli)
    endforeach()
  endif()
endif()

# The HTML report: rendering checks, and the report opened in headless Chromium (Debian
# `chromium`), which must show every plot and log no console error.
add_executable(test_report test_report.cpp)
target_link_libraries(test_report PRIVATE limo::limo limo::report GTest::gtest GTest::gtest_main)
target_include_directories(test_report PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_compile_definitions(test_report PRIVATE LIMO_DATA_DIR="${LIMO_DATA_DIR}"
                                                LIMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
limo_set_warnings(test_report)
gtest_discover_tests(test_report DISCOVERY_TIMEOUT 60)

# The command-line tool's output files are byte-identical for the same input and seed
# (limo --reproducible); runs the built `limo`.
if(TARGET limo_cli)
  add_executable(test_cli_determinism test_cli_determinism.cpp)
  target_link_libraries(test_cli_determinism PRIVATE GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_cli_determinism PRIVATE LIMO_CLI="$<TARGET_FILE:limo_cli>")
  add_dependencies(test_cli_determinism limo_cli)
  limo_set_warnings(test_cli_determinism)
  gtest_discover_tests(test_cli_determinism DISCOVERY_TIMEOUT 60)
endif()
