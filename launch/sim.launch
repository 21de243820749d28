<?xml version="1.0"?>
<!-- The embedded default: the whole robot simulated behind the interfaces the hardware uses.
     Today it brings up the robot description and a nominal joint state source; the simulated CAN bus, motor
     emulators, plants, camera and instrument join it as they land (see README, "What runs"). -->
<launch>
  <arg name="headless" default="true" doc="No windows at all (CI, the industrial PC over ssh). Overrides rviz."/>
  <arg name="rviz" default="false" doc="Open rviz with config/snake.rviz (ignored when headless is true)."/>
  <arg name="output_dir" default="$(env HOME)/.ros/snake_sim" doc="Directory for recorded data of this run."/>

  <param name="/sim/output_dir" value="$(arg output_dir)"/>

  <include file="$(dirname)/description.launch">
    <arg name="joint_states" value="true"/>
    <arg name="rviz" value="$(eval arg('rviz') and not arg('headless'))"/>
  </include>
</launch>
