# SPDX-License-Identifier: Apache-2.0
# Finds what the ROS1 nodes in ros/ need from Debian 12's ROS1 packages, without catkin, and
# defines the imported target Ros1Node::Ros1Node:
#   libroscpp-dev (roscpp, rosconsole, xmlrpcpp), libtf2-ros-dev (tf2_ros broadcasters),
#   libtopic-tools-dev (topic_tools::ShapeShifter: any message type as bytes),
#   libstd-srvs-dev, libdiagnostic-msgs-dev, libgeometry-msgs-dev (with libtf2-msgs-dev),
#   libsensor-msgs-dev, libstd-msgs-dev (message headers).
# Also the programs the integration test runs: roscore, roslaunch, rosbag, rostopic (ros-core).
#
# Debian's roscppConfig.cmake works, but tf2_rosConfig.cmake pulls in actionlib and genmsg,
# whose config files need catkinConfig.cmake (not packaged without the catkin build tool and
# its Python): so, as in FindRosbagStorage.cmake, the headers and libraries are found one by one.
include(FindPackageHandleStandardArgs)

set(_limo_ros1_headers
    ros/ros.h
    xmlrpcpp/XmlRpcValue.h
    tf2_ros/static_transform_broadcaster.h
    tf2_ros/transform_broadcaster.h
    topic_tools/shape_shifter.h
    std_srvs/Trigger.h
    std_msgs/String.h
    sensor_msgs/PointCloud2.h
    geometry_msgs/TransformStamped.h
    tf2_msgs/TFMessage.h
    diagnostic_msgs/DiagnosticArray.h)
set(_limo_ros1_include_dirs)
set(_limo_ros1_missing)
foreach(_header ${_limo_ros1_headers})
  string(MAKE_C_IDENTIFIER "${_header}" _id)
  find_path(Ros1Node_${_id}_DIR ${_header})
  mark_as_advanced(Ros1Node_${_id}_DIR)
  if(Ros1Node_${_id}_DIR)
    list(APPEND _limo_ros1_include_dirs "${Ros1Node_${_id}_DIR}")
  else()
    list(APPEND _limo_ros1_missing ${_header})
  endif()
endforeach()
# roscpp's headers include <XmlRpcValue.h>-style names from inside xmlrpcpp/ as well.
if(Ros1Node_xmlrpcpp_XmlRpcValue_h_DIR)
  list(APPEND _limo_ros1_include_dirs "${Ros1Node_xmlrpcpp_XmlRpcValue_h_DIR}/xmlrpcpp")
endif()
list(REMOVE_DUPLICATES _limo_ros1_include_dirs)

# What roscppConfig.cmake lists, plus tf2_ros, tf2 and topic_tools (the linker drops what the
# nodes do not use).
set(_limo_ros1_libs)
foreach(_lib roscpp rosconsole rosconsole_log4cxx rosconsole_backend_interface roscpp_serialization
             xmlrpcpp rostime cpp_common tf2_ros tf2 topic_tools boost_system boost_thread
             boost_chrono)
  find_library(Ros1Node_${_lib}_LIBRARY NAMES ${_lib})
  mark_as_advanced(Ros1Node_${_lib}_LIBRARY)
  if(Ros1Node_${_lib}_LIBRARY)
    list(APPEND _limo_ros1_libs "${Ros1Node_${_lib}_LIBRARY}")
  else()
    list(APPEND _limo_ros1_missing lib${_lib})
  endif()
endforeach()
list(LENGTH _limo_ros1_missing _limo_ros1_missing_count)
if(_limo_ros1_missing_count EQUAL 0)
  set(Ros1Node_COMPONENTS_OK TRUE)
elseif(NOT Ros1Node_FIND_QUIETLY)
  message(STATUS "Ros1Node: missing ${_limo_ros1_missing}")
endif()

foreach(_program roscore roslaunch rosbag rostopic)
  string(TOUPPER ${_program} _up)
  find_program(Ros1Node_${_up}_EXECUTABLE ${_program})
  mark_as_advanced(Ros1Node_${_up}_EXECUTABLE)
endforeach()

find_package_handle_standard_args(Ros1Node REQUIRED_VARS Ros1Node_COMPONENTS_OK)

if(Ros1Node_FOUND AND NOT TARGET Ros1Node::Ros1Node)
  add_library(Ros1Node::Ros1Node INTERFACE IMPORTED)
  # SYSTEM: the ROS headers are not ours to keep warning-free.
  set_target_properties(Ros1Node::Ros1Node PROPERTIES
    INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${_limo_ros1_include_dirs}"
    INTERFACE_INCLUDE_DIRECTORIES "${_limo_ros1_include_dirs}"
    INTERFACE_LINK_LIBRARIES "${_limo_ros1_libs}")
endif()
