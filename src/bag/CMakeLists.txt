# SPDX-License-Identifier: Apache-2.0
# The bag layer in two targets:
# - limo::bag_messages (always built): the ROS1 message decoders and encoders on bytes
#   (messages.cpp); no ROS library, so they are fuzzed on their own and shared with the ROS nodes.
# - limo::bag (needs Debian's rosbag_storage, no ROS master): reading, inspecting and writing
#   bags, and the assembled PointCloud2 frames.
limo_add_layer(bag_messages
  SOURCES messages.cpp
  PUBLIC limo::core)
if(LIMO_HAVE_ROSBAG)
  limo_add_layer(bag
    SOURCES bag_reader.cpp bag_inspect.cpp bag_write.cpp assemble_frame.cpp
    PUBLIC limo::bag_messages limo::pipeline
    PRIVATE RosbagStorage::RosbagStorage TBB::tbb)
endif()
