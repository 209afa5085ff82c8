# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets for the parsers (LIMO_BUILD_FUZZERS=ON; see fuzz/README.md and
# scripts/fuzz.sh). Each links the layer that owns its parser -- the same targets the tests
# link, with the sanitizers of LIMO_SANITIZE (scripts/build_sanitize.sh: address,undefined).

# libFuzzer's coverage instrumentation (-fsanitize=fuzzer-no-link: edge counters and comparison
# tracing) on the layers whose code the parsers are, and on no other: the tests share this build,
# and on the pipeline and the simulator it made a whole calibration 4x slower (Clang 14, ASan +
# UBSan) while telling the fuzzers nothing, as no parser reaches that code.
foreach(layer limo_core limo_io limo_eval limo_bag_messages limo_bag_storage)
  target_compile_options(${layer} PRIVATE -fsanitize=fuzzer-no-link)
endforeach()

# limo_fuzz_target(<name> <libraries...>): fuzz_<name> from fuzz_<name>.cpp.
function(limo_fuzz_target name)
  add_executable(fuzz_${name} fuzz_${name}.cpp)
  set_target_properties(fuzz_${name} PROPERTIES CXX_EXTENSIONS OFF)
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  target_include_directories(fuzz_${name} PRIVATE ${PROJECT_SOURCE_DIR}/src)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  limo_set_warnings(fuzz_${name})
  set(LIMO_FUZZ_TARGETS ${LIMO_FUZZ_TARGETS} fuzz_${name} PARENT_SCOPE)
endfunction()

set(LIMO_FUZZ_TARGETS "")
limo_fuzz_target(pcd limo::io)          # PCD, through the io layer's private ReadPcd
limo_fuzz_target(ply limo::io)          # PLY
limo_fuzz_target(encoder limo::io)      # encoder CSV
limo_fuzz_target(rig limo::io)          # rig YAML
limo_fuzz_target(config limo::io)       # config YAML
limo_fuzz_target(result limo::io)       # result YAML
limo_fuzz_target(regions limo::eval)    # region YAML of the evaluation
limo_fuzz_target(messages limo::bag_messages)  # ROS1 message decoders, on bytes
limo_fuzz_target(transcode limo::bag_messages)  # ROS 1 <-> CDR by definition, and definitions
limo_fuzz_target(mcap limo::bag_storage)       # MCAP reader, on bytes in memory (OpenMcapBytes)
limo_fuzz_target(rosbag2_metadata limo::bag_storage)  # rosbag2 metadata.yaml
add_custom_target(limo_fuzzers DEPENDS ${LIMO_FUZZ_TARGETS})
