# SPDX-License-Identifier: Apache-2.0
# Accuracy (ground truth) and speed (Google Benchmark) programs; not installed.
add_executable(limo_accuracy accuracy.cpp)
target_link_libraries(limo_accuracy PRIVATE limo::limo limo::sim CLI11::CLI11)
target_compile_definitions(limo_accuracy PRIVATE LIMO_DATA_DIR="${LIMO_DATA_DIR}")
set_target_properties(limo_accuracy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
limo_set_warnings(limo_accuracy)

add_executable(limo_bench_speed bench_speed.cpp)
target_link_libraries(limo_bench_speed PRIVATE limo::limo limo::sim benchmark::benchmark)
target_compile_definitions(limo_bench_speed PRIVATE LIMO_BUILD_TYPE="${CMAKE_BUILD_TYPE}")
set_target_properties(limo_bench_speed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
limo_set_warnings(limo_bench_speed)

# Neighbour search: limo's exact voxel-grid kNN against a nanoflann kd-tree (docs/method.md).
add_executable(limo_bench_knn bench_knn.cpp)
target_link_libraries(limo_bench_knn PRIVATE limo::limo limo::sim benchmark::benchmark nanoflann::nanoflann
                                              TBB::tbb)
set_target_properties(limo_bench_knn PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
limo_set_warnings(limo_bench_knn)

# Bag reading speed (docs/bag_speed.md).
if(LIMO_HAVE_ROSBAG)
  add_executable(limo_bench_bag bench_bag.cpp)
  target_link_libraries(limo_bench_bag PRIVATE limo::limo limo::sim limo::bag benchmark::benchmark)
  set_target_properties(limo_bench_bag PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  limo_set_warnings(limo_bench_bag)
endif()

# docs/RESULTS.md: the paper's Table I on the three simulated site kinds (scripts/results.sh).
add_executable(limo_results results.cpp)
target_link_libraries(limo_results PRIVATE limo::limo limo::sim limo::report CLI11::CLI11)
set_target_properties(limo_results PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
limo_set_warnings(limo_results)

# docs/basin.md: success rate over a grid of initial errors (scripts/bench_basin.sh). It shares
# the matrix's named conditions (conditions.hpp, header-only) with limo_matrix.
add_executable(limo_basin basin.cpp conditions.hpp)
target_link_libraries(limo_basin PRIVATE limo::limo limo::sim CLI11::CLI11)
target_compile_definitions(limo_basin PRIVATE LIMO_DATA_DIR="${LIMO_DATA_DIR}")
set_target_properties(limo_basin PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
limo_set_warnings(limo_basin)

# The ROS nodes' per-frame work, without a ROS master (README, "Running on the robot").
if(TARGET limo_ros_core)
  add_executable(limo_bench_ros_live bench_ros_live.cpp)
  target_link_libraries(limo_bench_ros_live PRIVATE limo_ros_core limo::sim
                                                    RosbagStorage::RosbagStorage benchmark::benchmark)
  set_target_properties(limo_bench_ros_live PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                       ${PROJECT_BINARY_DIR}/bin)
  limo_set_warnings(limo_bench_ros_live)
endif()

# The ROS 2 node's per-frame latency on DDS (README, "Running on a ROS 2 robot").
if(TARGET limo_ros2_node)
  add_executable(limo_bench_ros2_live bench_ros2_live.cpp)
  target_link_libraries(limo_bench_ros2_live PRIVATE limo_ros2_node limo::sim benchmark::benchmark)
  set_target_properties(limo_bench_ros2_live PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                        ${PROJECT_BINARY_DIR}/bin)
  limo_set_warnings(limo_bench_ros2_live)
endif()

# ROS 2 CDR decoding: limo's own decoder against Debian's libfastcdr (libfastcdr-dev), which is
# a dependency of this program only; skipped when it is not installed.
find_package(fastcdr QUIET)
if(fastcdr_FOUND)
  add_executable(limo_bench_cdr bench_cdr.cpp)
  target_link_libraries(limo_bench_cdr PRIVATE limo::bag_messages fastcdr benchmark::benchmark)
  set_target_properties(limo_bench_cdr PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  limo_set_warnings(limo_bench_cdr)
else()
  message(STATUS "limo: bench_cdr skipped (libfastcdr-dev not found)")
endif()

# docs/matrix.md: the adverse-condition matrix of issue 15 (scripts/bench_matrix.sh).
add_executable(limo_matrix matrix.cpp conditions.hpp)
target_link_libraries(limo_matrix PRIVATE limo::limo limo::sim CLI11::CLI11)
target_compile_definitions(limo_matrix PRIVATE LIMO_DATA_DIR="${LIMO_DATA_DIR}")
set_target_properties(limo_matrix PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
limo_set_warnings(limo_matrix)
