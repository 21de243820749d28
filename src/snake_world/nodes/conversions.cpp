#include "snake_world/conversions.h"

#include <algorithm>
#include <cmath>
#include <cstring>

#include <sensor_msgs/point_cloud2_iterator.h>
#include <tf2_eigen/tf2_eigen.h>

namespace snake_world {

Pose fromMsg(const geometry_msgs::Transform& msg) { return tf2::transformToEigen(msg); }

Pose fromMsg(const geometry_msgs::Pose& msg) {
  Pose pose;
  tf2::fromMsg(msg, pose);
  return pose;
}

geometry_msgs::Pose toPoseMsg(const Pose& pose) { return tf2::toMsg(pose); }

void toMsg(const OrganizedCloud& cloud, const std::string& frame, const ros::Time& stamp,
           sensor_msgs::PointCloud2* msg) {
  msg->header.frame_id = frame;
  msg->header.stamp = stamp;
  sensor_msgs::PointCloud2Modifier modifier(*msg);
  modifier.setPointCloud2Fields(3, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32,
                                "z", 1, sensor_msgs::PointField::FLOAT32);
  msg->height = cloud.height;
  msg->width = cloud.width;
  msg->point_step = 12;
  msg->row_step = 12 * cloud.width;
  msg->is_bigendian = false;
  msg->is_dense = false;
  msg->data.resize(cloud.xyz.size() * sizeof(float));
  std::memcpy(msg->data.data(), cloud.xyz.data(), msg->data.size());
}

void toDepthImage(const OrganizedCloud& cloud, const std::string& frame, const ros::Time& stamp,
                  sensor_msgs::Image* msg) {
  msg->header.frame_id = frame;
  msg->header.stamp = stamp;
  msg->height = cloud.height;
  msg->width = cloud.width;
  msg->encoding = "16UC1";
  msg->is_bigendian = false;
  msg->step = 2 * cloud.width;
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  msg->data.resize(2 * n);
  auto* out = reinterpret_cast<std::uint16_t*>(msg->data.data());
  for (std::size_t i = 0; i < n; ++i) {
    const float z = cloud.xyz[3 * i + 2];
    const float mm = std::round(1000.0f * z);
    out[i] = std::isfinite(z) && mm >= 0.0f && mm <= 65535.0f ? static_cast<std::uint16_t>(mm) : 0;
  }
}

void toMsg(const LidarScan& scan, const LidarOptions& options, const std::string& frame, const ros::Time& stamp,
           sensor_msgs::LaserScan* msg) {
  msg->header.frame_id = frame;
  msg->header.stamp = stamp;
  msg->angle_min = static_cast<float>(options.angle_min);
  msg->angle_max = static_cast<float>(options.angle_max);
  msg->angle_increment = static_cast<float>(options.angle_increment);
  msg->time_increment = 0.0f;
  msg->scan_time = static_cast<float>(1.0 / options.rate);
  msg->range_min = static_cast<float>(options.range_min);
  msg->range_max = static_cast<float>(options.range_max);
  msg->ranges = scan.ranges;
  msg->intensities.clear();
}

sensor_msgs::CameraInfo toCameraInfo(const Intrinsics& k, const std::string& frame, const ros::Time& stamp) {
  sensor_msgs::CameraInfo info;
  info.header.frame_id = frame;
  info.header.stamp = stamp;
  info.width = k.width;
  info.height = k.height;
  info.distortion_model = "plumb_bob";
  info.D.assign(5, 0.0);
  info.K = {k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0};
  info.R = {1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0};
  info.P = {k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0};
  return info;
}

namespace {

std_msgs::ColorRGBA color(const Eigen::Vector4d& c) {
  std_msgs::ColorRGBA out;
  out.r = static_cast<float>(c[0]);
  out.g = static_cast<float>(c[1]);
  out.b = static_cast<float>(c[2]);
  out.a = static_cast<float>(c[3]);
  return out;
}

geometry_msgs::Point point(const Eigen::Vector3d& p) {
  geometry_msgs::Point out;
  out.x = p.x();
  out.y = p.y();
  out.z = p.z();
  return out;
}

visualization_msgs::Marker newMarker(const std::string& frame, const ros::Time& stamp, const std::string& ns, int id) {
  visualization_msgs::Marker m;
  m.header.frame_id = frame;
  m.header.stamp = stamp;
  m.ns = ns;
  m.id = id;
  m.action = visualization_msgs::Marker::ADD;
  return m;
}

}  // namespace

visualization_msgs::MarkerArray toMarkers(const Scene& scene, double chord_tolerance, const ros::Time& stamp) {
  visualization_msgs::MarkerArray out;
  int id = 0;
  for (const SceneObject& object : scene.objects()) {
    visualization_msgs::Marker m = newMarker(scene.frame, stamp, "scene", id++);
    m.type = visualization_msgs::Marker::TRIANGLE_LIST;
    m.pose = toPoseMsg(object.pose);
    m.scale.x = m.scale.y = m.scale.z = 1.0;
    m.color = color(object.color);
    const TriangleMesh mesh = tessellate(object.shape, chord_tolerance);
    m.points.reserve(3 * mesh.triangles.size());
    for (const Eigen::Vector3i& t : mesh.triangles) {
      for (int k = 0; k < 3; ++k) m.points.push_back(point(mesh.vertices[t[k]]));
    }
    out.markers.push_back(m);
  }
  const Pose& specimen = scene.specimen.pose;
  for (const Defect& d : scene.specimen.defects) {
    visualization_msgs::Marker m = newMarker(scene.frame, stamp, "defects", id++);
    m.color = color(Eigen::Vector4d(0.9, 0.1, 0.1, 1.0));
    Pose local = Pose::Identity();
    if (d.type == DefectType::kNotch) {
      m.type = visualization_msgs::Marker::CUBE;
      local.linear().col(0) = d.length_axis;
      local.linear().col(2) = d.axis;
      local.linear().col(1) = d.axis.cross(d.length_axis);
      local.translation() = d.position + 0.5 * d.height * d.axis;
      m.scale.x = d.length;
      m.scale.y = d.width;
      m.scale.z = d.height;
    } else {
      m.type = visualization_msgs::Marker::CYLINDER;
      local.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d.axis).toRotationMatrix();
      local.translation() =
          d.type == DefectType::kSideDrilledHole ? d.position : Eigen::Vector3d(d.position + 0.5 * d.length * d.axis);
      m.scale.x = m.scale.y = d.diameter;
      m.scale.z = d.length;
    }
    m.pose = toPoseMsg(specimen * local);
    out.markers.push_back(m);
  }
  return out;
}

void updateFromJointState(const sensor_msgs::JointState& msg, const snake_kinematics::ArmModel& model,
                          snake_kinematics::DofVector* x, std::array<bool, snake_kinematics::kNumDof>* seen) {
  // Not snake_common::positionsByName: the arm's joints may come in several messages, so absent ones are kept.
  const std::vector<std::string> names = model.jointNames();
  const std::size_t n = std::min(msg.name.size(), msg.position.size());
  for (std::size_t i = 0; i < n; ++i) {
    const auto it = std::find(names.begin(), names.end(), msg.name[i]);
    if (it == names.end() || !std::isfinite(msg.position[i])) continue;
    const auto index = it - names.begin();
    (*x)[index] = msg.position[i];
    (*seen)[index] = true;
  }
}

diagnostic_msgs::DiagnosticStatus toDiagnosticStatus(const CollisionReport& report, const std::string& name) {
  diagnostic_msgs::DiagnosticStatus s;
  s.name = name;
  s.hardware_id = "snake_world";
  auto add = [&s](const std::string& key, const std::string& value) {
    diagnostic_msgs::KeyValue kv;
    kv.key = key;
    kv.value = value;
    s.values.push_back(kv);
  };
  char text[256];
  if (report.in_collision) {
    s.level = diagnostic_msgs::DiagnosticStatus::ERROR;
    std::snprintf(text, sizeof text, "collision: %zu link-object pair(s), first %s with %s", report.contacts.size(),
                  report.contacts.front().link.c_str(), report.contacts.front().object.c_str());
  } else {
    s.level = diagnostic_msgs::DiagnosticStatus::OK;
    std::snprintf(text, sizeof text, "clear: %.1f mm from %s to %s", 1e3 * report.min_distance,
                  report.closest.link.c_str(), report.closest.object.c_str());
  }
  s.message = text;
  add("in_collision", report.in_collision ? "true" : "false");
  std::snprintf(text, sizeof text, "%.6f", report.min_distance);
  add("min_distance", text);
  add("closest_link", report.closest.link);
  add("closest_object", report.closest.object);
  add("contacts", std::to_string(report.contacts.size()));
  for (std::size_t i = 0; i < report.contacts.size(); ++i) {
    add("contact_" + std::to_string(i), report.contacts[i].link + "|" + report.contacts[i].object);
  }
  return s;
}

CameraOptions readCameraOptions(const ros::NodeHandle& pnh) {
  CameraOptions o;
  constexpr double kDeg = M_PI / 180.0;
  pnh.param("width", o.width, o.width);
  pnh.param("height", o.height, o.height);
  pnh.param("decimation", o.decimation, o.decimation);
  o.horizontal_fov = kDeg * pnh.param("horizontal_fov_deg", o.horizontal_fov / kDeg);
  o.vertical_fov = kDeg * pnh.param("vertical_fov_deg", o.vertical_fov / kDeg);
  pnh.param("min_range", o.min_range, o.min_range);
  pnh.param("max_range", o.max_range, o.max_range);
  pnh.param("noise", o.noise, o.noise);
  pnh.param("subpixel", o.subpixel, o.subpixel);
  pnh.param("baseline", o.baseline, o.baseline);
  o.dropout_start_angle = kDeg * pnh.param("dropout_start_angle_deg", o.dropout_start_angle / kDeg);
  pnh.param("dropout_exponent", o.dropout_exponent, o.dropout_exponent);
  pnh.param("dropout_base", o.dropout_base, o.dropout_base);
  const int seed = pnh.param("seed", static_cast<int>(o.seed));
  if (seed < 0) throw ConfigError("~seed", "must be >= 0");
  o.seed = static_cast<std::uint64_t>(seed);
  pnh.param("threads", o.threads, o.threads);
  try {
    o.validate();
  } catch (const ConfigError& e) {
    // CameraOptions names its fields; the parameters of the angles carry a _deg suffix.
    const bool angle = e.key() == "horizontal_fov" || e.key() == "vertical_fov" || e.key() == "dropout_start_angle";
    throw ConfigError("~" + e.key() + (angle ? "_deg" : ""), e.reason());
  }
  return o;
}

Pose readPoseOffset(const ros::NodeHandle& pnh, const std::string& prefix, const Eigen::Vector3d& default_xyz,
                    const Eigen::Vector3d& default_rpy_deg) {
  auto read = [&pnh](const std::string& key, const Eigen::Vector3d& fallback) {
    std::vector<double> v;
    if (!pnh.getParam(key, v)) return fallback;
    if (v.size() != 3) throw ConfigError("~" + key, "must be a list of 3 numbers");
    for (double e : v) {
      if (!std::isfinite(e)) throw ConfigError("~" + key, "must be finite");
    }
    return Eigen::Vector3d(v[0], v[1], v[2]);
  };
  const Eigen::Vector3d xyz = read(prefix + "_xyz", default_xyz);
  const Eigen::Vector3d rpy = read(prefix + "_rpy_deg", default_rpy_deg) * (M_PI / 180.0);
  Pose p = Pose::Identity();
  p.translation() = xyz;
  p.linear() = snake_kinematics::rpyToRotation(rpy.x(), rpy.y(), rpy.z());
  return p;
}

}  // namespace snake_world
