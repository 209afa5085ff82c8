# SPDX-License-Identifier: Apache-2.0
# limo::bag: ROS1 bags through Debian's rosbag_storage, no ROS master. The message decoders
# (messages.cpp) work on bytes and include no ROS header, so they are fuzzed on their own.
add_library(limo_bag
  messages.cpp
  bag_reader.cpp
  bag_inspect.cpp
  bag_write.cpp
  assemble_frame.cpp
)
add_library(limo::bag ALIAS limo_bag)
set_target_properties(limo_bag PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON)
target_include_directories(limo_bag PRIVATE ${PROJECT_SOURCE_DIR}/src)
target_link_libraries(limo_bag PUBLIC limo::limo PRIVATE RosbagStorage::RosbagStorage TBB::tbb)
limo_set_warnings(limo_bag)
