# SPDX-License-Identifier: Apache-2.0
# The ROS 2 layer over DDS directly, with no ROS 2 installed (issue 14), a layer above the bag
# layer like ros/ for ROS 1:
#   limo::ros2        ROS 2's names, QoS profiles and domain on DDS (conventions.cpp), Cyclone
#                     DDS helpers (dds.cpp)
#   limo::ros2_node   the node: calibrate and assemble roles over DDS; the program limo_ros2
#   limo_ros2_types   the ROS 2 message types from IDL (idl/: written from the ROS 2 .msg files,
#                     named as rmw names them on DDS), compiled for Cyclone DDS (Debian's
#                     cyclonedds-dev, the version ROS 2 Humble's rmw_cyclonedds uses) by its idlc
#                     at build time
# and, for the tests, the same IDL compiled for Fast DDS (libfastrtps-dev, ROS 2's default RMW)
# by fastddsgen: the independent peer that proves the conventions.
enable_language(C)
set(LIMO_ROS2_IDL builtin_interfaces std_msgs sensor_msgs geometry_msgs tf2_msgs diagnostic_msgs
                  livox_ros_driver2 limo_msgs)
set(limo_ros2_idl_files "")
foreach(f ${LIMO_ROS2_IDL})
  list(APPEND limo_ros2_idl_files "${CMAKE_CURRENT_SOURCE_DIR}/idl/${f}.idl")
endforeach()

idlc_generate(TARGET limo_ros2_cyclone_idl FILES ${limo_ros2_idl_files}
              INCLUDES "${CMAKE_CURRENT_SOURCE_DIR}/idl")
# The generated C sources compile here once (an INTERFACE library hands its sources to whoever
# links it), without the project's C++ warning flags: generated code.
add_library(limo_ros2_types STATIC)
target_link_libraries(limo_ros2_types PRIVATE limo_ros2_cyclone_idl PUBLIC CycloneDDS::ddsc)
target_include_directories(limo_ros2_types PUBLIC "${CMAKE_CURRENT_BINARY_DIR}")

add_library(limo_ros2 STATIC src/conventions.cpp src/dds.cpp)
add_library(limo::ros2 ALIAS limo_ros2)
target_include_directories(limo_ros2 PUBLIC "${PROJECT_SOURCE_DIR}/include")
target_link_libraries(limo_ros2 PUBLIC limo::core limo::bag limo_ros2_types)
target_compile_features(limo_ros2 PUBLIC cxx_std_17)
limo_set_warnings(limo_ros2)

# The node: its settings and YAML (node_config.cpp), the participant and loop (node.cpp), the
# two roles (calibrate_role.cpp, assemble_role.cpp); the program limo_ros2 (limo_ros2.cpp).
add_library(limo_ros2_node STATIC src/node.cpp src/node_config.cpp src/calibrate_role.cpp
                                  src/assemble_role.cpp)
add_library(limo::ros2_node ALIAS limo_ros2_node)
target_link_libraries(limo_ros2_node PUBLIC limo::ros2 limo::pipeline limo::io PRIVATE yaml-cpp)
limo_set_warnings(limo_ros2_node)
if(LIMO_BUILD_APPS)
  add_executable(limo_ros2_cli src/limo_ros2.cpp)
  target_link_libraries(limo_ros2_cli PRIVATE limo_ros2_node CLI11::CLI11)
  set_target_properties(limo_ros2_cli PROPERTIES OUTPUT_NAME limo_ros2
                                                 RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  limo_set_warnings(limo_ros2_cli)
  install(TARGETS limo_ros2_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
endif()

if(LIMO_BUILD_TESTS)
  # The node in one process on Cyclone DDS against the library on the same bag.
  add_executable(test_ros2_node test/test_node.cpp)
  target_link_libraries(test_ros2_node PRIVATE limo_ros2_node limo::sim GTest::gtest
                                               GTest::gtest_main)
  target_include_directories(test_ros2_node PRIVATE "${PROJECT_SOURCE_DIR}/tests")  # cloud_points.hpp
  if(TARGET limo_ros2_cli)
    target_compile_definitions(test_ros2_node PRIVATE LIMO_ROS2_BIN="$<TARGET_FILE:limo_ros2_cli>")
    add_dependencies(test_ros2_node limo_ros2_cli)
  endif()
  limo_set_warnings(test_ros2_node)
  gtest_discover_tests(test_ros2_node DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds)

  # The Fast DDS peer's types: fastddsgen on the same IDL (C++ with Fast CDR).
  find_package(fastrtps CONFIG QUIET)
  find_program(LIMO_FASTDDSGEN fastddsgen)
  if(fastrtps_FOUND AND LIMO_FASTDDSGEN)
    set(fdir "${CMAKE_CURRENT_BINARY_DIR}/fastdds")
    set(fsources "")
    foreach(f ${LIMO_ROS2_IDL})
      list(APPEND fsources "${fdir}/${f}.cxx" "${fdir}/${f}PubSubTypes.cxx")
    endforeach()
    add_custom_command(OUTPUT ${fsources}
                       COMMAND ${CMAKE_COMMAND} -E make_directory "${fdir}"
                       COMMAND ${LIMO_FASTDDSGEN} -replace -I "${CMAKE_CURRENT_SOURCE_DIR}/idl"
                               -d "${fdir}" ${limo_ros2_idl_files}
                       DEPENDS ${limo_ros2_idl_files}
                       COMMENT "fastddsgen: the ROS 2 message types for the Fast DDS test peer")
    add_library(limo_ros2_fastdds_types STATIC ${fsources})
    target_include_directories(limo_ros2_fastdds_types PUBLIC "${CMAKE_CURRENT_BINARY_DIR}")
    target_link_libraries(limo_ros2_fastdds_types PUBLIC fastrtps fastcdr)

    # The conventions, and a Fast DDS participant and a Cyclone DDS one on one host exchanging
    # ROS 2 messages, the names read from DDS discovery.
    add_executable(test_ros2_dds test/test_dds.cpp)
    target_link_libraries(test_ros2_dds PRIVATE limo::ros2 limo::bag limo_ros2_fastdds_types
                                                GTest::gtest GTest::gtest_main)
    limo_set_warnings(test_ros2_dds)
    gtest_discover_tests(test_ros2_dds DISCOVERY_TIMEOUT 60 PROPERTIES LABELS dds)

    # The node's integration test: the independent Fast DDS peer plays a simulated ROS 2 bag to
    # limo_ros2 (Cyclone DDS) on loopback, records what it publishes and checks it against the
    # CLI on the same bag, and what discovery reports against ROS 2's conventions.
    add_executable(limo_ros2_peer test/ros2_peer.cpp)
    target_link_libraries(limo_ros2_peer PRIVATE limo::bag limo::io limo_ros2_fastdds_types
                                                 yaml-cpp)
    set_target_properties(limo_ros2_peer PROPERTIES RUNTIME_OUTPUT_DIRECTORY
                                                    ${PROJECT_BINARY_DIR}/bin)
    limo_set_warnings(limo_ros2_peer)
    if(TARGET limo_cli AND TARGET limo_ros2_cli)
      add_test(NAME ros2_nodes_integration
               COMMAND bash "${CMAKE_CURRENT_SOURCE_DIR}/test/ros2_integration.sh"
                       $<TARGET_FILE:limo_cli> $<TARGET_FILE:limo_ros2_cli>
                       $<TARGET_FILE:limo_ros2_peer>)
      set_tests_properties(ros2_nodes_integration PROPERTIES LABELS "dds;slow" TIMEOUT 400
                                                            RUN_SERIAL TRUE)
    endif()
  else()
    message(STATUS "limo: ROS 2 interoperation tests off (libfastrtps-dev and fastddsgen not "
                   "found)")
  endif()
endif()
