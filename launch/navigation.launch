<?xml version="1.0"?>
<!-- Base navigation: snake_nav's localization loads the map (map_server YAML + PGM), serves it latched on map and
     localises the base on it by MRPT's Monte-Carlo localisation from scan and the wheel odometry (tf odom ->
     base_link): tf map -> odom (REP-105), localization/pose (PoseWithCovarianceStamped), initialpose (rviz's 2D Pose
     Estimate) restarts it, quality on /diagnostics.  sim.launch navigation:=true includes it. -->
<launch>
  <arg name="map" default="$(dirname)/../config/maps/plant_room.yaml"
       doc="Map YAML (map_server format) the base localises on, e.g. config/maps/plant_room.yaml."/>
  <arg name="localization_config" default="$(dirname)/../config/localization.yaml"
       doc="Localisation options: particles, initial pose, motion and observation models, quality limits."/>
  <arg name="use_initial_pose" default="true"
       doc="Start the filter at localization_config's initial_pose (false: wait for initialpose)."/>

  <node pkg="snake_nav" type="localization" name="localization" output="screen">
    <param name="config" value="$(arg localization_config)"/>
    <param name="map" value="$(arg map)"/>
    <param name="use_initial_pose" value="$(arg use_initial_pose)"/>
  </node>
</launch>
