<?xml version="1.0"?>
<!-- Offline analysis of a recorded run (e.g. output/demo-*/sim.bag): plays the bag on the bag's clock, with the
     robot description for rviz and tools; tf, joint_states and diagnostics come from the bag itself. -->
<launch>
  <arg name="bag" doc="Bag file to play (absolute path, or relative to where roslaunch runs)."/>
  <arg name="rate" default="1.0" doc="Playback speed factor."/>
  <arg name="loop" default="false" doc="Play the bag in a loop."/>
  <arg name="rviz" default="false" doc="Open rviz with config/snake.rviz."/>

  <param name="use_sim_time" value="true"/>
  <param name="robot_description" textfile="$(dirname)/../urdf/snake.urdf"/>
  <!-- The launch ends with the bag, unless it loops. -->
  <node unless="$(arg loop)" name="player" pkg="rosbag" type="play" output="log" required="true"
        args="--clock --quiet -r $(arg rate) $(arg bag)"/>
  <node if="$(arg loop)" name="player" pkg="rosbag" type="play" output="log"
        args="--clock --quiet --loop -r $(arg rate) $(arg bag)"/>
  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(dirname)/../config/snake.rviz" output="log"/>
</launch>
