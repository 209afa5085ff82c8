<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- The ROS1 package roslaunch finds the nodes and launch files in. The build lays it out in
     <build>/ros/package/limo_calib (this file, launch/, bin/ with the node executables): put
     <build>/ros/package on ROS_PACKAGE_PATH. No catkin: the project's CMake builds the nodes. -->
<package format="2">
  <name>limo_calib</name>
  <version>0.1.0</version>
  <description>
    Targetless calibration of a LiDAR on a spinning motor (LiMo-Calib) on the robot:
    limo_calibrate_node calibrates T_motor_lidar from the live LiDAR and motor topics and
    publishes it on /tf_static; limo_assemble_node publishes each LiDAR frame as a
    motor-compensated PointCloud2 in the base frame and base -> motor on /tf.
  </description>
  <maintainer email="limo-calib@example.org">the limo-calib authors</maintainer>
  <license>Apache-2.0</license>

  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>topic_tools</depend>
  <depend>tf2_ros</depend>
  <depend>std_msgs</depend>
  <depend>std_srvs</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>diagnostic_msgs</depend>
  <depend>rosbag_storage</depend>
  <exec_depend>roslaunch</exec_depend>

  <export>
    <build_type>cmake</build_type>
  </export>
</package>
