// sim_camera: renders the scene from the TRUE camera pose (tf nominal pose * hand-eye error) and publishes what a
// RealSense driver would: camera/depth/points (organised PointCloud2), camera/depth/image_rect_raw (16UC1, mm) and
// camera/depth/camera_info in the nominal optical frame (rendering only while points or image have a subscriber).
// Ground truth goes only to sim/: sim/camera_true_pose and the latched sim/scene_markers.
#include <memory>

#include <diagnostic_updater/diagnostic_updater.h>
#include <diagnostic_updater/update_functions.h>
#include <geometry_msgs/PoseStamped.h>
#include <ros/ros.h>
#include <tf2_ros/buffer.h>
#include <tf2_ros/transform_listener.h>

#include "snake_world/conversions.h"
#include "snake_world/depth_camera.h"
#include "snake_world/scene.h"

namespace {

int run() {
  ros::NodeHandle nh;
  ros::NodeHandle pnh("~");
  std::string scene_path;
  if (!pnh.getParam("scene", scene_path)) throw snake_world::ConfigError("~scene", "missing (path of a scene YAML)");
  const snake_world::Scene scene = snake_world::loadScene(scene_path);
  const snake_world::CameraOptions options = snake_world::readCameraOptions(pnh);
  const std::string fixed_frame = pnh.param<std::string>("fixed_frame", scene.frame);
  const std::string camera_frame = pnh.param<std::string>("camera_frame", "camera_depth_optical_frame");
  // The frame the clouds, images and camera_info are stamped in: the product's nominal optical frame. A real camera
  // does not know its true pose, so where camera_frame is the plant's true frame (sim.launch:
  // sim/camera_depth_optical_frame) the output must still name the nominal one, or tf would hand every consumer
  // the ground truth.
  const std::string output_frame = pnh.param<std::string>("output_frame", camera_frame);
  const double rate = pnh.param("rate", 10.0);
  if (!(rate > 0.0 && rate <= 100.0)) throw snake_world::ConfigError("~rate", "must be in (0, 100] Hz");
  const bool lazy = pnh.param("lazy", true);
  if (fixed_frame != scene.frame) {
    throw snake_world::ConfigError("~fixed_frame", "must equal the scene's frame '" + scene.frame + "'");
  }
  // True optical frame = nominal optical frame * error (about 2 mm / 0.3 deg by default), in the optical frame.
  const snake_world::Pose hand_eye_error = snake_world::readPoseOffset(
      pnh, "hand_eye_error", Eigen::Vector3d(0.0012, -0.0012, 0.0012), Eigen::Vector3d(0.17, -0.17, 0.17));

  snake_world::RayCastCamera camera(scene, options);
  ROS_INFO("sim_camera: scene '%s' (%zu triangles), %dx%d at %.1f Hz, hand-eye error %.2f mm / %.3f deg",
           scene.name.c_str(), camera.triangleCount(), camera.intrinsics().width, camera.intrinsics().height, rate,
           1e3 * hand_eye_error.translation().norm(),
           Eigen::AngleAxisd(hand_eye_error.linear()).angle() * 180.0 / M_PI);

  ros::Publisher points_pub = nh.advertise<sensor_msgs::PointCloud2>("camera/depth/points", 2);
  ros::Publisher image_pub = nh.advertise<sensor_msgs::Image>("camera/depth/image_rect_raw", 2);
  ros::Publisher info_pub = nh.advertise<sensor_msgs::CameraInfo>("camera/depth/camera_info", 2);
  ros::Publisher true_pose_pub = nh.advertise<geometry_msgs::PoseStamped>("sim/camera_true_pose", 2);
  ros::Publisher markers_pub = nh.advertise<visualization_msgs::MarkerArray>("sim/scene_markers", 1, true);
  // Stamp 0 ("the latest transform"): the markers are latched, and a display that starts later would otherwise
  // wait for a transform at the start-up time that its tf buffer never held, and drop them.
  markers_pub.publish(snake_world::toMarkers(scene, 1e-3, ros::Time(0)));

  // Health on /diagnostics: frame rate against the configured one, and the cost of the last render.
  diagnostic_updater::Updater updater;
  updater.setHardwareID("sim_camera/" + scene.name);
  double min_rate = 0.5 * rate, max_rate = 1.5 * rate;
  diagnostic_updater::FrequencyStatus frequency(diagnostic_updater::FrequencyStatusParam(&min_rate, &max_rate, 0.1, 10),
                                                "depth frames");
  updater.add(frequency);
  bool rendering = false;
  updater.add("render", [&](diagnostic_updater::DiagnosticStatusWrapper& status) {
    const snake_world::RenderStats& st = camera.lastStats();
    status.summary(diagnostic_msgs::DiagnosticStatus::OK, rendering ? "rendering" : "idle (no subscriber)");
    status.add("ms_per_frame", 1e3 * st.seconds);
    status.add("rays", st.rays);
    status.add("hits", st.hits);
    status.add("threads", options.threads);
  });

  tf2_ros::Buffer buffer;
  tf2_ros::TransformListener listener(buffer);
  snake_world::OrganizedCloud cloud;
  ros::Rate loop(rate);
  while (ros::ok()) {
    ros::spinOnce();
    updater.update();
    geometry_msgs::TransformStamped nominal;
    try {
      nominal = buffer.lookupTransform(fixed_frame, camera_frame, ros::Time(0), ros::Duration(0.1));
    } catch (const tf2::TransformException& e) {
      ROS_WARN_THROTTLE(5.0, "sim_camera: no pose %s -> %s yet: %s", fixed_frame.c_str(), camera_frame.c_str(),
                        e.what());
      loop.sleep();
      continue;
    }
    const ros::Time stamp = ros::Time::now();
    const snake_world::Pose true_pose = snake_world::fromMsg(nominal.transform) * hand_eye_error;
    info_pub.publish(snake_world::toCameraInfo(camera.intrinsics(), output_frame, stamp));
    geometry_msgs::PoseStamped truth;
    truth.header.frame_id = fixed_frame;
    truth.header.stamp = stamp;
    truth.pose = snake_world::toPoseMsg(true_pose);
    true_pose_pub.publish(truth);
    const bool want_points = !lazy || points_pub.getNumSubscribers() > 0;
    const bool want_image = !lazy || image_pub.getNumSubscribers() > 0;
    rendering = want_points || want_image;
    if (rendering) {
      camera.render(true_pose, &cloud);
      if (want_points) {
        auto msg = boost::make_shared<sensor_msgs::PointCloud2>();
        snake_world::toMsg(cloud, output_frame, stamp, msg.get());
        points_pub.publish(msg);
      }
      if (want_image) {
        auto msg = boost::make_shared<sensor_msgs::Image>();
        snake_world::toDepthImage(cloud, output_frame, stamp, msg.get());
        image_pub.publish(msg);
      }
      ROS_DEBUG_THROTTLE(5.0, "sim_camera: %.1f ms per frame, %zu of %zu rays hit", 1e3 * camera.lastStats().seconds,
                         camera.lastStats().hits, camera.lastStats().rays);
    }
    frequency.tick();
    if (!loop.sleep()) {
      ROS_WARN_THROTTLE(10.0, "sim_camera: below %.1f Hz (last render %.0f ms)", rate,
                        1e3 * camera.lastStats().seconds);
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  ros::init(argc, argv, "sim_camera");
  try {
    return run();
  } catch (const std::exception& e) {
    ROS_FATAL("sim_camera: %s", e.what());
    return 1;
  }
}
