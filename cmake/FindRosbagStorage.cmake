# SPDX-License-Identifier: Apache-2.0
# Finds Debian 12's ROS1 bag library (librosbag-storage-dev) and the ROS1 message headers
# (libsensor-msgs-dev, libstd-msgs-dev) without catkin, and defines the imported target
# RosbagStorage::RosbagStorage.
#
# Debian's own rosbag_storageConfig.cmake works only when CMake runs Debian's Python and its
# library list omits roscpp_serialization, rostime and cpp_common; its pkg-config file needs a
# pluginlib.pc that does not exist. So the pieces are found one by one here: the headers of
# rosbag and of the ROS 2 flavoured pluginlib / class_loader / rcutils / rcpputils /
# ament_index_cpp that bag.h includes, and every library the linker needs.
include(FindPackageHandleStandardArgs)

find_path(RosbagStorage_INCLUDE_DIR rosbag/bag.h)
find_path(RosbagStorage_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/PointCloud2.h)
find_path(RosbagStorage_STD_MSGS_INCLUDE_DIR std_msgs/String.h)
set(_limo_rosbag_extra_dirs)
foreach(_dir pluginlib class_loader rcutils rcpputils ament_index_cpp)
  find_path(RosbagStorage_${_dir}_DIR NAMES ${_dir} PATH_SUFFIXES include)
  if(RosbagStorage_${_dir}_DIR AND EXISTS "${RosbagStorage_${_dir}_DIR}/${_dir}")
    list(APPEND _limo_rosbag_extra_dirs "${RosbagStorage_${_dir}_DIR}/${_dir}")
  endif()
endforeach()

set(_limo_rosbag_libs)
set(_limo_rosbag_missing)
foreach(_lib rosbag_storage roscpp_serialization rostime cpp_common console_bridge roslz4
             boost_filesystem)
  find_library(RosbagStorage_${_lib}_LIBRARY NAMES ${_lib})
  if(RosbagStorage_${_lib}_LIBRARY)
    list(APPEND _limo_rosbag_libs "${RosbagStorage_${_lib}_LIBRARY}")
  else()
    list(APPEND _limo_rosbag_missing ${_lib})
  endif()
endforeach()
list(LENGTH _limo_rosbag_missing _limo_rosbag_missing_count)
if(_limo_rosbag_missing_count EQUAL 0)
  set(RosbagStorage_LIBRARIES_OK TRUE)
endif()

find_package_handle_standard_args(RosbagStorage
  REQUIRED_VARS RosbagStorage_INCLUDE_DIR RosbagStorage_SENSOR_MSGS_INCLUDE_DIR
                RosbagStorage_STD_MSGS_INCLUDE_DIR RosbagStorage_LIBRARIES_OK)

if(RosbagStorage_FOUND AND NOT TARGET RosbagStorage::RosbagStorage)
  add_library(RosbagStorage::RosbagStorage INTERFACE IMPORTED)
  # SYSTEM: the ROS headers are not ours to keep warning-free.
  set_target_properties(RosbagStorage::RosbagStorage PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES
      "${RosbagStorage_INCLUDE_DIR};${RosbagStorage_SENSOR_MSGS_INCLUDE_DIR};${RosbagStorage_STD_MSGS_INCLUDE_DIR};${_limo_rosbag_extra_dirs}"
    INTERFACE_INCLUDE_DIRECTORIES
      "${RosbagStorage_INCLUDE_DIR};${RosbagStorage_SENSOR_MSGS_INCLUDE_DIR};${RosbagStorage_STD_MSGS_INCLUDE_DIR};${_limo_rosbag_extra_dirs}"
    INTERFACE_LINK_LIBRARIES "${_limo_rosbag_libs}")
endif()
mark_as_advanced(RosbagStorage_INCLUDE_DIR RosbagStorage_SENSOR_MSGS_INCLUDE_DIR
                 RosbagStorage_STD_MSGS_INCLUDE_DIR)
