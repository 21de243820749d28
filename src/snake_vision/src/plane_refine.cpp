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

std::vector<Eigen::Isometry3d> refineJointPointToPlane(const std::vector<PlaneView>& views,
                                                       std::vector<Eigen::Isometry3d> poses,
                                                       const PlaneRefineOptions& o, int* steps) {
  const std::size_t nv = views.size();
  int done = 0;
  // Unknowns: 6 per free view (translation, rotation about its points' centroid).
  std::vector<int> slot(nv, -1);
  int nfree = 0;
  for (std::size_t i = 0; i < nv; ++i)
    if (!views[i].fixed && views[i].source && views[i].target.tree) slot[i] = nfree++;
  if (nfree == 0 || poses.size() != nv) {
    if (steps) *steps = 0;
    return poses;
  }
  using Mat = Eigen::MatrixXd;
  using Vec6 = Eigen::Matrix<double, 6, 1>;
  const double max2 = o.distance * o.distance;
  const double min_cos = std::cos(o.max_normal_angle);
  Eigen::VectorXd moved = Eigen::VectorXd::Zero(6 * nfree);  // sum of the steps: the prior's residual
  for (int it = 0; it < o.iterations; ++it) {
    std::vector<Eigen::Vector3d> centre(nv, Eigen::Vector3d::Zero());
    for (std::size_t i = 0; i < nv; ++i) {
      if (!views[i].source || views[i].source->empty()) continue;
      for (const auto& p : *views[i].source) centre[i] += poses[i] * p.getVector3fMap().cast<double>();
      centre[i] /= static_cast<double>(views[i].source->size());
    }
    Mat h = Mat::Zero(6 * nfree, 6 * nfree);
    Eigen::VectorXd g = Eigen::VectorXd::Zero(6 * nfree);
    std::size_t matched = 0;
    // Each view's source points against every other view (one thread per source view, summed after).
#pragma omp parallel
    {
      Mat hl = Mat::Zero(6 * nfree, 6 * nfree);
      Eigen::VectorXd gl = Eigen::VectorXd::Zero(6 * nfree);
      std::size_t ml = 0;
      std::vector<int> idx(1);
      std::vector<float> d2(1);
#pragma omp for schedule(dynamic)
      for (std::size_t i = 0; i < nv; ++i) {
        if (!views[i].source) continue;
        for (std::size_t j = 0; j < nv; ++j) {
          if (j == i || (slot[i] < 0 && slot[j] < 0)) continue;
          const Eigen::Isometry3d ji = poses[j].inverse() * poses[i];
          const Eigen::Matrix3d rj = poses[j].rotation(), rji = ji.rotation();
          // The surfaces (point-to-plane), then the outlines (edge points against edge points, residual along the
          // target edge's in-plane outward direction): the same residual with another direction.
          for (int channel = 0; channel < 2; ++channel) {
            const Cloud* src = channel == 0 ? views[i].source : views[i].edge_source;
            const std::vector<Eigen::Vector3f>* sn = channel == 0 ? views[i].source_normals : views[i].edge_normals;
            const PlaneTarget& t = channel == 0 ? views[j].target : views[j].edges;
            const double weight = channel == 0 ? 1.0 : o.edge_weight;
            if (!src || !t.tree || !t.points || !t.normals || t.points->empty() || weight <= 0.0) continue;
            const bool has_normals = sn && sn->size() == src->size();
            for (std::size_t s = 0; s < src->size(); ++s) {
              const Eigen::Vector3d pl = (*src)[s].getVector3fMap().cast<double>();
              const Eigen::Vector3d pj = ji * pl;
              const PointT pq(static_cast<float>(pj.x()), static_cast<float>(pj.y()), static_cast<float>(pj.z()));
              if (t.tree->nearestKSearch(pq, 1, idx, d2) < 1 || d2[0] > max2) continue;
              const std::size_t k = static_cast<std::size_t>(idx[0]);
              Eigen::Vector3d nl = (*t.normals)[k].cast<double>();
              if (nl.squaredNorm() < 0.5) continue;
              if (has_normals) {
                const Eigen::Vector3d ns = rji * (*sn)[s].cast<double>();
                if (ns.dot(nl) < min_cos) continue;
                // Symmetric: along the mean of both normals. Between samples of a curved surface a few mm apart the
                // target's tangent plane alone is off by d^2 / 2R, always to the same side; the mean cancels that.
                if (o.symmetric) nl = (ns + nl).normalized();
              }
              const Eigen::Vector3d ql = (*t.points)[k].getVector3fMap().cast<double>();
              const double r = nl.dot(pj - ql);
              const double w = weight * (o.huber > 0.0 && std::fabs(r) > o.huber ? o.huber / std::fabs(r) : 1.0);
              const Eigen::Vector3d n = rj * nl, pw = poses[i] * pl, qw = poses[j] * ql;
              Vec6 ji_j, jj_j;  // d r / d motion of view i, of view j
              ji_j.head<3>() = n;
              ji_j.tail<3>() = (pw - centre[i]).cross(n);
              jj_j.head<3>() = -n;
              jj_j.tail<3>() = -(qw - centre[j]).cross(n);
              const int a = slot[i], b = slot[j];
              if (a >= 0) {
                hl.block<6, 6>(6 * a, 6 * a) += w * ji_j * ji_j.transpose();
                gl.segment<6>(6 * a) += w * ji_j * r;
              }
              if (b >= 0) {
                hl.block<6, 6>(6 * b, 6 * b) += w * jj_j * jj_j.transpose();
                gl.segment<6>(6 * b) += w * jj_j * r;
              }
              if (a >= 0 && b >= 0) {
                hl.block<6, 6>(6 * a, 6 * b) += w * ji_j * jj_j.transpose();
                hl.block<6, 6>(6 * b, 6 * a) += w * jj_j * ji_j.transpose();
              }
              ++ml;
            }
          }
        }
      }
#pragma omp critical
      {
        h += hl;
        g += gl;
        matched += ml;
      }
    }
    if (matched < static_cast<std::size_t>(6 * nfree)) break;
    // A weak prior on the start poses (the view-by-view ICP's): a direction the pairs hardly fix (a part without
    // outlines, smooth in one direction) stays where ICP put it instead of following the noise. Weight per pair:
    // prior x (1 per m of translation, (0.1 m)^2 per rad of rotation), like GICP's in-plane weight of 1e-3.
    const double kappa = o.prior * static_cast<double>(matched) / nfree;
    for (int k = 0; k < nfree; ++k)
      for (int d = 0; d < 6; ++d) {
        const double scale = d < 3 ? 1.0 : 0.01;
        h(6 * k + d, 6 * k + d) += kappa * scale + 1e-9 * static_cast<double>(matched);
        g(6 * k + d) += kappa * scale * moved(6 * k + d);
      }
    const Eigen::VectorXd x = -h.ldlt().solve(g);
    moved += x;
    if (!x.allFinite()) break;
    double largest = 0.0;
    for (std::size_t i = 0; i < nv; ++i) {
      if (slot[i] < 0) continue;
      const Vec6 xi = x.segment<6>(6 * slot[i]);
      const Eigen::Vector3d w = xi.tail<3>();
      Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
      if (w.norm() > 0) delta.linear() = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix();
      delta.translation() = centre[i] + xi.head<3>() - delta.linear() * centre[i];
      poses[i] = delta * poses[i];
      poses[i].linear() = Eigen::Quaterniond(poses[i].rotation()).normalized().toRotationMatrix();
      largest = std::max(largest, xi.head<3>().norm() + 0.1 * w.norm());
    }
    ++done;
    if (largest < o.min_step) break;
  }
  if (steps) *steps = done;
  return poses;
}

}  // namespace snake_vision
