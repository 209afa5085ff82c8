# SPDX-License-Identifier: Apache-2.0
# `limo`, the command-line tool: every layer below it.
add_executable(limo_cli limo.cpp commands.cpp input.cpp bag_commands.cpp eval_commands.cpp)
set_target_properties(limo_cli PROPERTIES OUTPUT_NAME limo RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
target_link_libraries(limo_cli PRIVATE limo::limo limo::sim limo::eval limo::report limo::bag
                                       CLI11::CLI11)
limo_set_warnings(limo_cli)
install(TARGETS limo_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT runtime)
