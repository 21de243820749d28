<?xml version="1.0"?>
<!-- Visual servo (snake_vision, issue 15): node visual_servo tracks camera/depth/points against the capture node's part
     model (capture/merged_cloud), publishes visual_servo/{camera,tool,probe}_pose (PoseWithCovarianceStamped, model
     frame) and serves visual_servo/servo_to (snake_msgs/ServoTo: measure at a standoff, correct the target through
     arm_motion's move_tool, re-measure, then contact).  Included by snake_bringup sim.launch (arg servo). -->
<launch>
  <arg name="config"
       doc="config/visual_servo.yaml of the robot (sim.launch passes its own): frames, topics, arm moves, settling, measurement, tracker gates, servo loop."/>
  <node name="visual_servo" pkg="snake_vision" type="visual_servo" output="log">
    <param name="config" value="$(arg config)"/>
  </node>
</launch>
