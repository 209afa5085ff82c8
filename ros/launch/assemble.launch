<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- limo_assemble_node: each LiDAR frame as a motor-compensated sensor_msgs/PointCloud2 in the
     base frame on /limo/points (x y z intensity time ring, as `limo assemble` writes to a bag), with
     the rig's calibration and then each result on /limo/calibration; base -> motor on /tf and
     motor -> lidar of the calibration in use on /tf_static.
       roslaunch limo_calib assemble.launch rig:=$PWD/result.yaml
     An argument left empty leaves the node's default (README, "Running on the robot"). -->
<launch>
  <arg name="rig" doc="rig YAML (a calibration result, or the initial guess)"/>
  <arg name="lidar_topic" default="" doc="default: the rig's lidar.topic, else /livox/lidar"/>
  <arg name="motor_topic" default="" doc="default: the rig's motor.topic, else /rotorpos"/>
  <arg name="topic" default="" doc="the assembled clouds (default /limo/points)"/>
  <arg name="base_frame" default="" doc="default base"/>
  <arg name="motor_frame" default="" doc="default motor"/>
  <arg name="lidar_frame" default="" doc="default lidar"/>
  <arg name="max_wait_s" default="" doc="[s] a frame waits this long for the encoder (default 1)"/>
  <arg name="tf_rate_hz" default="" doc="[Hz] base -> motor at most this often (default 100)"/>
  <arg name="follow_calibration" default="" doc="take up results on /limo/calibration (default true)"/>
  <arg name="publish_lidar_tf" default="" doc="motor -> lidar of the rig in use (default true)"/>
  <arg name="output_mode" default="screen" doc="screen | log"/>

  <node pkg="limo_calib" type="limo_assemble_node" name="limo_assemble" output="$(arg output_mode)">
    <param name="rig" value="$(arg rig)"/>
    <param name="lidar_topic" value="$(arg lidar_topic)" unless="$(eval arg('lidar_topic') == '')"/>
    <param name="motor_topic" value="$(arg motor_topic)" unless="$(eval arg('motor_topic') == '')"/>
    <param name="topic" value="$(arg topic)" unless="$(eval arg('topic') == '')"/>
    <param name="base_frame" value="$(arg base_frame)" unless="$(eval arg('base_frame') == '')"/>
    <param name="motor_frame" value="$(arg motor_frame)" unless="$(eval arg('motor_frame') == '')"/>
    <param name="lidar_frame" value="$(arg lidar_frame)" unless="$(eval arg('lidar_frame') == '')"/>
    <param name="max_wait_s" value="$(arg max_wait_s)" unless="$(eval arg('max_wait_s') == '')"/>
    <param name="tf_rate_hz" value="$(arg tf_rate_hz)" unless="$(eval arg('tf_rate_hz') == '')"/>
    <param name="follow_calibration" value="$(arg follow_calibration)"
           unless="$(eval arg('follow_calibration') == '')"/>
    <param name="publish_lidar_tf" value="$(arg publish_lidar_tf)"
           unless="$(eval arg('publish_lidar_tf') == '')"/>
  </node>
</launch>
