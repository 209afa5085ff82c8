# SPDX-License-Identifier: Apache-2.0
# A separate project that uses the installed limo_calib package, as a user's would
# (tests/package/test_package.sh builds, installs and runs it).
cmake_minimum_required(VERSION 3.21)
project(limo_consumer LANGUAGES CXX)

find_package(limo_calib 0.1 CONFIG REQUIRED)
add_executable(limo_consumer main.cpp)
# limo::bag and limo::report too, though main.cpp calls neither: their exported link interface
# (LZ4 through pkg-config, zstd, SQLite3, ZLIB, the ROS 1 bag storage when built) must resolve.
target_link_libraries(limo_consumer PRIVATE limo::limo limo::sim limo::bag limo::report)
install(TARGETS limo_consumer RUNTIME DESTINATION bin)
