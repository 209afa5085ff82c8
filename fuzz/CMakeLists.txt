# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets for the parsers (LIMO_BUILD_FUZZERS=ON; see fuzz/README.md and
# scripts/fuzz.sh). Each links the layer that owns its parser -- the same targets the tests
# link -- which the top-level CMakeLists.txt builds with -fsanitize=fuzzer-no-link and the
# sanitizers of LIMO_SANITIZE (scripts/fuzz.sh: address,undefined).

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
add_custom_target(limo_fuzzers DEPENDS ${LIMO_FUZZ_TARGETS})
