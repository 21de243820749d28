#include "snake_vision/plane_refine.h"

#include <algorithm>
#include <cmath>

namespace snake_vision {

PlaneStep pointToPlaneStep(const Cloud& source, const Eigen::Isometry3d& pose, const PlaneTarget& target,
                           double distance, double huber) {
  PlaneStep st;
  if (!target.points || !target.tree || !target.normals || source.empty()) return st;
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  const double max2 = distance * distance;
  // Rotation about the centroid of the placed points: a well-conditioned parametrisation.
  Eigen::Vector3d c = Eigen::Vector3d::Zero();
  for (const auto& p : source) c += pose * p.getVector3fMap().cast<double>();
  c /= static_cast<double>(source.size());
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  Eigen::Matrix<double, 6, 1> g = Eigen::Matrix<double, 6, 1>::Zero();
  std::size_t n = 0;
  double sum2 = 0.0;
  for (const auto& p : source) {
    const Eigen::Vector3d q = pose * p.getVector3fMap().cast<double>();
    const PointT pq(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
    if (target.tree->nearestKSearch(pq, 1, idx, d2) < 1 || d2[0] > max2) continue;
    const std::size_t k = static_cast<std::size_t>(idx[0]);
    const Eigen::Vector3d nm = (*target.normals)[k].cast<double>();
    if (nm.squaredNorm() < 0.5) continue;
    const double r = nm.dot(q - (*target.points)[k].getVector3fMap().cast<double>());
    const double w = huber > 0.0 && std::fabs(r) > huber ? huber / std::fabs(r) : 1.0;
    Eigen::Matrix<double, 6, 1> j;
    j.head<3>() = nm;
    j.tail<3>() = (q - c).cross(nm);
    h += w * j * j.transpose();
    g += w * j * r;
    sum2 += r * r;
    ++n;
  }
  st.matched = n;
  if (n < 6) return st;
  st.rms = std::sqrt(sum2 / static_cast<double>(n));
  h += 1e-9 * static_cast<double>(n) * Eigen::Matrix<double, 6, 6>::Identity();
  const Eigen::Matrix<double, 6, 1> x = -h.ldlt().solve(g);
  if (!x.allFinite()) return st;
  const Eigen::Vector3d w = x.tail<3>();
  Eigen::Matrix3d rot = Eigen::Matrix3d::Identity();
  if (w.norm() > 0) rot = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
  st.delta.linear() = rot;
  st.delta.translation() = c + x.head<3>() - rot * c;
  st.size = x.head<3>().norm() + w.norm() * 0.1;
  st.ok = true;
  return st;
}

Eigen::Isometry3d refinePointToPlane(const Cloud& source, Eigen::Isometry3d pose, const PlaneTarget& target,
                                     const PlaneRefineOptions& o, int* steps) {
  int done = 0;
  for (int it = 0; it < o.iterations && pose.matrix().allFinite(); ++it) {
    const PlaneStep st = pointToPlaneStep(source, pose, target, o.distance, o.huber);
    if (!st.ok) break;
    pose = st.delta * pose;
    pose.linear() = Eigen::Quaterniond(pose.rotation()).normalized().toRotationMatrix();
    ++done;
    if (st.size < o.min_step) break;
  }
  if (steps) *steps = done;
  return pose;
}

}  // namespace snake_vision
