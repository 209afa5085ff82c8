<?xml version="1.0"?>
<!-- SPDX-License-Identifier: Apache-2.0 -->
<!-- Both nodes: calibrate on site, and assemble with the initial rig until the result is in,
     then with the result. TF: base -> motor (dynamic) -> lidar (static).
       roslaunch limo_calib limo.launch rig:=$PWD/rig.yaml
     An argument left empty leaves the nodes' defaults. -->
<launch>
  <arg name="rig" doc="initial rig YAML"/>
  <arg name="config" default=""/>
  <arg name="output" default=""/>
  <arg name="lidar_topic" default=""/>
  <arg name="motor_topic" default=""/>
  <arg name="max_points" default=""/>
  <arg name="min_rotation_deg" default=""/>
  <arg name="topic" default=""/>
  <arg name="output_mode" default="screen"/>

  <include file="$(find limo_calib)/launch/calibrate.launch">
    <arg name="rig" value="$(arg rig)"/>
    <arg name="config" value="$(arg config)"/>
    <arg name="output" value="$(arg output)"/>
    <arg name="lidar_topic" value="$(arg lidar_topic)"/>
    <arg name="motor_topic" value="$(arg motor_topic)"/>
    <arg name="max_points" value="$(arg max_points)"/>
    <arg name="min_rotation_deg" value="$(arg min_rotation_deg)"/>
    <arg name="output_mode" value="$(arg output_mode)"/>
  </include>
  <include file="$(find limo_calib)/launch/assemble.launch">
    <arg name="rig" value="$(arg rig)"/>
    <arg name="lidar_topic" value="$(arg lidar_topic)"/>
    <arg name="motor_topic" value="$(arg motor_topic)"/>
    <arg name="topic" value="$(arg topic)"/>
    <arg name="output_mode" value="$(arg output_mode)"/>
  </include>
</launch>
