<?xml version="1.0"?>
<!-- Mapping: snake_nav's slam_mapper builds the occupancy grid of the floor from scan and the wheel odometry (tf
     odom -> base_link) by MRPT's ICP-SLAM while the base is driven; the map frame is the base's pose at the first
     scan.  Publishes map (latched OccupancyGrid) and tf map -> odom; saves map_file (map_server YAML + PGM) on
     slam_mapper/save_map and on shutdown.  sim.launch mapping:=true includes it; scripts/make_map.sh drives the
     simulated base through plant_room with it.  Do not run it together with navigation.launch (both publish
     map -> odom). -->
<launch>
  <arg name="config" default="$(dirname)/../config/mapping.yaml"
       doc="Mapper options: frames, grid resolution, insertion and ICP parameters (config/mapping.yaml)."/>
  <arg name="map_file" default="$(env HOME)/.ros/snake_map.yaml"
       doc="Where the map is saved: this YAML plus a PGM with the same stem (the folder must exist)."/>
  <arg name="save_on_shutdown" default="true" doc="Save the map to map_file when the mapper shuts down."/>

  <node pkg="snake_nav" type="slam_mapper" name="slam_mapper" output="screen">
    <param name="config" value="$(arg config)"/>
    <param name="map_file" value="$(arg map_file)"/>
    <param name="save_on_shutdown" value="$(arg save_on_shutdown)"/>
  </node>
</launch>
