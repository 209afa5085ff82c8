# SPDX-License-Identifier: Apache-2.0
cmake_minimum_required(VERSION 3.21)
project(limo_calib VERSION 0.1.0 LANGUAGES CXX)

option(LIMO_BUILD_TESTS "Build the GoogleTest suite" ${PROJECT_IS_TOP_LEVEL})
option(LIMO_BUILD_BENCHMARKS "Build the Google Benchmark programs in bench/" OFF)
option(LIMO_BUILD_APPS "Build the limo command-line tool" ON)
option(LIMO_WERROR "Treat compiler warnings as errors" OFF)
option(LIMO_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (Clang only, scripts/fuzz.sh)" OFF)
set(LIMO_WITH_ROSBAG AUTO CACHE STRING
    "Build the ROS1 bag reader/writer (limo::bag, the bag commands): ON, OFF or AUTO (if found)")
set_property(CACHE LIMO_WITH_ROSBAG PROPERTY STRINGS ON OFF AUTO)
set(LIMO_WITH_ROS AUTO CACHE STRING
    "Build the ROS1 nodes in ros/ (limo_calibrate_node, limo_assemble_node): ON, OFF or AUTO")
set_property(CACHE LIMO_WITH_ROS PROPERTY STRINGS ON OFF AUTO)
set(LIMO_BUILD_PYTHON AUTO CACHE STRING
    "Build the Python module limo_calib (pybind11, python3-dev, numpy): ON, OFF or AUTO")
set_property(CACHE LIMO_BUILD_PYTHON PROPERTY STRINGS ON OFF AUTO)
set(LIMO_WITH_ROS2 AUTO CACHE STRING
    "Build the ROS 2 layer over DDS in ros2/ (Cyclone DDS, no ROS 2 needed): ON, OFF or AUTO")
set_property(CACHE LIMO_WITH_ROS2 PROPERTY STRINGS ON OFF AUTO)
set(LIMO_SANITIZE "" CACHE STRING
    "Sanitizers for every target of the project, e.g. address,undefined (empty: none)")
if(LIMO_SANITIZE)
  # Before any add_subdirectory, so the library, the CLI and the tests all get them; every
  # report is fatal (-fno-sanitize-recover=all), see scripts/test_sanitizers.sh.
  add_compile_options(-fsanitize=${LIMO_SANITIZE} -fno-omit-frame-pointer
                      -fno-sanitize-recover=all)
  add_link_options(-fsanitize=${LIMO_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all)
endif()
if(LIMO_BUILD_FUZZERS)
  # The fuzzers link the very layer targets the tests link (with the sanitizers of
  # LIMO_SANITIZE); fuzz/CMakeLists.txt adds libFuzzer's coverage instrumentation to the layers
  # whose parsers they run, and to those only (scripts/build_sanitize.sh: one build for the
  # sanitizer suite and the fuzzers).
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "LIMO_BUILD_FUZZERS=ON needs Clang with libFuzzer (Debian: clang-14 and "
                        "libclang-rt-14-dev); configure with CC=clang CXX=clang++ (got "
                        "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}), or run scripts/fuzz.sh")
  endif()
endif()

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

list(APPEND CMAKE_MODULE_PATH "${CMAKE_CURRENT_SOURCE_DIR}/cmake")
include(LimoHelpers)

# Every dependency is a Debian 12 package; nothing is downloaded at build time.
limo_require(Eigen3 3.4 libeigen3-dev NO_MODULE)
limo_require(Ceres 2.1 libceres-dev)
limo_require(TBB "" libtbb-dev)
limo_require(yaml-cpp "" libyaml-cpp-dev)
limo_require(liblzf "" liblzf-dev)
# ROS 2 bags: MCAP chunks (zstd, LZ4 frames) and rosbag2's sqlite3 storage.
limo_require(zstd "" libzstd-dev)
limo_require(SQLite3 "" libsqlite3-dev)
find_package(PkgConfig QUIET)
if(PkgConfig_FOUND)
  pkg_check_modules(LZ4 QUIET IMPORTED_TARGET liblz4)
endif()
if(NOT TARGET PkgConfig::LZ4)
  message(FATAL_ERROR "limo-calib needs LZ4: apt-get install liblz4-dev pkg-config "
                      "(or run scripts/install_deps.sh)")
endif()

# Position-independent code for every target, always (not only when the Python module is
# built): the static layers link into the Python extension (python/), and every build compiles
# the same code.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

set(LIMO_DATA_DIR "${CMAKE_CURRENT_SOURCE_DIR}/data")
# Programs find the data at run time in <an ancestor of their directory>/share/limo_calib/data
# (limo::FindDataFile): in the build tree that is a link to the source's data/.
file(MAKE_DIRECTORY "${PROJECT_BINARY_DIR}/share/limo_calib")
file(CREATE_LINK "${LIMO_DATA_DIR}" "${PROJECT_BINARY_DIR}/share/limo_calib/data" SYMBOLIC)
include(GNUInstallDirs)
install(DIRECTORY "${LIMO_DATA_DIR}/livox" DESTINATION "${CMAKE_INSTALL_DATADIR}/limo_calib/data"
        COMPONENT runtime)

add_subdirectory(src)
# The HTML report (zlib for the PNG cloud views): a layer above the evaluation.
limo_require(ZLIB "" zlib1g-dev)
add_subdirectory(src/report)
# ROS1 bags (librosbag-storage-dev, libsensor-msgs-dev, libstd-msgs-dev): an optional layer
# above the pipeline; no layer below it includes a ROS header. Its message decoders need no ROS
# library and are always built.
set(LIMO_HAVE_ROSBAG OFF)
if(NOT LIMO_WITH_ROSBAG STREQUAL "OFF")
  find_package(RosbagStorage QUIET)
  if(RosbagStorage_FOUND)
    set(LIMO_HAVE_ROSBAG ON)
  elseif(LIMO_WITH_ROSBAG STREQUAL "ON")
    message(FATAL_ERROR "LIMO_WITH_ROSBAG=ON needs: apt-get install librosbag-storage-dev "
                        "libsensor-msgs-dev libstd-msgs-dev (or run scripts/install_deps.sh)")
  else()
    message(STATUS "limo: ROS1 bag support off (librosbag-storage-dev not found)")
  endif()
endif()
add_subdirectory(src/bag)
# The libraries, headers, config/ and the CMake package (cmake --install).
include(LimoInstall)
# `cpack -G DEB` (scripts/package_deb.sh): the packages limo-calib and limo-calib-dev.
include(LimoPackage)
if(LIMO_BUILD_APPS)
  limo_require(CLI11 "" libcli11-dev)
  add_subdirectory(apps)
endif()
if(LIMO_BUILD_TESTS)
  enable_testing()
  limo_require(GTest "" libgtest-dev)
  add_subdirectory(tests)
endif()
# The Python module limo_calib (pybind11; python/): built when pybind11, Python 3 and numpy
# are found (LIMO_BUILD_PYTHON AUTO), a layer above the bag layer. After the tests: python/
# adds its pytest suite.
add_subdirectory(python)
# ROS1 nodes (roscpp, tf2_ros, topic_tools, ...; ros/): a layer above the bag layer, whose
# decoders they feed with the bytes of live messages. After the tests: ros/ adds its own.
if(NOT LIMO_WITH_ROS STREQUAL "OFF")
  find_package(Ros1Node QUIET)
  if(Ros1Node_FOUND AND LIMO_HAVE_ROSBAG)
    add_subdirectory(ros)
  elseif(LIMO_WITH_ROS STREQUAL "ON")
    message(FATAL_ERROR "LIMO_WITH_ROS=ON needs the bag layer (LIMO_WITH_ROSBAG) and: apt-get "
                        "install libroscpp-dev libtf2-ros-dev libtopic-tools-dev libstd-srvs-dev "
                        "libdiagnostic-msgs-dev libgeometry-msgs-dev (or run "
                        "scripts/install_deps.sh)")
  else()
    message(STATUS "limo: ROS1 nodes off (libroscpp-dev, libtf2-ros-dev, libtopic-tools-dev, "
                   "... or the bag layer not found)")
  endif()
endif()
# The ROS 2 layer over DDS (ros2/): Cyclone DDS (cyclonedds-dev, cyclonedds-tools for idlc) for
# transport and discovery, the ROS 2 message types compiled from IDL at build time; a layer above
# the bag layer. After the tests: ros2/ adds its own.
if(NOT LIMO_WITH_ROS2 STREQUAL "OFF")
  find_package(CycloneDDS CONFIG QUIET)
  if(CycloneDDS_FOUND AND COMMAND idlc_generate)
    add_subdirectory(ros2)
  elseif(LIMO_WITH_ROS2 STREQUAL "ON")
    message(FATAL_ERROR "LIMO_WITH_ROS2=ON needs: apt-get install cyclonedds-dev cyclonedds-tools "
                        "(or run scripts/install_deps.sh)")
  else()
    message(STATUS "limo: ROS 2 layer off (cyclonedds-dev, cyclonedds-tools not found)")
  endif()
endif()
if(LIMO_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
if(LIMO_BUILD_BENCHMARKS)
  limo_require(benchmark "" libbenchmark-dev)
  limo_require(nanoflann "" libnanoflann-dev)  # bench_knn's kd-tree comparison
  limo_require(CLI11 "" libcli11-dev)
  add_subdirectory(bench)
endif()
