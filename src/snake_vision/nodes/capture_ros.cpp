// The ROS side of a capture: the capture node's messages and a recorded bag of them read back (capture_ros.h).
#include "snake_vision/capture_ros.h"

#include <pcl_conversions/pcl_conversions.h>
#include <rosbag/bag.h>
#include <rosbag/view.h>
#include <sensor_msgs/PointCloud2.h>
#include <tf2_eigen/tf2_eigen.h>

#include <cmath>
#include <map>
#include <stdexcept>

namespace snake_vision {

snake_msgs::CaptureView toViewMsg(const CapturedView& view, int capture, std::size_t index, std::size_t viewpoints,
                                  std::size_t frames, const ros::Time& stamp, const Eigen::Isometry3d& tool_T_camera,
                                  const std::string& world_frame, const std::string& camera_frame,
                                  const std::string& tool_frame) {
  snake_msgs::CaptureView m;
  m.header.stamp = stamp;
  m.header.frame_id = world_frame;
  m.capture = static_cast<uint32_t>(capture);
  m.index = static_cast<uint32_t>(index);
  m.viewpoints = static_cast<uint32_t>(viewpoints);
  m.id = view.id;
  m.frames = static_cast<uint32_t>(frames);
  if (view.cloud) pcl::toROSMsg(*view.cloud, m.cloud);
  m.cloud.header.stamp = stamp;
  m.cloud.header.frame_id = camera_frame;
  m.fk_pose = tf2::toMsg(view.fk_pose);
  m.hand_eye = tf2::toMsg(tool_T_camera);
  m.tool_frame = tool_frame;
  return m;
}

snake_msgs::ScanPlan toScanPlanMsg(const ScanPlanResult& plan, const std::string& frame, const ros::Time& stamp) {
  snake_msgs::ScanPlan msg;
  msg.header.frame_id = frame;
  msg.header.stamp = stamp;
  msg.roi_id = plan.roi_id;
  msg.line_spacing = plan.line_spacing;
  msg.step = plan.step;
  for (const auto& line : plan.lines)
    for (const auto& pt : line.points) {
      snake_msgs::ScanPoint sp;
      sp.pose = tf2::toMsg(pt.pose);
      sp.line = static_cast<uint32_t>(pt.line);
      sp.index = static_cast<uint32_t>(pt.index);
      sp.curvature = pt.curvature;
      msg.points.push_back(sp);
    }
  return msg;
}

visualization_msgs::Marker toMeshMarker(const SurfaceMesh& mesh, const std::string& frame, const ros::Time& stamp) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.ns = "part_surface";
  m.type = visualization_msgs::Marker::TRIANGLE_LIST;
  m.pose.orientation.w = 1.0;
  m.scale.x = m.scale.y = m.scale.z = 1.0;
  m.color.r = 0.2f;
  m.color.g = 0.8f;
  m.color.b = 0.3f;
  m.color.a = 0.7f;
  for (const auto& t : mesh.triangles)
    for (int k : t) m.points.push_back(tf2::toMsg(mesh.vertices[static_cast<std::size_t>(k)]));
  return m;
}

namespace {

Eigen::Isometry3d fromMsg(const geometry_msgs::Pose& p, const std::string& what) {
  const auto& q = p.orientation;
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (!std::isfinite(p.position.x) || !std::isfinite(p.position.y) || !std::isfinite(p.position.z) ||
      !std::isfinite(n) || std::fabs(n - 1.0) > 1e-3)
    throw std::runtime_error(what + ": not a finite pose with a unit quaternion");
  Eigen::Isometry3d t;
  tf2::fromMsg(p, t);
  return t;
}

}  // namespace

std::vector<RecordedCapture> readCaptureBag(const std::string& file, const std::string& ns) {
  const std::string views_topic = ns + "/views", merged_topic = ns + "/merged_cloud", plan_topic = ns + "/scan_plan",
                    mesh_topic = ns + "/surface_marker";
  std::vector<RecordedCapture> out;
  try {
    rosbag::Bag bag(file, rosbag::bagmode::Read);
    std::map<int, std::size_t> index;  // capture count -> place in out
    RecordedCapture* current = nullptr;
    for (const rosbag::MessageInstance& m :
         rosbag::View(bag, rosbag::TopicQuery({views_topic, merged_topic, plan_topic, mesh_topic}))) {
      const std::string where = file + ": " + m.getTopic() + " at " + std::to_string(m.getTime().toSec()) + " s";
      if (m.getTopic() == views_topic) {
        const auto v = m.instantiate<snake_msgs::CaptureView>();
        if (!v) throw std::runtime_error(where + ": not a snake_msgs/CaptureView (" + m.getDataType() + ")");
        const int number = static_cast<int>(v->capture);
        auto it = index.find(number);
        if (it == index.end()) {
          it = index.emplace(number, out.size()).first;
          out.emplace_back();
          out.back().number = number;
          out.back().capture.frame = v->header.frame_id;
          out.back().tool_frame = v->tool_frame;
          out.back().capture.hand_eye = fromMsg(v->hand_eye, where + " (" + v->id + ") hand_eye");
        }
        current = &out[it->second];
        current->viewpoints = v->viewpoints;
        CapturedView view;
        view.id = v->id;
        view.fk_pose = fromMsg(v->fk_pose, where + " (" + v->id + ") fk_pose");
        view.cloud.reset(new Cloud);
        try {
          pcl::fromROSMsg(v->cloud, *view.cloud);
        } catch (const std::exception& e) {
          throw std::runtime_error(where + " (" + v->id + ") cloud: " + e.what());
        }
        current->capture.views.push_back(view);
        current->capture.merged.reset();  // what comes after this view belongs to this capture
        current->plan.reset();
        current->mesh.reset();
      } else if (!current) {
        continue;  // latched from before the recording's first view
      } else if (m.getTopic() == merged_topic) {
        const auto c = m.instantiate<sensor_msgs::PointCloud2>();
        if (!c) throw std::runtime_error(where + ": not a sensor_msgs/PointCloud2 (" + m.getDataType() + ")");
        Cloud::Ptr merged(new Cloud);
        pcl::fromROSMsg(*c, *merged);
        current->capture.merged = merged;
      } else if (m.getTopic() == plan_topic) {
        const auto p = m.instantiate<snake_msgs::ScanPlan>();
        if (!p) throw std::runtime_error(where + ": not a snake_msgs/ScanPlan (" + m.getDataType() + ")");
        current->plan = *p;
      } else if (m.getTopic() == mesh_topic) {
        const auto k = m.instantiate<visualization_msgs::Marker>();
        if (!k) throw std::runtime_error(where + ": not a visualization_msgs/Marker (" + m.getDataType() + ")");
        current->mesh = *k;
      }
    }
  } catch (const rosbag::BagException& e) {
    throw std::runtime_error(file + ": " + e.what());
  }
  if (out.empty()) throw std::runtime_error(file + ": no snake_msgs/CaptureView on " + views_topic);
  return out;
}

}  // namespace snake_vision
