// Conversions and checks of the arm_motion node (motion_conversions.h).
#include "snake_ik/motion_conversions.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <sensor_msgs/point_cloud2_iterator.h>

#include "snake_kinematics/kinematics.h"

namespace snake_ik {
namespace sk = snake_kinematics;

std::string checkPose(const geometry_msgs::Pose& pose, const std::string& field) {
  const auto& p = pose.position;
  if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) return field + ".position: not finite";
  const auto& q = pose.orientation;
  if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z) || !std::isfinite(q.w))
    return field + ".orientation: not finite";
  const double n = std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
  if (n < 1e-6) return field + ".orientation: zero quaternion";
  return "";
}

bool tipOffset(const sk::ArmModel& model, const std::string& tip_frame, sk::Pose* offset) {
  if (tip_frame.empty() || tip_frame == "tool0" || tip_frame == model.tip_frame) {
    *offset = sk::Pose::Identity();
    return true;
  }
  if (tip_frame == "probe") {
    *offset = model.end_effector.probe;
    return true;
  }
  return false;
}

double outOfReach(const sk::ArmModel& model, const Eigen::Vector3d& tool0_in_mount) {
  sk::LinkFrames frames;
  sk::DofVector zero = sk::DofVector::Zero();
  zero[sk::kFeedIndex] = model.feed.lower;
  sk::linkFrames(model, zero, &frames);
  const Eigen::Vector3d base = frames.front().translation();
  const double length = (sk::forwardKinematics(model, zero).translation() - base).norm();
  const Eigen::Vector3d axis = Eigen::Vector3d::UnitX();
  const double travel = model.feed.upper - model.feed.lower;
  const double s = std::clamp((tool0_in_mount - base).dot(axis), 0.0, travel);
  return (tool0_in_mount - (base + s * axis)).norm() - length;
}

sk::DofVector clampToLimits(const sk::ArmModel& model, sk::DofVector x) {
  return x.cwiseMax(model.lowerLimits()).cwiseMin(model.upperLimits());
}

snake_msgs::Spine toSpineMsg(const sk::CubicBSpline& spine, std::uint32_t committed, const std_msgs::Header& header) {
  snake_msgs::Spine msg;
  msg.header = header;
  msg.degree = 3;
  for (const Eigen::Vector3d& p : spine.controlPoints()) {
    geometry_msgs::Point q;
    q.x = p.x();
    q.y = p.y();
    q.z = p.z();
    msg.control_points.push_back(q);
  }
  msg.knots = spine.knots();
  msg.committed = std::min<std::uint32_t>(committed, static_cast<std::uint32_t>(msg.control_points.size()));
  return msg;
}

visualization_msgs::MarkerArray spineMarkers(const sk::CubicBSpline& spine, double committed_parameter,
                                             const std_msgs::Header& header, const std::string& ns,
                                             const std::array<float, 3>& rgb) {
  visualization_msgs::MarkerArray out;
  auto strip = [&](int id, double u0, double u1, double width, float alpha, float shade) {
    visualization_msgs::Marker m;
    m.header = header;
    m.ns = ns;
    m.id = id;
    m.type = visualization_msgs::Marker::LINE_STRIP;
    m.action = visualization_msgs::Marker::ADD;
    m.pose.orientation.w = 1.0;
    m.scale.x = width;
    m.color.r = rgb[0] * shade;
    m.color.g = rgb[1] * shade;
    m.color.b = rgb[2] * shade;
    m.color.a = alpha;
    const double length = u1 > u0 ? spine.arcLength(u0, u1) : 0.0;
    const int n = std::max(2, static_cast<int>(std::ceil(length / 0.01)) + 1);
    for (int i = 0; i < n && u1 > u0; ++i) {
      const Eigen::Vector3d p = spine.point(u0 + (u1 - u0) * i / (n - 1));
      geometry_msgs::Point q;
      q.x = p.x();
      q.y = p.y();
      q.z = p.z();
      m.points.push_back(q);
    }
    if (m.points.empty()) m.action = visualization_msgs::Marker::DELETE;
    out.markers.push_back(m);
  };
  const double u_min = spine.minParameter(), u_max = spine.maxParameter();
  const double u_c = std::clamp(committed_parameter, u_min, u_max);
  strip(0, u_min, u_c, 0.012, 1.0f, 1.0f);  // committed
  strip(1, u_c, u_max, 0.006, 0.6f, 0.5f);  // virtual
  visualization_msgs::Marker cp;
  cp.header = header;
  cp.ns = ns;
  cp.id = 2;
  cp.type = visualization_msgs::Marker::SPHERE_LIST;
  cp.action = visualization_msgs::Marker::ADD;
  cp.pose.orientation.w = 1.0;
  cp.scale.x = cp.scale.y = cp.scale.z = 0.008;
  cp.color.r = rgb[0];
  cp.color.g = rgb[1];
  cp.color.b = rgb[2];
  cp.color.a = 0.5f;
  for (const Eigen::Vector3d& p : spine.controlPoints()) {
    geometry_msgs::Point q;
    q.x = p.x();
    q.y = p.y();
    q.z = p.z();
    cp.points.push_back(q);
  }
  out.markers.push_back(cp);
  return out;
}

sensor_msgs::PointCloud2 toCloud(const std::vector<Eigen::Vector3d>& points, const std_msgs::Header& header) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header = header;
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2FieldsByString(1, "xyz");
  modifier.resize(points.size());
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  for (const Eigen::Vector3d& p : points) {
    *x = static_cast<float>(p.x());
    *y = static_cast<float>(p.y());
    *z = static_cast<float>(p.z());
    ++x;
    ++y;
    ++z;
  }
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.is_dense = true;
  return cloud;
}

std::vector<Eigen::Vector3d> fromCloud(const sensor_msgs::PointCloud2& cloud, int stride,
                                       const Eigen::Isometry3d& to_world) {
  bool has_x = false, has_y = false, has_z = false;
  for (const auto& f : cloud.fields) {
    const bool is_float = f.datatype == sensor_msgs::PointField::FLOAT32;
    if (f.name == "x") has_x = is_float;
    if (f.name == "y") has_y = is_float;
    if (f.name == "z") has_z = is_float;
  }
  if (!has_x || !has_y || !has_z) throw std::invalid_argument("cloud: needs float32 fields x, y and z");
  std::vector<Eigen::Vector3d> out;
  const std::size_t n = static_cast<std::size_t>(cloud.width) * cloud.height;
  if (n == 0) return out;
  out.reserve(n / std::max(1, stride) + 1);
  sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z");
  for (std::size_t i = 0; i < n; ++i, ++x, ++y, ++z) {
    if (stride > 1 && i % static_cast<std::size_t>(stride) != 0) continue;
    if (!std::isfinite(*x) || !std::isfinite(*y) || !std::isfinite(*z)) continue;
    out.push_back(to_world * Eigen::Vector3d(*x, *y, *z));
  }
  return out;
}

trajectory_msgs::JointTrajectory toTrajectoryMsg(const snake_motion_planning::JointTrajectory& trajectory) {
  trajectory_msgs::JointTrajectory msg;
  msg.joint_names = trajectory.joint_names;
  for (std::size_t i = 0; i < trajectory.times.size(); ++i) {
    trajectory_msgs::JointTrajectoryPoint p;
    const sk::DofVector& q = trajectory.positions[i];
    const sk::DofVector& v = trajectory.velocities[i];
    p.positions.assign(q.data(), q.data() + q.size());
    p.velocities.assign(v.data(), v.data() + v.size());
    p.time_from_start = ros::Duration(trajectory.times[i]);
    msg.points.push_back(p);
  }
  return msg;
}

std::vector<sk::DofVector> interpolateJoints(const sk::DofVector& a, const sk::DofVector& b, double step) {
  sk::DofVector scaled = b - a;
  scaled[sk::kFeedIndex] *= 10.0;  // 0.1 m of feed counts as 1 rad
  const int n = std::max(1, static_cast<int>(std::ceil(scaled.cwiseAbs().maxCoeff() / step)));
  std::vector<sk::DofVector> out;
  for (int i = 0; i <= n; ++i) out.push_back(a + (b - a) * (static_cast<double>(i) / n));
  return out;
}

namespace {

double jointStep(const sk::DofVector& a, const sk::DofVector& b) {
  sk::DofVector d = b - a;
  d[sk::kFeedIndex] *= 10.0;
  return d.cwiseAbs().maxCoeff();
}

sk::Pose interpolatePose(const sk::Pose& a, const sk::Pose& b, double t) {
  sk::Pose p = sk::Pose::Identity();
  p.translation() = a.translation() + t * (b.translation() - a.translation());
  p.linear() = Eigen::Quaterniond(a.linear()).slerp(t, Eigen::Quaterniond(b.linear())).toRotationMatrix();
  return p;
}

double distanceToSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0.0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

}  // namespace

ToolPathPlan planToolPath(const sk::ArmModel& model, const std::vector<sk::Pose>& tips, const sk::Pose& tip,
                          const sk::DofVector& seed, double step, double max_joint_step, const ToolPathIk& ik) {
  ToolPathPlan plan;
  if (tips.empty()) {
    plan.error_code = 1;
    plan.message = "plan.points: empty";
    return plan;
  }
  const sk::Pose tip_inverse = tip.inverse();
  plan.configurations.push_back(seed);
  plan.desired.push_back(sk::forwardKinematics(model, seed) * tip);
  sk::DofVector x = seed;
  for (std::size_t k = 0; k < tips.size(); ++k) {
    // The first point is reached from the seed in one IK solve (no path constraint before it).
    std::vector<sk::Pose> steps;
    if (k == 0) {
      steps.push_back(tips[0]);
    } else {
      const double d = (tips[k].translation() - tips[k - 1].translation()).norm();
      const int n = std::max(1, static_cast<int>(std::ceil(d / step)));
      for (int i = 1; i <= n; ++i) steps.push_back(interpolatePose(tips[k - 1], tips[k], static_cast<double>(i) / n));
    }
    for (const sk::Pose& target : steps) {
      sk::DofVector solution;
      std::string why;
      if (!ik(target * tip_inverse, x, &solution, &why)) {
        plan.error_code = 2;
        plan.failed_point = static_cast<int>(k);
        plan.message = "point " + std::to_string(k) + ": IK failed: " + why;
        return plan;
      }
      const double jump = jointStep(x, solution);
      if (k > 0 && jump > max_joint_step) {
        plan.error_code = 3;
        plan.failed_point = static_cast<int>(k);
        plan.message = "point " + std::to_string(k) + ": needs a joint jump of " + std::to_string(jump * 180.0 / M_PI) +
                       " deg between interpolated poses (limit " + std::to_string(max_joint_step * 180.0 / M_PI) + ")";
        return plan;
      }
      if (k > 0) plan.max_joint_step = std::max(plan.max_joint_step, jump);
      x = solution;
      plan.configurations.push_back(x);
      plan.desired.push_back(target);
    }
    plan.point_config.push_back(static_cast<int>(plan.configurations.size()) - 1);
  }
  return plan;
}

double pathDeviation(const sk::ArmModel& model, const snake_motion_planning::JointTrajectory& trajectory,
                     const sk::Pose& tip, const std::vector<sk::Pose>& desired, int samples_per_piece) {
  if (trajectory.times.empty() || desired.empty()) return 0.0;
  double worst = 0.0;
  std::size_t hint = 0;
  const int n = static_cast<int>(trajectory.times.size() - 1) * std::max(1, samples_per_piece) + 1;
  for (int i = 0; i < n; ++i) {
    const double t = trajectory.duration() * (n > 1 ? static_cast<double>(i) / (n - 1) : 0.0);
    const Eigen::Vector3d p = (sk::forwardKinematics(model, trajectory.sample(t)) * tip).translation();
    double best = (p - desired.front().translation()).norm();
    // Search the segments around the last best one (the path advances monotonically).
    const std::size_t lo = hint > 8 ? hint - 8 : 0;
    for (std::size_t j = lo; j + 1 < desired.size(); ++j) {
      const double d = distanceToSegment(p, desired[j].translation(), desired[j + 1].translation());
      if (d < best) {
        best = d;
        hint = j;
      }
    }
    worst = std::max(worst, best);
  }
  return worst;
}

}  // namespace snake_ik
