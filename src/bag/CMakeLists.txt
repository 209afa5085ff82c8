# SPDX-License-Identifier: Apache-2.0
# The bag layer in three targets:
# - limo::bag_messages (always built): the message decoders and encoders on bytes, ROS 1
#   serialisation and CDR (messages.cpp, cdr.cpp); no ROS library, so they are fuzzed on their
#   own and shared with the ROS nodes.
# - limo::bag_storage (always built): stored messages whatever the format (storage.hpp): MCAP
#   (mcap.cpp, libzstd + liblz4), rosbag2 sqlite3 (sqlite3_storage.cpp, libsqlite3), rosbag2
#   directories and metadata.yaml (rosbag2.cpp, yaml-cpp), and ROS 1 bags through Debian's
#   rosbag_storage (ros1_storage.cpp, when found).
# - limo::bag (always built; no ROS header): reading, inspecting and writing bags of any format,
#   the assembled PointCloud2 frames, and the live logic the ROS 1 and ROS 2 nodes share
#   (live.hpp: CalibrationWindow, LiveAssembler).
limo_add_layer(bag_messages
  SOURCES messages.cpp cdr.cpp transcode.cpp
  PUBLIC limo::core)

set(limo_bag_storage_sources storage.cpp mcap.cpp sqlite3_storage.cpp rosbag2.cpp)
if(LIMO_HAVE_ROSBAG)
  list(APPEND limo_bag_storage_sources ros1_storage.cpp)
endif()
limo_add_layer(bag_storage
  SOURCES ${limo_bag_storage_sources}
  PUBLIC limo::core
  PRIVATE zstd::libzstd_shared PkgConfig::LZ4 SQLite::SQLite3 yaml-cpp ZLIB::ZLIB)
if(LIMO_HAVE_ROSBAG)
  target_link_libraries(limo_bag_storage PRIVATE RosbagStorage::RosbagStorage)
  target_compile_definitions(limo_bag_storage PRIVATE LIMO_HAVE_ROSBAG)
endif()

limo_add_layer(bag
  SOURCES bag_reader.cpp bag_inspect.cpp bag_write.cpp assemble_frame.cpp topic_transcoder.cpp
          calibration_window.cpp live_assembler.cpp
  PUBLIC limo::bag_messages limo::bag_storage limo::pipeline
  PRIVATE TBB::tbb)
