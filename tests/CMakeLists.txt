# SPDX-License-Identifier: Apache-2.0
include(GoogleTest)

# limo_add_test(<name> [SOURCES <extra files...>] LINK <targets...> [CLI] [SLOW <patterns...>])
# A GoogleTest program from <name>.cpp that links the layers it tests, and nothing more; tests
# are white-box, so src/ (the layers' private headers) is on their private include path. CLI: the
# test runs the built `limo` (LIMO_CLI is its path). SLOW: the tests matching these GoogleTest
# filter patterns (`Suite.Name`, `Suite.*`; `*` for all) get the ctest label `slow`. They are the
# whole-calibration end-to-end runs; the Release suite runs them, the sanitizer suite
# (scripts/test_sanitizers.sh, `ctest -LE slow`) leaves them out. A pattern that no longer
# matches labels nothing, so a renamed test falls back into the sanitizer suite.
function(limo_add_test name)
  cmake_parse_arguments(T "CLI" "" "SOURCES;LINK;SLOW" ${ARGN})
  add_executable(${name} ${name}.cpp ${T_SOURCES})
  # C++17 even with no layer to bring it (test_cli_determinism links none; Clang 14 defaults to
  # C++14, GCC 12 to C++17).
  target_compile_features(${name} PRIVATE cxx_std_17)
  target_link_libraries(${name} PRIVATE ${T_LINK} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_compile_definitions(${name} PRIVATE LIMO_DATA_DIR="${LIMO_DATA_DIR}"
                                             LIMO_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  if(T_CLI)
    target_compile_definitions(${name} PRIVATE LIMO_CLI="$<TARGET_FILE:limo_cli>")
    add_dependencies(${name} limo_cli)
  endif()
  limo_set_warnings(${name})
  if(T_SLOW)
    # Discovered twice, once per side of the filter (GoogleTest.cmake allows several calls).
    list(JOIN T_SLOW ":" slow)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "${slow}"
                         PROPERTIES LABELS slow)
    if(NOT slow STREQUAL "*")
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 TEST_FILTER "-${slow}")
    endif()
  else()
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
  endif()
endfunction()

# The independent reference implementations of tests/npm/ (the MCAP reference library and the ROS
# 2 CDR serializer of the npm registry, pinned by tests/npm/package-lock.json): scripts/test.sh
# installs them with `npm ci --prefix <build>/npm --ignore-scripts`. limo_use_npm(<target>) tells
# a test where node and the packages are (tests/npm/npm_run.hpp); without them its tests skip,
# with LIMO_REQUIRE_NPM=1 (scripts/test.sh) they fail.
find_program(LIMO_NODE NAMES node nodejs DOC "node, for the tests/npm reference implementations")
set(LIMO_NPM_DIR "${PROJECT_BINARY_DIR}/npm")
configure_file(npm/package.json "${LIMO_NPM_DIR}/package.json" COPYONLY)
configure_file(npm/package-lock.json "${LIMO_NPM_DIR}/package-lock.json" COPYONLY)
function(limo_use_npm target)
  set(node "${LIMO_NODE}")
  if(NOT node)
    set(node "")
  endif()
  target_compile_definitions(${target} PRIVATE LIMO_NODE="${node}"
                                               LIMO_NPM_MODULES="${LIMO_NPM_DIR}/node_modules")
endfunction()

set(cli "")
if(TARGET limo_cli)
  set(cli CLI)
endif()

# core and io
limo_add_test(test_config LINK limo::io yaml-cpp)
if(CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  # It counts a struct's fields by brace-initialising it with 0, 1, 2, ... values in an
  # unevaluated SFINAE probe; Clang (unlike GCC) warns there about every field a probe leaves out.
  target_compile_options(test_config PRIVATE -Wno-missing-field-initializers)
endif()
limo_add_test(test_io LINK limo::io)
limo_add_test(test_rig_io LINK limo::io limo::pipeline yaml-cpp ${cli})
limo_add_test(test_export LINK limo::io limo::pipeline yaml-cpp ${cli})
# the pipeline's stages (test_residuals: analytic Jacobians against Ceres' automatic
# differentiation; test_solve_reduced, test_solve_pairs: against a Ceres solve of the same blocks,
# threads limited with tbb::global_control)
limo_add_test(test_motor LINK limo::pipeline)
limo_add_test(test_stages LINK limo::pipeline)
limo_add_test(test_residuals LINK limo::pipeline Ceres::ceres)
limo_add_test(test_solve_reduced LINK limo::pipeline Ceres::ceres TBB::tbb)
limo_add_test(test_solve_pairs LINK limo::pipeline Ceres::ceres TBB::tbb)
# the simulator, and the whole calibration on simulated scenes
limo_add_test(test_simulate LINK limo::sim)
limo_add_test(test_calibrate LINK limo::pipeline limo::sim
              SLOW Calibrate.VanillaBaselineRunsOnTheSameData Calibrate.IsDeterministic)
limo_add_test(test_trust LINK limo::pipeline limo::sim
              SLOW Determinism.* Starts.* Basin.* Degenerate.AWellConstrainedSceneIsOk
                   Degenerate.GroundPlaneOnlyHoldsXYAndSaysSo
                   Degenerate.LessThanAQuarterTurnIsWeakAndSaysWhy
                   Degenerate.LongNarrowCorridorIsHonest)
# Issue 15's basin corners on the issue15 condition of bench/conditions.hpp (header-only).
limo_add_test(test_basin LINK limo::pipeline limo::sim SLOW BasinCorners.*)
target_include_directories(test_basin PRIVATE ${PROJECT_SOURCE_DIR}/bench)
# Issue 15: the converged flag, the starts' agreement and the 1-sigma's coverage on fixed seeds.
limo_add_test(test_convergence LINK limo::pipeline limo::sim
              SLOW Converged.* Starts.* Sigma.CoversTheErrorOnFixedSeeds)
target_include_directories(test_convergence PRIVATE ${PROJECT_SOURCE_DIR}/bench)
limo_add_test(test_robustness LINK limo::limo limo::sim SLOW DisturbedSite.*)
limo_add_test(test_bad_input LINK limo::limo limo::sim)
# Joint calibration of several recordings (library and, with the CLI, repeated inputs).
limo_add_test(test_joint LINK limo::limo limo::sim ${cli}
              SLOW Joint.AFloorAndACorridorAddUpAndSayWhoConstrainsWhat
                   Joint.TwoWeakQuarterTurnsGiveOk Joint.OneTimeOffsetForAllRecordings
                   Joint.IsDeterministic Joint.OneRecordingIsTheSingleScanCalibrationBitForBit
                   JointCli.RepeatedInputsCalibrateJointlyAsTheLibraryDoes
                   JointCli.RepeatedBagsWithTheirOwnTopicsAndWindows)
# the evaluation and the experiments
limo_add_test(test_evaluate LINK limo::eval limo::sim)
limo_add_test(test_experiments LINK limo::eval limo::io limo::sim SLOW Sweep.* Stability.*)
# their files: one JSON and CSV writer (escaping, NaN as null), written atomically
limo_add_test(test_eval_writers LINK limo::eval yaml-cpp)
# inputs the fuzzers found, replayed (the message decoders need no ROS library)
limo_add_test(test_fuzz_regressions LINK limo::eval limo::io limo::bag_messages)
# ROS 2 CDR and the message decoders/encoders of both ROS: on messages rosbag2 itself wrote
# (read through libsqlite3); with Debian's ROS 1 message headers (header-only, plus
# roscpp_serialization), the ROS 1 encodings, MD5s and definitions against ros::serialization
limo_add_test(test_cdr LINK limo::bag_messages SQLite::SQLite3)
limo_use_npm(test_cdr)
if(LIMO_HAVE_ROSBAG)
  target_include_directories(test_cdr SYSTEM PRIVATE ${RosbagStorage_INCLUDE_DIR}
                             ${RosbagStorage_SENSOR_MSGS_INCLUDE_DIR}
                             ${RosbagStorage_STD_MSGS_INCLUDE_DIR})
  target_link_libraries(test_cdr PRIVATE ${RosbagStorage_roscpp_serialization_LIBRARY})
  target_compile_definitions(test_cdr PRIVATE LIMO_HAVE_ROS1_MSGS)
endif()
# the HTML report, opened in headless Chromium (Debian `chromium`), which must show every plot
# and log no console error
limo_add_test(test_report LINK limo::report limo::sim SLOW Chromium.*)

# any message between ROS 1 serialisation and ROS 2 CDR, by its definition: the real rosbag2
# recordings of data/ros2 (libsqlite3), and messages of Debian's ROS 1 headers when found
limo_add_test(test_transcode LINK limo::bag_messages SQLite::SQLite3
              $<$<BOOL:${LIMO_HAVE_ROSBAG}>:RosbagStorage::RosbagStorage>)
target_compile_definitions(test_transcode PRIVATE $<$<BOOL:${LIMO_HAVE_ROSBAG}>:LIMO_HAVE_ROSBAG>)
limo_use_npm(test_transcode)
# ROS 2 bags: the MCAP reader and writer (real rosbag2-written files in data/ros2)
limo_add_test(test_mcap LINK limo::bag_storage)
# rosbag2 without ROS 2: the sqlite3 storage, metadata.yaml and bag directories (real rosbag2
# files in data/ros2, files written and read by python3's sqlite3 module)
limo_add_test(test_rosbag2 LINK limo::bag_storage yaml-cpp zstd::libzstd_shared)
# ROS 2 bags of independent writers (tests/npm: @mcap/core, @foxglove/rosmsg2-serialization,
# python3's sqlite3) read by limo, and limo's read by them; calibrating from them = from the
# plain files (runs the built `limo`)
if(TARGET limo_cli)
  limo_add_test(test_bag_independent LINK limo::bag limo::io CLI
                SLOW IndependentBags.CalibrateLikeThePlainFiles)
  limo_use_npm(test_bag_independent)
endif()

# the nodes' live logic, shared by the ROS 1 and ROS 2 nodes, without ROS (limo/bag/live.hpp):
# the calibration window against ReadBag, live assembly against WriteAssembledBag, on simulated
# MCAP bags decoded message by message
limo_add_test(test_live LINK limo::bag limo::sim)

# ROS1 bags: the bag layer (test_bag: bags written with the rosbag C++ writer, read back) and the
# commands on bags (test_bag_cli: runs the built `limo`, and reads a bag written by Debian's
# python3-rosbag).
if(LIMO_HAVE_ROSBAG)
  limo_add_test(test_bag SOURCES bag_fixtures.cpp
                LINK limo::bag limo::io limo::sim RosbagStorage::RosbagStorage
                SLOW EveryStorage/BagVsFiles.*)
  if(TARGET limo_cli)
    limo_add_test(test_bag_cli LINK limo::io CLI
                  SLOW BagCli.EveryMessageTypeCalibratesLikeThePlainFiles
                       BagCli.Ros2BagsCalibrateInspectExtractAndAssemble)
    limo_add_test(test_eval_cli LINK limo::io CLI
                  SLOW EvalCli.EvaluateRanksTheRigsOnTheSameRegions
                       EvalCli.SweepAndStabilityWriteTheirFilesAndReport)
  endif()
endif()

# The command-line tool's output files are byte-identical for the same input and seed
# (limo --reproducible); runs the built `limo`.
if(TARGET limo_cli)
  limo_add_test(test_cli_determinism CLI SLOW CliDeterminism.SameInputAndSeedGiveIdenticalFiles)
endif()

# The README's C++ example ("From C++"), compiled from the README itself, so the README cannot
# drift from the library: the ```cpp block after the marker comment, written to the build tree.
set(readme_marker "<!-- The block below is compiled and run by the test suite")
file(READ "${PROJECT_SOURCE_DIR}/README.md" readme_text)
string(FIND "${readme_text}" "${readme_marker}" readme_at)
if(readme_at LESS 0)
  message(FATAL_ERROR "README.md: the C++ example's marker comment is missing")
endif()
string(SUBSTRING "${readme_text}" ${readme_at} -1 readme_text)
string(FIND "${readme_text}" "```cpp\n" readme_open)
math(EXPR readme_open "${readme_open} + 7")
string(SUBSTRING "${readme_text}" ${readme_open} -1 readme_text)
string(FIND "${readme_text}" "\n```" readme_close)
string(SUBSTRING "${readme_text}" 0 ${readme_close} readme_example)
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp"
     CONTENT "${readme_example}\n" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS "${PROJECT_SOURCE_DIR}/README.md")
add_executable(readme_example "${CMAKE_CURRENT_BINARY_DIR}/readme_example.cpp")
target_link_libraries(readme_example PRIVATE limo::limo)
limo_set_warnings(readme_example)
if(TARGET limo_cli)
  # Runs the example on a simulated scan: the same result as `limo calibrate`, bit for bit.
  limo_add_test(test_readme LINK limo::io CLI SLOW Readme.*)
  target_compile_definitions(test_readme PRIVATE
                             LIMO_README_EXAMPLE="$<TARGET_FILE:readme_example>")
  add_dependencies(test_readme readme_example)
endif()

# Each layer includes only itself and the layers below it; private headers stay in their layer.
find_package(Python3 COMPONENTS Interpreter QUIET)
if(Python3_Interpreter_FOUND)
  add_test(NAME layers_include_only_the_layers_below
           COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/tools/check_layers.py
                   ${PROJECT_SOURCE_DIR})
  # The report's calibration plot table (src/report/benchmark_calibration.inc) is what
  # scripts/calibration_table.py makes of docs/matrix.csv (scripts/bench_matrix.sh regenerates it).
  add_test(NAME benchmark_calibration_table_is_current
           COMMAND Python3::Interpreter ${PROJECT_SOURCE_DIR}/scripts/calibration_table.py --check
           WORKING_DIRECTORY ${PROJECT_SOURCE_DIR})
endif()

# The installed CMake package: `cmake --install` into a fresh prefix, a separate project
# (tests/package/consumer) found with find_package(limo_calib CONFIG), linked to limo::limo and
# limo::sim, installed there and run away from the source tree: it simulates a scan from the
# installed data and calibrates it. It builds a project of its own: slow.
set(package_flags "")
if(LIMO_SANITIZE)
  set(package_flags "-fsanitize=${LIMO_SANITIZE} -fno-omit-frame-pointer -fno-sanitize-recover=all")
endif()
add_test(NAME package_consumer
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/package/test_package.sh ${PROJECT_BINARY_DIR}
                 ${PROJECT_SOURCE_DIR} ${CMAKE_COMMAND} ${CMAKE_CXX_COMPILER} "${package_flags}")
set_tests_properties(package_consumer PROPERTIES LABELS slow TIMEOUT 900)
