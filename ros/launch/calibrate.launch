<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- limo_calibrate_node: calibrates T_motor_lidar from the live topics once at start-up (and on
     `rosservice call /limo/calibrate`), writes the result YAML, publishes motor -> lidar on
     /tf_static, the result YAML on /limo/calibration (latched) and a status on /limo/status.
       roslaunch limo_calib calibrate.launch rig:=$PWD/rig.yaml
     An argument left empty leaves the node's default (README, "Running on the robot"). -->
<launch>
  <arg name="rig" doc="initial rig YAML (extrinsic guess, motor model, stream settings)"/>
  <arg name="config" default="" doc="parameter YAML, as limo calibrate --config"/>
  <arg name="method" default="" doc="limo (default) | vanilla"/>
  <arg name="output" default="" doc="result YAML (default limo_result.yaml in ROS_HOME)"/>
  <arg name="lidar_topic" default="" doc="default: the rig's lidar.topic, else /livox/lidar"/>
  <arg name="motor_topic" default="" doc="default: the rig's motor.topic, else /rotorpos"/>
  <arg name="max_points" default="" doc="points to gather (default: the config's input.max_points)"/>
  <arg name="min_rotation_deg" default="" doc="motor rotation under the points [deg] (default 360)"/>
  <arg name="threads" default="" doc="calibration threads (default: the config's, 0 = all cores)"/>
  <arg name="auto_start" default="" doc="calibrate at start-up (default true; else on the service)"/>
  <arg name="motor_frame" default="" doc="default motor"/>
  <arg name="lidar_frame" default="" doc="default lidar"/>
  <arg name="output_mode" default="screen" doc="screen | log"/>

  <node pkg="limo_calib" type="limo_calibrate_node" name="limo_calibrate" output="$(arg output_mode)">
    <param name="rig" value="$(arg rig)"/>
    <param name="config" value="$(arg config)" unless="$(eval arg('config') == '')"/>
    <param name="method" value="$(arg method)" unless="$(eval arg('method') == '')"/>
    <param name="output" value="$(arg output)" unless="$(eval arg('output') == '')"/>
    <param name="lidar_topic" value="$(arg lidar_topic)" unless="$(eval arg('lidar_topic') == '')"/>
    <param name="motor_topic" value="$(arg motor_topic)" unless="$(eval arg('motor_topic') == '')"/>
    <param name="max_points" value="$(arg max_points)" unless="$(eval arg('max_points') == '')"/>
    <param name="min_rotation_deg" value="$(arg min_rotation_deg)"
           unless="$(eval arg('min_rotation_deg') == '')"/>
    <param name="threads" value="$(arg threads)" unless="$(eval arg('threads') == '')"/>
    <param name="auto_start" value="$(arg auto_start)" unless="$(eval arg('auto_start') == '')"/>
    <param name="motor_frame" value="$(arg motor_frame)" unless="$(eval arg('motor_frame') == '')"/>
    <param name="lidar_frame" value="$(arg lidar_frame)" unless="$(eval arg('lidar_frame') == '')"/>
  </node>
</launch>
