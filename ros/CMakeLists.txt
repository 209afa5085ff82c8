# SPDX-License-Identifier: Apache-2.0
# The ROS1 nodes (Debian's roscpp, tf2_ros, topic_tools; no catkin): limo_calibrate_node and
# limo_assemble_node, laid out as the ROS package limo_calib in <build>/ros/package/limo_calib
# (package.xml, launch/, bin/) for roslaunch: put <build>/ros/package on ROS_PACKAGE_PATH.
set(LIMO_ROS_PACKAGE_DIR "${CMAKE_CURRENT_BINARY_DIR}/package/limo_calib")

# What the nodes share: the decoding of messages of any type (ShapeShifter) by the bag layer's
# decoders and the ROS message of an assembled cloud. The live logic (the input window, the live
# assembler) is the bag layer's (include/limo/bag/live.hpp), shared with the ROS 2 nodes.
add_library(limo_ros_core STATIC
  src/ros_streams.cpp
)
target_include_directories(limo_ros_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(limo_ros_core PUBLIC limo::limo limo::bag Ros1Node::Ros1Node)
limo_set_warnings(limo_ros_core)

foreach(node limo_calibrate_node limo_assemble_node)
  string(REGEX REPLACE "^limo_(.*)_node$" "\\1_node.cpp" source ${node})
  add_executable(${node} src/${source})
  target_link_libraries(${node} PRIVATE limo_ros_core)
  set_target_properties(${node} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${LIMO_ROS_PACKAGE_DIR}/bin)
  limo_set_warnings(${node})
endforeach()

# The package directory: package.xml and the launch files beside the executables.
configure_file(package.xml ${LIMO_ROS_PACKAGE_DIR}/package.xml COPYONLY)
foreach(launch calibrate.launch assemble.launch limo.launch)
  configure_file(launch/${launch} ${LIMO_ROS_PACKAGE_DIR}/launch/${launch} COPYONLY)
endforeach()

if(LIMO_BUILD_TESTS)
  # What the nodes add to the bag layer's live logic (tested without ROS in tests/test_live.cpp),
  # without a ROS master: ShapeShifter decoding and ToRosMessage, live assembly against
  # WriteAssembledBag's sensor_msgs::PointCloud2 on the same simulated stream.
  add_executable(test_ros_live test/test_live.cpp)
  target_link_libraries(test_ros_live PRIVATE limo_ros_core limo::sim RosbagStorage::RosbagStorage
                                              GTest::gtest GTest::gtest_main)
  target_compile_definitions(test_ros_live PRIVATE LIMO_DATA_DIR="${LIMO_DATA_DIR}")
  target_include_directories(test_ros_live PRIVATE "${PROJECT_SOURCE_DIR}/tests")  # cloud_points.hpp
  limo_set_warnings(test_ros_live)
  gtest_discover_tests(test_ros_live DISCOVERY_TIMEOUT 60)

  # Both nodes on a ROS master on loopback, fed by `rosbag play` of simulated bags, against
  # `limo calibrate --bag` and `limo assemble --out-bag` on the same bags.
  if(TARGET limo_cli AND Ros1Node_ROSCORE_EXECUTABLE AND Ros1Node_ROSLAUNCH_EXECUTABLE
     AND Ros1Node_ROSBAG_EXECUTABLE)
    add_test(NAME ros_nodes_integration
             COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/test/ros_integration.sh
                     $<TARGET_FILE:limo_cli> ${CMAKE_CURRENT_BINARY_DIR}/package
                     ${CMAKE_CURRENT_SOURCE_DIR}/test/check_ros_run.py)
    set_tests_properties(ros_nodes_integration PROPERTIES TIMEOUT 300 RUN_SERIAL TRUE)
  else()
    message(STATUS "limo: ROS integration test off (needs ros-core: roscore, roslaunch, rosbag)")
  endif()
endif()
