<?xml version="1.0"?>
<!-- Robot description: loads urdf/snake.urdf (generated from config/arm.yaml + config/base.yaml), publishes tf
     with robot_state_publisher, optionally a joint state source and rviz. -->
<launch>
  <arg name="joint_states" default="true"
       doc="Publish joint states with joint_state_publisher (zero pose, or sliders with gui:=true). Turn off when a driver or the simulator publishes joint_states."/>
  <arg name="gui" default="false" doc="Use joint_state_publisher's slider GUI (needs a display; Debian's joint-state-publisher-gui)."/>
  <arg name="rviz" default="false" doc="Start rviz with config/snake.rviz."/>
  <arg name="rviz_config" default="$(dirname)/../config/snake.rviz" doc="rviz configuration file."/>
  <arg name="publish_frequency" default="50.0" doc="robot_state_publisher tf rate for fixed and moving joints, Hz."/>

  <param name="robot_description" textfile="$(dirname)/../urdf/snake.urdf"/>

  <node name="robot_state_publisher" pkg="robot_state_publisher" type="robot_state_publisher" output="log">
    <param name="publish_frequency" value="$(arg publish_frequency)"/>
  </node>

  <group if="$(arg joint_states)">
    <node unless="$(arg gui)" name="joint_state_publisher" pkg="joint_state_publisher" type="joint_state_publisher"
          output="log">
      <param name="rate" value="50"/>
    </node>
    <node if="$(arg gui)" name="joint_state_publisher_gui" pkg="joint_state_publisher_gui"
          type="joint_state_publisher_gui" output="log"/>
  </group>

  <node if="$(arg rviz)" name="rviz" pkg="rviz" type="rviz" args="-d $(arg rviz_config)" output="log"/>
</launch>
