// arm_motion: the arm motion server (snake_ik/arm_motion_server.h).  Parameters: ~config (config/arm_motion.yaml),
// ~arm_config (config/arm.yaml), ~motion_planning_config (snake_motion_planning/config/motion_planning.yaml); the
// IK plugins' own parameters under ~ik/<solver>.
#include <ros/ros.h>

#include "snake_ik/arm_motion_server.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "arm_motion");
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  snake_ik::ArmMotionServer server(nh, pnh);
  std::string error;
  if (!server.start(&error)) {
    ROS_FATAL("arm_motion: %s", error.c_str());
    return 1;
  }
  ros::AsyncSpinner spinner(4);
  spinner.start();
  ros::waitForShutdown();
  return 0;
}
