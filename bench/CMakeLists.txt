# SPDX-License-Identifier: Apache-2.0
# Accuracy (ground truth) and speed (Google Benchmark) programs; not installed.
add_executable(limo_accuracy accuracy.cpp)
target_link_libraries(limo_accuracy PRIVATE limo::limo CLI11::CLI11)
target_compile_definitions(limo_accuracy PRIVATE LIMO_DATA_DIR="${LIMO_DATA_DIR}")
set_target_properties(limo_accuracy PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
limo_set_warnings(limo_accuracy)
