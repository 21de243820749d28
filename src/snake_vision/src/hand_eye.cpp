#include "snake_vision/hand_eye.h"

#include <opencv2/calib3d.hpp>
#include <opencv2/core.hpp>

#include <cmath>
#include <fstream>
#include <iomanip>
#include <stdexcept>

#include "snake_common/options.h"
#include "snake_vision/registration.h"

namespace snake_vision {

namespace {

cv::Mat rotationMat(const Eigen::Matrix3d& r) {
  cv::Mat m(3, 3, CV_64F);
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) m.at<double>(i, j) = r(i, j);
  return m;
}

cv::Mat vectorMat(const Eigen::Vector3d& t) {
  cv::Mat m(3, 1, CV_64F);
  for (int i = 0; i < 3; ++i) m.at<double>(i, 0) = t(i);
  return m;
}

// RMS spread of world_T_model_i = world_T_tool_i X camera_T_model_i about their first (translation, angle).
std::pair<double, double> spread(const std::vector<Eigen::Isometry3d>& tool, const std::vector<Eigen::Isometry3d>& cam,
                                 const Eigen::Isometry3d& x) {
  std::vector<Eigen::Isometry3d> m(tool.size());
  Eigen::Vector3d mean = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < tool.size(); ++i) {
    m[i] = tool[i] * x * cam[i].inverse();
    mean += m[i].translation();
  }
  mean /= static_cast<double>(m.size());
  double t2 = 0.0, a2 = 0.0;
  for (const auto& p : m) {
    t2 += (p.translation() - mean).squaredNorm();
    const double a = Eigen::AngleAxisd((p.rotation() * m[0].rotation().transpose())).angle();
    a2 += a * a;
  }
  return {std::sqrt(t2 / static_cast<double>(m.size())), std::sqrt(a2 / static_cast<double>(m.size()))};
}

}  // namespace

HandEyeResult estimateHandEye(const std::vector<Eigen::Isometry3d>& world_T_tool,
                              const std::vector<Eigen::Isometry3d>& model_T_camera, const Eigen::Isometry3d& nominal) {
  if (world_T_tool.size() != model_T_camera.size())
    throw std::invalid_argument("hand-eye: " + std::to_string(world_T_tool.size()) + " tool poses but " +
                                std::to_string(model_T_camera.size()) + " camera poses");
  if (world_T_tool.size() < 3)
    throw std::invalid_argument("hand-eye: needs at least 3 views, has " + std::to_string(world_T_tool.size()));
  double max_rot = 0.0;
  for (std::size_t i = 1; i < world_T_tool.size(); ++i)
    max_rot = std::max(max_rot, poseDifference(world_T_tool[i], world_T_tool[0]).second);
  if (max_rot < 1.0 * M_PI / 180)
    throw std::invalid_argument(
        "hand-eye: the tool turns less than 1 deg between the views: the mounting cannot be "
        "told from them");
  std::vector<cv::Mat> rg, tg, rc, tc;
  for (std::size_t i = 0; i < world_T_tool.size(); ++i) {
    rg.push_back(rotationMat(world_T_tool[i].rotation()));
    tg.push_back(vectorMat(world_T_tool[i].translation()));
    const Eigen::Isometry3d c = model_T_camera[i].inverse();  // camera_T_model: the "target" in the camera
    rc.push_back(rotationMat(c.rotation()));
    tc.push_back(vectorMat(c.translation()));
  }
  cv::Mat r, t;
  cv::calibrateHandEye(rg, tg, rc, tc, r, t, cv::CALIB_HAND_EYE_PARK);
  HandEyeResult res;
  Eigen::Matrix3d rot;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) rot(i, j) = r.at<double>(i, j);
  res.tool_T_camera.linear() = Eigen::Quaterniond(rot).normalized().toRotationMatrix();
  res.tool_T_camera.translation() = Eigen::Vector3d(t.at<double>(0), t.at<double>(1), t.at<double>(2));
  if (!res.tool_T_camera.matrix().allFinite()) throw std::invalid_argument("hand-eye: the estimate is not finite");
  const auto d = poseDifference(res.tool_T_camera, nominal);
  res.translation_from_nominal = d.first;
  res.angle_from_nominal = d.second;
  const auto s = spread(world_T_tool, model_T_camera, res.tool_T_camera);
  res.residual_translation_rms = s.first;
  res.residual_angle_rms = s.second;
  res.nominal_residual_translation_rms = spread(world_T_tool, model_T_camera, nominal).first;
  res.poses = static_cast<int>(world_T_tool.size());
  return res;
}

void writeHandEyeFile(const std::string& path, const HandEyeResult& r, const std::string& child_frame) {
  std::ofstream f(path);
  if (!f) throw std::runtime_error("hand-eye: cannot write " + path);
  const Eigen::Quaterniond q(r.tool_T_camera.rotation());
  const Eigen::Vector3d p = r.tool_T_camera.translation();
  f << std::setprecision(9);
  f << "# Camera mounting estimated by snake_vision's hand-eye check (cv::calibrateHandEye, Park) from " << r.poses
    << " registered views.\n";
  f << "# From the nominal: " << r.translation_from_nominal * 1e3 << " mm, " << r.angle_from_nominal * 180 / M_PI
    << " deg; spread of the model pose over the views " << r.residual_translation_rms * 1e3 << " mm (nominal "
    << r.nominal_residual_translation_rms * 1e3 << " mm).\n";
  f << "hand_eye:\n  parent: tool0\n  child: " << child_frame << "\n";
  f << "  xyz: [" << p.x() << ", " << p.y() << ", " << p.z() << "]\n";
  f << "  quaternion_xyzw: [" << q.x() << ", " << q.y() << ", " << q.z() << ", " << q.w() << "]\n";
  if (!f) throw std::runtime_error("hand-eye: cannot write " + path);
}

Eigen::Isometry3d readHandEyeFile(const std::string& path) {
  const snake_common::OptionsReader root = snake_common::OptionsReader::fromFile(path);
  const snake_common::OptionsReader h = root.map("hand_eye");
  h.ignore("parent");
  h.ignore("child");
  const std::vector<double> p = h.getFiniteList("xyz", 3);
  const std::vector<double> q = h.getFiniteList("quaternion_xyzw", 4);
  Eigen::Isometry3d x = Eigen::Isometry3d::Identity();
  Eigen::Quaterniond quat(q[3], q[0], q[1], q[2]);
  snake_common::validateIn(h, [&] {
    snake_common::require(std::fabs(quat.norm() - 1.0) < 1e-3,
                          h.path().empty() ? "quaternion_xyzw" : h.path() + ".quaternion_xyzw",
                          "must be a unit quaternion");
  });
  x.linear() = quat.normalized().toRotationMatrix();
  x.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  root.finish();
  return x;
}

}  // namespace snake_vision
