# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets for the parsers (LIMO_BUILD_FUZZERS=ON; see fuzz/README.md and
# scripts/fuzz.sh). The library sources a parser needs are compiled again here with
# -fsanitize=fuzzer-no-link,address,undefined into small fuzz-only static libraries, so that the
# normal `limo` target (and Ceres, which no parser needs) stays out of the fuzzers.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "LIMO_BUILD_FUZZERS=ON needs Clang with libFuzzer (Debian: clang-14 and "
                      "libclang-rt-14-dev); configure with CC=clang CXX=clang++ (got "
                      "${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER}), or run scripts/fuzz.sh")
endif()

# Every sanitizer report is fatal (-fno-sanitize-recover), so libFuzzer sees it as a crash.
set(LIMO_FUZZ_SANITIZERS address,undefined)
set(LIMO_FUZZ_COMMON_FLAGS -g -fno-omit-frame-pointer -fno-sanitize-recover=all)
set(LIMO_SRC ${PROJECT_SOURCE_DIR}/src)

# limo_fuzz_library(<name> <sources...>): sources instrumented for coverage and sanitizers.
function(limo_fuzz_library name)
  add_library(${name} STATIC ${ARGN})
  target_compile_features(${name} PUBLIC cxx_std_17)
  set_target_properties(${name} PROPERTIES CXX_EXTENSIONS OFF)
  target_include_directories(${name} PUBLIC ${PROJECT_SOURCE_DIR}/include ${LIMO_SRC})
  target_compile_options(${name} PRIVATE -fsanitize=fuzzer-no-link,${LIMO_FUZZ_SANITIZERS}
                                         ${LIMO_FUZZ_COMMON_FLAGS})
  target_link_libraries(${name} PUBLIC Eigen3::Eigen)
  limo_set_warnings(${name})
endfunction()

# limo_fuzz_target(<name> <libraries...>): fuzz_<name> from fuzz_<name>.cpp.
function(limo_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  set_target_properties(fuzz_${name} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${LIMO_FUZZ_SANITIZERS}
                                              ${LIMO_FUZZ_COMMON_FLAGS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,${LIMO_FUZZ_SANITIZERS}
                                           -fno-sanitize-recover=all)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  limo_set_warnings(fuzz_${name})
  set(LIMO_FUZZ_TARGETS ${LIMO_FUZZ_TARGETS} fuzz_${name} PARENT_SCOPE)
endfunction()

# Foundations: limo::Error, the enum names, Extrinsic.
limo_fuzz_library(limo_fuzz_base ${LIMO_SRC}/error.cpp ${LIMO_SRC}/types.cpp)
# PCD, PLY and encoder CSV readers (io_fields.cpp's dispatcher references all of them).
limo_fuzz_library(limo_fuzz_io ${LIMO_SRC}/io_fields.cpp ${LIMO_SRC}/io_pcd.cpp
                  ${LIMO_SRC}/io_ply.cpp ${LIMO_SRC}/io_encoder.cpp)
target_link_libraries(limo_fuzz_io PUBLIC limo_fuzz_base PRIVATE liblzf::liblzf)
# Rig, config and result YAML (config.cpp: Validate; homogenize.cpp: the result's histograms).
limo_fuzz_library(limo_fuzz_yaml ${LIMO_SRC}/rig_io.cpp ${LIMO_SRC}/config.cpp
                  ${LIMO_SRC}/homogenize.cpp)
# (limo_fuzz_io: the rig and result writers write through io_fields.cpp's WriteFileAtomic.)
target_link_libraries(limo_fuzz_yaml PUBLIC limo_fuzz_io limo_fuzz_base PRIVATE yaml-cpp)
# Region YAML: evaluate.cpp also holds the region finder, which needs these stages.
limo_fuzz_library(limo_fuzz_regions ${LIMO_SRC}/evaluate.cpp ${LIMO_SRC}/assemble.cpp
                  ${LIMO_SRC}/kernels.cpp ${LIMO_SRC}/motor.cpp)
target_link_libraries(limo_fuzz_regions PUBLIC limo_fuzz_io limo_fuzz_base
                                        PRIVATE yaml-cpp TBB::tbb)
# ROS message decoders: bytes only, no ROS header and no rosbag.
limo_fuzz_library(limo_fuzz_messages ${LIMO_SRC}/bag/messages.cpp)

set(LIMO_FUZZ_TARGETS "")
limo_fuzz_target(pcd limo_fuzz_io)
limo_fuzz_target(ply limo_fuzz_io)
limo_fuzz_target(encoder limo_fuzz_io)
limo_fuzz_target(rig limo_fuzz_yaml)
limo_fuzz_target(config limo_fuzz_yaml)
limo_fuzz_target(result limo_fuzz_yaml)
limo_fuzz_target(regions limo_fuzz_regions)
limo_fuzz_target(messages limo_fuzz_messages)
add_custom_target(limo_fuzzers DEPENDS ${LIMO_FUZZ_TARGETS})
