<?xml version="1.0"?>
<!-- The arm motion server (snake_ik arm_motion, issue 13): ~solve_ik, spines and markers, the world model from
     camera/depth/points, ~move_tool and ~follow_tool_path through the arm driver's FollowJointTrajectory.
     Included by snake_bringup sim.launch (arg motion). -->
<launch>
  <arg name="config" default="$(dirname)/../config/arm_motion.yaml"
       doc="arm_motion options (solver, frames, world input, driver interfaces, tool path)."/>
  <arg name="arm_config" doc="Arm geometry (config/arm.yaml of the robot; sim.launch passes its own)."/>
  <arg name="motion_planning_config"
       default="$(find snake_motion_planning)/config/motion_planning.yaml"
       doc="Planning core options: world model, collision body, insertion planner, time parameterisation."/>
  <node name="arm_motion" pkg="snake_ik" type="arm_motion" output="log">
    <param name="config" value="$(arg config)"/>
    <param name="arm_config" value="$(arg arm_config)"/>
    <param name="motion_planning_config" value="$(arg motion_planning_config)"/>
  </node>
</launch>
