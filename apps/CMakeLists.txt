# SPDX-License-Identifier: Apache-2.0
add_executable(limo_cli limo.cpp commands.cpp)
set_target_properties(limo_cli PROPERTIES OUTPUT_NAME limo RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(limo_cli PRIVATE limo::limo CLI11::CLI11)
limo_set_warnings(limo_cli)
