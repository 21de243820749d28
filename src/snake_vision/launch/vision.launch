<?xml version="1.0"?>
<!-- Perception (snake_vision, issue 14): node capture serves ~capture_scene (snake_msgs/CaptureScene): moves the eye-in-hand
     camera through viewpoints with arm_motion's move_tool, averages camera/depth/points per view, registers the views
     into one model, publishes ~merged_cloud (latched), writes PCD + poses.txt under output_dir, then the part model:
     ~surface_marker, ~scan_plan, ~scan_plan_markers.  Included by snake_bringup sim.launch (arg vision). -->
<launch>
  <arg name="config"
       doc="config/vision_capture.yaml of the robot (sim.launch passes its own): capture node options: frames, topics, arm moves, settling, frame averaging, default viewpoints, part model."/>
  <arg name="vision_config"
       doc="config/vision.yaml of the robot (sim.launch passes its own): core options: registration, segmentation, B-spline surface, scan plan."/>
  <arg name="output_dir" default="$(env HOME)/.ros/snake_vision"
       doc="Each capture is written to output_dir/capture_NNN_STAMP (one PCD per view, merged.pcd, poses.txt); empty: none."/>
  <arg name="hand_eye_file" default=""
       doc="Calibrated camera mounting (snake_vision hand-eye file); empty: the nominal tool0 -> camera frame of tf."/>
  <node name="capture" pkg="snake_vision" type="capture" output="log">
    <param name="config" value="$(arg config)"/>
    <param name="vision_config" value="$(arg vision_config)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="hand_eye_file" value="$(arg hand_eye_file)"/>
  </node>
</launch>
