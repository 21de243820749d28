<?xml version="1.0"?>
<!-- The inspection mission (snake_inspection, issue 17): node inspection_executive serves ~inspect (snake_msgs/Inspect)
     over move_base, capture/capture_scene + capture/scan_plan, arm_motion/move_tool and ut_imaging/acquire, and writes
     one folder per inspection (MFMC run file, mission log, timing, analysis settings, defects.json, report.html,
     figures) under output_dir.  Included by snake_bringup sim.launch (arg inspection). -->
<launch>
  <arg name="config"
       doc="config/inspection_mission.yaml of the robot (sim.launch passes its own): stages, standoffs, retries, names, base goal, speeds."/>
  <arg name="analysis_config"
       doc="config/inspection_analysis.yaml of the robot (sim.launch passes its own): voxel, compounding, depth range, detection, figures."/>
  <arg name="output_dir" default="$(env HOME)/.ros/snake_inspection"
       doc="Each inspection is written to output_dir/inspection_STAMP."/>
  <arg name="ut_storage_directory" default="$(env HOME)/.ros/snake_ut"
       doc="Where ut_imaging writes its run files (its ~storage_directory): the run's MFMC file is copied from there."/>
  <node name="inspection_executive" pkg="snake_inspection" type="inspection_executive" output="log">
    <param name="config" value="$(arg config)"/>
    <param name="analysis_config" value="$(arg analysis_config)"/>
    <param name="output_dir" value="$(arg output_dir)"/>
    <param name="ut_storage_directory" value="$(arg ut_storage_directory)"/>
  </node>
</launch>
