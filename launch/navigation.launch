<?xml version="1.0"?>
<!-- Base navigation: snake_nav's localization loads the map (map_server YAML + PGM), serves it latched on map and
     localises the base on it by MRPT's Monte-Carlo localisation from scan and the wheel odometry (tf odom ->
     base_link): tf map -> odom (REP-105), localization/pose (PoseWithCovarianceStamped), initialpose (rviz's 2D Pose
     Estimate) restarts it, quality on /diagnostics.  snake_nav's navigator serves the move_base action (rviz's 2D Nav
     Goal: move_base_simple/goal): plan on the map, cmd_vel to the base, re-planning around what the scan shows,
     docking at the work pose.  sim.launch navigation:=true includes it. -->
<launch>
  <arg name="map" default="$(dirname)/../config/maps/plant_room.yaml"
       doc="Map YAML (map_server format) the base localises on, e.g. config/maps/plant_room.yaml."/>
  <arg name="localization_config" default="$(dirname)/../config/localization.yaml"
       doc="Localisation options: particles, initial pose, motion and observation models, quality limits."/>
  <arg name="use_initial_pose" default="true"
       doc="Start the filter at localization_config's initial_pose (false: wait for initialpose)."/>
  <arg name="navigator" default="true"
       doc="Run the navigator (move_base action server, cmd_vel); false: localisation only."/>
  <arg name="navigator_config" default="$(dirname)/../config/navigator.yaml"
       doc="Navigator options: planner inflation, controller limits and tolerances, docking geometry at the work pose."/>

  <node pkg="snake_nav" type="localization" name="localization" output="screen">
    <param name="config" value="$(arg localization_config)"/>
    <param name="map" value="$(arg map)"/>
    <param name="use_initial_pose" value="$(arg use_initial_pose)"/>
  </node>
  <node if="$(arg navigator)" pkg="snake_nav" type="navigator" name="navigator" output="screen">
    <param name="config" value="$(arg navigator_config)"/>
  </node>
</launch>
