#include "snake_vision/registration.h"

#include "snake_vision/plane_refine.h"

#include <pcl/common/transforms.h>
#include <pcl/features/normal_3d.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/kdtree/kdtree_flann.h>
#include <pcl/registration/gicp.h>
#include <pcl/registration/icp.h>
#include <pcl/registration/icp_nl.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace snake_vision {

namespace {

using snake_common::require;
using Clock = std::chrono::steady_clock;
using NormalCloud = pcl::PointCloud<pcl::PointNormal>;
using Gicp = pcl::GeneralizedIterativeClosestPoint<PointT, PointT>;
using Covariances = Gicp::MatricesVector;
using CovariancesPtr = Gicp::MatricesVectorPtr;

std::string key(const std::string& prefix, const std::string& k) { return prefix.empty() ? k : prefix + "." + k; }

double seconds(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

std::string fmt(const char* f, double a, double b = 0.0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b);
  return buf;
}

// The outline of a view (optical frame), found in its organised image at full resolution: a pixel whose neighbour
// 2 pixels away (in one of the four directions) is missing or more than 10 mm farther is on the near side of the edge;
// its direction away from the part (in the surface's tangent plane) is the way to its inward neighbours. A pixel
// with a nearer neighbour is the far side of a depth step (an occlusion boundary, which moves with the viewpoint)
// and is left out, as are limbs (the outline of a curved surface turning away, whose place also moves with the
// viewpoint: the surface is seen edge-on there, its normal more than max_view_angle off the line of sight).
// Voxel centroids are no use here: their bias at an edge follows the voxel grid's phase along the edge.
struct Outline {
  Cloud::Ptr points{new Cloud};
  std::vector<Eigen::Vector3f> directions;
  pcl::search::KdTree<PointT>::Ptr tree;
};

Outline outlineOf(const Cloud& image, double max_range, const Cloud& local_xyz,
                  const std::vector<Eigen::Vector3f>& normals, const pcl::search::KdTree<PointT>& tree,
                  double max_view_angle) {
  Outline out;
  out.tree.reset(new pcl::search::KdTree<PointT>);
  const int w = static_cast<int>(image.width), h = static_cast<int>(image.height);
  if (h < 5 || static_cast<std::size_t>(w) * static_cast<std::size_t>(h) != image.size()) return out;
  const double max2 = max_range * max_range;
  auto valid = [&](int r, int c, Eigen::Vector3d* p) {
    if (r < 0 || c < 0 || r >= h || c >= w) return false;
    const PointT& q = image[static_cast<std::size_t>(r) * static_cast<std::size_t>(w) + static_cast<std::size_t>(c)];
    if (!std::isfinite(q.x) || !std::isfinite(q.y) || !std::isfinite(q.z)) return false;
    *p = q.getVector3fMap().cast<double>();
    return p->squaredNorm() <= max2;
  };
  const int dr[4] = {-2, 2, 0, 0}, dc[4] = {0, 0, -2, 2};
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  for (int r = 0; r < h; ++r)
    for (int c = 0; c < w; ++c) {
      Eigen::Vector3d p;
      if (!valid(r, c, &p)) continue;
      const double range = p.norm();
      Eigen::Vector3d inward = Eigen::Vector3d::Zero();
      bool edge = false, far_side = false;
      for (int k = 0; k < 4; ++k) {
        Eigen::Vector3d q, qi;
        const bool out_ok = valid(r + dr[k], c + dc[k], &q);
        if (out_ok && q.norm() < range - 0.010) far_side = true;
        if (out_ok && q.norm() <= range + 0.010) continue;
        // Missing or farther that way: the opposite neighbour must lie on this surface.
        if (!valid(r - dr[k], c - dc[k], &qi) || std::fabs(qi.norm() - range) > 0.010) continue;
        edge = true;
        inward += qi - p;
      }
      if (!edge || far_side || !(inward.norm() > 0)) continue;
      const PointT pt(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
      if (tree.nearestKSearch(pt, 1, idx, d2) < 1) continue;
      const Eigen::Vector3d n = normals[static_cast<std::size_t>(idx[0])].cast<double>();
      if (!(n.squaredNorm() > 0.5) || std::fabs(n.dot(p / range)) < std::cos(max_view_angle)) continue;
      Eigen::Vector3d m = -inward;
      m -= m.dot(n) * n;
      if (!(m.norm() > 1e-9)) continue;
      out.points->push_back(pt);
      out.directions.push_back(m.normalized().cast<float>());
    }
  (void)local_xyz;
  if (!out.points->empty()) out.tree->setInputCloud(out.points);
  return out;
}

// A view prepared for registration: voxel-filtered points (optical frame) with normals towards the camera.
struct Prepared {
  NormalCloud::Ptr local;   // optical frame: the view's part of the model
  Covariances cov;          // GICP's plane covariances of the local points (optical frame)
  NormalCloud::Ptr source;  // at most max_source_points of local (evenly strided): what is aligned to the model
  Covariances source_cov;   // their covariances
  Cloud::Ptr plane_source;  // at most plane_source_points of local (evenly strided): the point-to-plane stage's
  std::vector<Eigen::Vector3f> plane_source_normals;
  Cloud::Ptr local_xyz;  // the local points, their k-d tree and normals: the view as a joint stage's target
  pcl::search::KdTree<PointT>::Ptr local_tree;
  std::vector<Eigen::Vector3f> local_normals;
  Outline outline;            // of the joint stage's outline pairs: all of them as the target
  Cloud::Ptr outline_source;  // at most plane_source_points / 2 of them (evenly strided) as the source
  std::vector<Eigen::Vector3f> outline_source_directions;
  bool ok = false;
};

// GICP's covariances (PCL's computeCovariances: the k-neighbourhood's covariance with its singular values replaced
// by 1, 1, 1e-3), computed once per view instead of at every ICP run.
// GICP's covariances of @p xyz and, when @p normals is set, the normals (the covariance's least direction, towards
// the camera at the origin): one k-neighbour search per point serves both.
Covariances covariancesOf(const Cloud::ConstPtr& xyz, int k, NormalCloud* normals) {
  pcl::KdTreeFLANN<PointT> tree;
  tree.setInputCloud(xyz);
  Covariances out(xyz->size());
  if (normals) normals->clear();
  std::vector<int> idx;
  std::vector<float> d2;
  for (std::size_t i = 0; i < xyz->size(); ++i) {
    const int n = tree.nearestKSearch((*xyz)[i], k, idx, d2);
    Eigen::Vector3d mean = Eigen::Vector3d::Zero();
    Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
    for (int j = 0; j < n; ++j) {
      const Eigen::Vector3d p =
          (*xyz)[static_cast<std::size_t>(idx[static_cast<std::size_t>(j)])].getVector3fMap().cast<double>();
      mean += p;
      cov += p * p.transpose();
    }
    if (n > 0) {
      mean /= n;
      cov = cov / n - mean * mean.transpose();
    }
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es;
    es.computeDirect(cov);  // eigenvalues ascending: column 0 is the normal
    const Eigen::Matrix3d u = es.eigenvectors();
    out[i] = 1e-3 * u.col(0) * u.col(0).transpose() + u.col(1) * u.col(1).transpose() + u.col(2) * u.col(2).transpose();
    if (normals && u.allFinite() && n >= 3) {
      const PointT& q = (*xyz)[i];
      Eigen::Vector3d nv = u.col(0);
      if (nv.dot(q.getVector3fMap().cast<double>()) > 0) nv = -nv;
      pcl::PointNormal pn;
      pn.x = q.x;
      pn.y = q.y;
      pn.z = q.z;
      pn.normal_x = static_cast<float>(nv.x());
      pn.normal_y = static_cast<float>(nv.y());
      pn.normal_z = static_cast<float>(nv.z());
      pn.curvature = 0.0f;
      normals->push_back(pn);
      out[normals->size() - 1] = out[i];
    }
  }
  if (normals) out.resize(normals->size());
  return out;
}

void appendRotated(const Covariances& local, const Eigen::Isometry3d& pose, Covariances* out) {
  const Eigen::Matrix3d r = pose.rotation();
  for (const auto& c : local) out->push_back(r * c * r.transpose());
}

NormalCloud::Ptr withNormals(const Cloud::ConstPtr& cloud, int k) {
  pcl::NormalEstimation<PointT, pcl::Normal> ne;
  ne.setInputCloud(cloud);
  pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>);
  ne.setSearchMethod(tree);
  ne.setKSearch(k);
  ne.setViewPoint(0.0f, 0.0f, 0.0f);  // optical frame: the camera is at the origin
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  NormalCloud::Ptr out(new NormalCloud);
  out->reserve(cloud->size());
  for (std::size_t i = 0; i < cloud->size(); ++i) {
    const pcl::Normal& n = normals[i];
    if (!std::isfinite(n.normal_x) || !std::isfinite(n.normal_y) || !std::isfinite(n.normal_z)) continue;
    pcl::PointNormal p;
    p.x = (*cloud)[i].x;
    p.y = (*cloud)[i].y;
    p.z = (*cloud)[i].z;
    p.normal_x = n.normal_x;
    p.normal_y = n.normal_y;
    p.normal_z = n.normal_z;
    p.curvature = n.curvature;
    out->push_back(p);
  }
  return out;
}

NormalCloud::Ptr placed(const NormalCloud& local, const Eigen::Isometry3d& pose) {
  NormalCloud::Ptr out(new NormalCloud);
  pcl::transformPointCloudWithNormals(local, *out, pose.matrix().cast<float>());
  return out;
}

Cloud::Ptr xyzOf(const NormalCloud& c) {
  Cloud::Ptr out(new Cloud);
  out->resize(c.size());
  for (std::size_t i = 0; i < c.size(); ++i) (*out)[i] = PointT(c[i].x, c[i].y, c[i].z);
  return out;
}

// The model's points and their k-d tree, built once per view registration and shared by its ICP stages and the
// overlap check.
struct Target {
  Cloud::Ptr xyz;
  pcl::search::KdTree<PointT>::Ptr tree;
  std::vector<Eigen::Vector3f> normals;  // unit, of the point-to-plane stage
};

Target makeTarget(const NormalCloud& model) {
  Target t;
  t.xyz = xyzOf(model);
  t.normals.resize(model.size());
  for (std::size_t i = 0; i < model.size(); ++i) {
    const Eigen::Vector3f n = model[i].getNormalVector3fMap();
    t.normals[i] = n.allFinite() && n.squaredNorm() > 0.5f ? n : Eigen::Vector3f::Zero();
  }
  t.tree.reset(new pcl::search::KdTree<PointT>);
  t.tree->setInputCloud(t.xyz);
  return t;
}

/// One stage of a view's registration: ICP with this correspondence distance and iteration limit.
struct IcpStage {
  double distance = 0.0;  ///< m
  int iterations = 0;
};

/// The stages every view goes through: the coarse one from the FK pose (when configured), then the fine one.
std::vector<IcpStage> stagesOf(const RegistrationOptions& o) {
  std::vector<IcpStage> stages;
  if (o.coarse_correspondence > 0.0 && o.coarse_iterations > 0)
    stages.push_back({o.coarse_correspondence, o.coarse_iterations});
  stages.push_back({o.max_correspondence, o.max_iterations});
  return stages;
}

// Runs one configured PCL ICP (any variant) with the stage's limits; returns its final transform.
// The input source is set before (GICP's setInputSource drops the source covariances given to it).
template <typename Icp, typename Out>
Eigen::Matrix4f runIcp(Icp* icp, const IcpStage& stage) {
  icp->setMaxCorrespondenceDistance(stage.distance);
  icp->setMaximumIterations(stage.iterations);
  Out out;
  icp->align(out);
  return icp->getFinalTransformation();
}

// One ICP stage of @p source (world frame, placed at its current pose) onto the model @p target; returns the
// correction (world frame) to apply to the pose.
Eigen::Isometry3d align(const NormalCloud::Ptr& source, const CovariancesPtr& source_cov,
                        const NormalCloud::Ptr& target, const Target& cache, const CovariancesPtr& target_cov,
                        const IcpStage& stage, const RegistrationOptions& o) {
  Eigen::Matrix4f t = Eigen::Matrix4f::Identity();
  switch (o.method) {
    case IcpMethod::kPointToPoint: {
      pcl::IterativeClosestPoint<PointT, PointT> icp;
      icp.setInputTarget(cache.xyz);
      icp.setSearchMethodTarget(cache.tree, true);
      icp.setTransformationEpsilon(1e-12);  // squared translation step: 1 um
      icp.setEuclideanFitnessEpsilon(1e-12);
      icp.setInputSource(xyzOf(*source));
      t = runIcp<decltype(icp), Cloud>(&icp, stage);
      break;
    }
    case IcpMethod::kPointToPlane: {
      pcl::IterativeClosestPointWithNormals<pcl::PointNormal, pcl::PointNormal> icp;
      icp.setInputTarget(target);
      icp.setTransformationEpsilon(1e-12);  // squared translation step: 1 um
      icp.setEuclideanFitnessEpsilon(1e-12);
      icp.setInputSource(source);
      t = runIcp<decltype(icp), NormalCloud>(&icp, stage);
      break;
    }
    case IcpMethod::kGeneralized: {
      Gicp icp;
      icp.setInputSource(xyzOf(*source));
      icp.setInputTarget(cache.xyz);
      icp.setSearchMethodTarget(cache.tree, true);
      icp.setCorrespondenceRandomness(o.normal_neighbours);
      icp.setSourceCovariances(source_cov);
      icp.setTargetCovariances(target_cov);
      // GICP stops when no entry of the transform moves by more than these in one iteration: 1 um, 1e-6 rad.
      icp.setTransformationEpsilon(1e-6);
      icp.setRotationEpsilon(1e-6);
      // Its inner BFGS stops when the cost's gradient is below PCL's default 1e-2. The plane covariances weigh an
      // in-plane offset 1000 times less than a normal one, so on the plate a view's slide along the weld and roll
      // about the normal stay near their FK values. Measured with 1e-8 (make bench-vision): the pipe's worst view
      // 1.50 -> 0.77 mm, three of the plate's four 1.3-1.8 -> 0.1-0.3 mm (its worst 2.07 -> 2.35 mm), but the
      // synthetic hill-and-step part of test_registration went from 0.21 mm / 0.06 deg to 2.3 mm / 0.85 deg (1e-3
      // .. 1e-5 likewise): the default stays until the cause is understood.
      t = runIcp<decltype(icp), Cloud>(&icp, stage);
      break;
    }
  }
  Eigen::Isometry3d d(t.cast<double>());
  // Re-orthonormalise (float accumulation).
  Eigen::Quaterniond q(d.rotation());
  d.linear() = q.normalized().toRotationMatrix();
  return d;
}

// Fraction of source points within @p distance of the target and the RMS of those distances.
std::pair<double, double> overlapOf(const NormalCloud& source, const pcl::search::KdTree<PointT>& tree,
                                    double distance) {
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  std::size_t n = 0;
  double sum = 0.0;
  const double max2 = distance * distance;
  for (const auto& p : source) {
    if (tree.nearestKSearch(PointT(p.x, p.y, p.z), 1, idx, d2) < 1) continue;
    if (d2[0] <= max2) {
      ++n;
      sum += d2[0];
    }
  }
  if (source.empty()) return {0.0, 0.0};
  return {static_cast<double>(n) / static_cast<double>(source.size()),
          n ? std::sqrt(sum / static_cast<double>(n)) : 0.0};
}

}  // namespace

std::string toString(IcpMethod m) {
  switch (m) {
    case IcpMethod::kPointToPoint: return "point_to_point";
    case IcpMethod::kPointToPlane: return "point_to_plane";
    case IcpMethod::kGeneralized: return "generalized";
  }
  return "?";
}

void RegistrationOptions::validate(const std::string& prefix) const {
  require(snake_common::finiteIn(voxel_size, 1e-4, 0.1), key(prefix, "voxel_size"), "must be in [0.0001, 0.1] m");
  require(snake_common::finiteIn(max_correspondence, 1e-4, 0.5), key(prefix, "max_correspondence"),
          "must be in [0.0001, 0.5] m");
  require(coarse_correspondence == 0.0 || snake_common::finiteIn(coarse_correspondence, max_correspondence, 1.0),
          key(prefix, "coarse_correspondence"), "must be 0 (no coarse stage) or in [max_correspondence, 1] m");
  require(coarse_iterations >= 0 && coarse_iterations <= 1000, key(prefix, "coarse_iterations"),
          "must be in [0, 1000]");
  require(max_iterations >= 1 && max_iterations <= 1000, key(prefix, "max_iterations"), "must be in [1, 1000]");
  require(snake_common::finiteIn(max_correction_angle, 0.0, M_PI), key(prefix, "max_correction_angle_deg"),
          "must be in [0, 180] deg");
  require(snake_common::finiteIn(max_correction_translation, 0.0, 1.0), key(prefix, "max_correction_translation"),
          "must be in [0, 1] m");
  require(min_points >= 3 && min_points <= 10000000, key(prefix, "min_points"), "must be in [3, 1e7]");
  require(snake_common::finiteIn(min_overlap, 0.0, 1.0), key(prefix, "min_overlap"), "must be in [0, 1]");
  require(refine_rounds >= 0 && refine_rounds <= 20, key(prefix, "refine_rounds"), "must be in [0, 20]");
  require(normal_neighbours >= 5 && normal_neighbours <= 100, key(prefix, "normal_neighbours"), "must be in [5, 100]");
  require(snake_common::finiteIn(max_range, 0.1, 20.0), key(prefix, "max_range"), "must be in [0.1, 20] m");
  require(max_source_points >= 100 && max_source_points <= 10000000, key(prefix, "max_source_points"),
          "must be in [100, 1e7]");
  require(joint_iterations >= 0 && joint_iterations <= 100, key(prefix, "joint_iterations"), "must be in [0, 100]");
  require(snake_common::finiteIn(plane_correspondence, 1e-4, 0.5), key(prefix, "plane_correspondence"),
          "must be in [0.0001, 0.5] m");
  require(snake_common::finiteIn(plane_normal_angle, 0.0, M_PI), key(prefix, "plane_normal_angle_deg"),
          "must be in [0, 180] deg");
  require(snake_common::finiteIn(edge_weight, 0.0, 1000.0), key(prefix, "edge_weight"), "must be in [0, 1000]");
  require(snake_common::finiteIn(joint_prior, 0.0, 1.0), key(prefix, "joint_prior"), "must be in [0, 1]");
  require(snake_common::finiteIn(edge_view_angle, 0.0, M_PI / 2), key(prefix, "edge_view_angle_deg"),
          "must be in [0, 90] deg");
  require(snake_common::finiteIn(plane_huber, 0.0, 0.1), key(prefix, "plane_huber"), "must be in [0, 0.1] m");
  require(plane_source_points >= 100 && plane_source_points <= 10000000, key(prefix, "plane_source_points"),
          "must be in [100, 1e7]");
}

RegistrationOptions loadRegistrationOptions(const snake_common::OptionsReader& r) {
  RegistrationOptions o;
  o.method = r.getChoice<IcpMethod>("method",
                                    {{"point_to_point", IcpMethod::kPointToPoint},
                                     {"point_to_plane", IcpMethod::kPointToPlane},
                                     {"generalized", IcpMethod::kGeneralized}},
                                    o.method);
  o.voxel_size = r.getInRange("voxel_size", 1e-4, 0.1, o.voxel_size);
  o.max_correspondence = r.getInRange("max_correspondence", 1e-4, 0.5, o.max_correspondence);
  o.coarse_correspondence = r.getInRange("coarse_correspondence", 0.0, 1.0, o.coarse_correspondence);
  o.coarse_iterations = r.getInt("coarse_iterations", 0, 1000, o.coarse_iterations);
  o.max_iterations = r.getInt("max_iterations", 1, 1000, o.max_iterations);
  o.max_correction_angle =
      r.getInRange("max_correction_angle_deg", 0.0, 180.0, o.max_correction_angle * 180.0 / M_PI) * M_PI / 180.0;
  o.max_correction_translation = r.getInRange("max_correction_translation", 0.0, 1.0, o.max_correction_translation);
  o.min_points = r.getInt("min_points", 3, 10000000, o.min_points);
  o.min_overlap = r.getInRange("min_overlap", 0.0, 1.0, o.min_overlap);
  o.refine_rounds = r.getInt("refine_rounds", 0, 20, o.refine_rounds);
  o.normal_neighbours = r.getInt("normal_neighbours", 5, 100, o.normal_neighbours);
  o.max_range = r.getInRange("max_range", 0.1, 20.0, o.max_range);
  o.max_source_points = r.getInt("max_source_points", 100, 10000000, o.max_source_points);
  o.joint_iterations = r.getInt("joint_iterations", 0, 100, o.joint_iterations);
  o.plane_correspondence = r.getInRange("plane_correspondence", 1e-4, 0.5, o.plane_correspondence);
  o.plane_normal_angle =
      r.getInRange("plane_normal_angle_deg", 0.0, 180.0, o.plane_normal_angle * 180.0 / M_PI) * M_PI / 180.0;
  o.edge_weight = r.getInRange("edge_weight", 0.0, 1000.0, o.edge_weight);
  o.joint_prior = r.getInRange("joint_prior", 0.0, 1.0, o.joint_prior);
  o.joint_symmetric = r.get<bool>("joint_symmetric", o.joint_symmetric);
  o.edge_view_angle = r.getInRange("edge_view_angle_deg", 0.0, 90.0, o.edge_view_angle * 180.0 / M_PI) * M_PI / 180.0;
  o.plane_huber = r.getInRange("plane_huber", 0.0, 0.1, o.plane_huber);
  o.plane_source_points = r.getInt("plane_source_points", 100, 10000000, o.plane_source_points);
  snake_common::validateIn(r, [&] { o.validate(r.path()); });
  return o;
}

Cloud::Ptr finitePoints(const Cloud& cloud) {
  Cloud::Ptr out(new Cloud);
  out->reserve(cloud.size());
  for (const auto& p : cloud)
    if (std::isfinite(p.x) && std::isfinite(p.y) && std::isfinite(p.z)) out->push_back(p);
  return out;
}

Cloud::Ptr averageFrames(const std::vector<Cloud::ConstPtr>& frames) {
  if (frames.empty() || !frames.front()) throw std::invalid_argument("averageFrames: no frames");
  const std::size_t n = frames.front()->size();
  for (const auto& f : frames)
    if (!f || f->size() != n || f->width != frames.front()->width)
      throw std::invalid_argument("averageFrames: the frames differ in size");
  Cloud::Ptr out(new Cloud(*frames.front()));
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const std::size_t need = (frames.size() + 1) / 2;
  for (std::size_t i = 0; i < n; ++i) {
    double s[3] = {0.0, 0.0, 0.0};
    std::size_t k = 0;
    for (const auto& f : frames) {
      const PointT& p = (*f)[i];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      s[0] += p.x;
      s[1] += p.y;
      s[2] += p.z;
      ++k;
    }
    PointT& q = (*out)[i];
    if (k >= need && k > 0) {
      q.x = static_cast<float>(s[0] / static_cast<double>(k));
      q.y = static_cast<float>(s[1] / static_cast<double>(k));
      q.z = static_cast<float>(s[2] / static_cast<double>(k));
    } else {
      q.x = q.y = q.z = nan;
    }
  }
  out->is_dense = false;
  return out;
}

Cloud::Ptr voxelFilter(const Cloud& cloud, double voxel) {
  Cloud::Ptr in = finitePoints(cloud);
  Cloud::Ptr out(new Cloud);
  if (in->empty()) return out;
  pcl::VoxelGrid<PointT> grid;
  grid.setInputCloud(in);
  const float v = static_cast<float>(voxel);
  grid.setLeafSize(v, v, v);
  grid.filter(*out);
  return out;
}

std::pair<double, double> poseDifference(const Eigen::Isometry3d& a, const Eigen::Isometry3d& b) {
  const Eigen::Isometry3d d = a * b.inverse();
  return {(a.translation() - b.translation()).norm(), Eigen::AngleAxisd(d.rotation()).angle()};
}

RegistrationResult registerViews(const std::vector<CapturedView>& views, const RegistrationOptions& o) {
  o.validate();
  RegistrationResult res;
  const std::size_t nv = views.size();
  res.views.resize(nv);
  std::vector<Prepared> prep(nv);
  std::vector<NormalCloud::Ptr> world(nv);
  std::vector<Eigen::Isometry3d> placed_at(nv, Eigen::Isometry3d::Identity());  // pose world[i] was placed at
  const bool gicp = o.method == IcpMethod::kGeneralized;
  const double max_range2 = o.max_range * o.max_range;

  auto t0 = Clock::now();
  // The views are prepared independently of each other: one thread per view (OpenMP; each writes its own slots).
#pragma omp parallel for schedule(dynamic)
  for (std::size_t i = 0; i < nv; ++i) {
    ViewRegistration& vr = res.views[i];
    vr.id = views[i].id;
    vr.pose = views[i].fk_pose;
    if (!views[i].cloud) {
      vr.reason = "no cloud";
      continue;
    }
    Cloud::Ptr fin = finitePoints(*views[i].cloud);
    vr.points = fin->size();
    Cloud::Ptr near(new Cloud);
    near->reserve(fin->size());
    for (const auto& p : *fin)
      if (static_cast<double>(p.x) * p.x + static_cast<double>(p.y) * p.y + static_cast<double>(p.z) * p.z <=
          max_range2)
        near->push_back(p);
    Cloud::Ptr down = voxelFilter(*near, o.voxel_size);
    if (static_cast<int>(down->size()) < o.min_points) {
      vr.reason = "blinded or empty: " + std::to_string(down->size()) + " points after the voxel filter (fewer than " +
                  std::to_string(o.min_points) + ")";
      continue;
    }
    if (o.method == IcpMethod::kGeneralized) {
      prep[i].local.reset(new NormalCloud);
      prep[i].cov = covariancesOf(down, o.normal_neighbours, prep[i].local.get());
    } else {
      prep[i].local = withNormals(down, o.normal_neighbours);
    }
    {
      const std::size_t n = prep[i].local->size();
      const std::size_t stride = std::max<std::size_t>(1, (n + o.max_source_points - 1) / o.max_source_points);
      prep[i].source.reset(new NormalCloud);
      for (std::size_t k = 0; k < n; k += stride) {
        prep[i].source->push_back((*prep[i].local)[k]);
        if (!prep[i].cov.empty()) prep[i].source_cov.push_back(prep[i].cov[k]);
      }
      const std::size_t plane_stride =
          std::max<std::size_t>(1, (n + o.plane_source_points - 1) / o.plane_source_points);
      prep[i].plane_source.reset(new Cloud);
      for (std::size_t k = 0; k < n; k += plane_stride) {
        const auto& q = (*prep[i].local)[k];
        prep[i].plane_source->push_back(PointT(q.x, q.y, q.z));
        prep[i].plane_source_normals.push_back(q.getNormalVector3fMap());
      }
      if (o.joint_iterations > 0) {
        prep[i].local_xyz = xyzOf(*prep[i].local);
        prep[i].local_tree.reset(new pcl::search::KdTree<PointT>);
        prep[i].local_tree->setInputCloud(prep[i].local_xyz);
        prep[i].local_normals.resize(n);
        for (std::size_t k = 0; k < n; ++k) prep[i].local_normals[k] = (*prep[i].local)[k].getNormalVector3fMap();
        if (o.edge_weight > 0.0)
          prep[i].outline = outlineOf(*views[i].cloud, o.max_range, *prep[i].local_xyz, prep[i].local_normals,
                                      *prep[i].local_tree, o.edge_view_angle);
        const std::size_t ne = prep[i].outline.points->size(), most = std::max(1, o.plane_source_points / 2);
        const std::size_t edge_stride = std::max<std::size_t>(1, (ne + most - 1) / most);
        prep[i].outline_source.reset(new Cloud);
        for (std::size_t k = 0; k < ne; k += edge_stride) {
          prep[i].outline_source->push_back((*prep[i].outline.points)[k]);
          prep[i].outline_source_directions.push_back(prep[i].outline.directions[k]);
        }
      }
    }
    vr.points_used = prep[i].local->size();
    prep[i].ok = static_cast<int>(prep[i].local->size()) >= o.min_points;
    if (!prep[i].ok) vr.reason = "too few points with normals: " + std::to_string(prep[i].local->size());
  }
  res.filter_s = seconds(t0);

  t0 = Clock::now();
  std::vector<bool> in_model(nv, false);
  CovariancesPtr model_cov(new Covariances);
  auto modelWithout = [&](std::size_t skip) {
    NormalCloud::Ptr m(new NormalCloud);
    model_cov.reset(new Covariances);
    for (std::size_t j = 0; j < nv; ++j)
      if (in_model[j] && j != skip) {
        *m += *world[j];
        if (gicp) appendRotated(prep[j].cov, placed_at[j], model_cov.get());
      }
    return m;
  };
  auto sourceCov = [&](std::size_t i, const Eigen::Isometry3d& pose) {
    CovariancesPtr c(new Covariances);
    if (gicp) appendRotated(prep[i].source_cov, pose, c.get());
    return c;
  };
  const std::vector<IcpStage> stages = stagesOf(o);
  // Registers view i against @p model from its current pose; judges it; returns whether it is kept.
  auto registerOne = [&](std::size_t i, const NormalCloud::Ptr& model) {
    ViewRegistration& vr = res.views[i];
    Eigen::Isometry3d pose = vr.pose;
    const Target target = makeTarget(*model);
    for (const IcpStage& stage : stages)
      pose = align(placed(*prep[i].source, pose), sourceCov(i, pose), model, target, model_cov, stage, o) * pose;
    ++vr.iterations;
    const auto corr = poseDifference(pose, views[i].fk_pose);
    vr.correction_translation = corr.first;
    vr.correction_angle = corr.second;
    // The overlap of the view's aligned subset (its points evenly strided): as good an estimate as all of them, and
    // this check had cost as much as the ICP itself.
    const auto ov = overlapOf(*placed(*prep[i].source, pose), *target.tree, o.max_correspondence);
    vr.overlap = ov.first;
    vr.fitness_rms = ov.second;
    if (corr.first > o.max_correction_translation || corr.second > o.max_correction_angle) {
      vr.reason = fmt("correction from the FK pose %.1f mm / %.2f deg exceeds the limit", corr.first * 1e3,
                      corr.second * 180.0 / M_PI) +
                  fmt(" (%.0f mm / %.1f deg)", o.max_correction_translation * 1e3, o.max_correction_angle * 180 / M_PI);
      return false;
    }
    if (ov.first < o.min_overlap) {
      vr.reason = fmt("only %.0f %% of its points lie on the model (fewer than %.0f %%)", ov.first * 100.0,
                      o.min_overlap * 100.0);
      return false;
    }
    vr.pose = pose;
    world[i] = placed(*prep[i].local, pose);
    placed_at[i] = pose;
    vr.reason.clear();
    return true;
  };

  for (std::size_t i = 0; i < nv; ++i) {
    if (!prep[i].ok) continue;
    if (res.reference < 0) {
      res.reference = static_cast<int>(i);
      res.views[i].reference = true;
      world[i] = placed(*prep[i].local, res.views[i].pose);
      placed_at[i] = res.views[i].pose;
      in_model[i] = true;
      continue;
    }
    in_model[i] = registerOne(i, modelWithout(i));
  }
  for (int round = 0; round < o.refine_rounds; ++round) {
    for (std::size_t i = 0; i < nv; ++i) {
      if (!in_model[i] || static_cast<int>(i) == res.reference) continue;
      in_model[i] = registerOne(i, modelWithout(i));
    }
  }
  res.register_s = seconds(t0);
  t0 = Clock::now();
  // Joint point-to-plane stage: every kept view against every other, all poses but the reference's free.
  if (o.joint_iterations > 0 && res.reference >= 0) {
    std::vector<PlaneView> pv(nv);
    std::vector<Eigen::Isometry3d> poses(nv, Eigen::Isometry3d::Identity());
    for (std::size_t i = 0; i < nv; ++i) {
      poses[i] = res.views[i].pose;
      if (!in_model[i]) continue;
      pv[i].source = prep[i].plane_source.get();
      pv[i].source_normals = &prep[i].plane_source_normals;
      pv[i].target = PlaneTarget{prep[i].local_xyz.get(), prep[i].local_tree.get(), &prep[i].local_normals};
      pv[i].fixed = static_cast<int>(i) == res.reference;
      if (o.edge_weight > 0.0 && !prep[i].outline.points->empty()) {
        pv[i].edge_source = prep[i].outline_source.get();
        pv[i].edge_normals = &prep[i].outline_source_directions;
        pv[i].edges =
            PlaneTarget{prep[i].outline.points.get(), prep[i].outline.tree.get(), &prep[i].outline.directions};
      }
    }
    PlaneRefineOptions ro;
    ro.distance = o.plane_correspondence;
    ro.iterations = o.joint_iterations;
    ro.huber = o.plane_huber;
    ro.max_normal_angle = o.plane_normal_angle;
    ro.edge_weight = o.edge_weight;
    ro.prior = o.joint_prior;
    ro.symmetric = o.joint_symmetric;
    // The steps shrink by about half each (the correspondences are re-found each step), so what is left after a step
    // under 10 um (+ 0.1 m x 0.1 mrad) is about that much again.
    ro.min_step = 1e-5;
    poses = refineJointPointToPlane(pv, poses, ro, &res.joint_steps);
    for (std::size_t i = 0; i < nv; ++i) {
      if (!in_model[i] || static_cast<int>(i) == res.reference) continue;
      ViewRegistration& vr = res.views[i];
      vr.pose = poses[i];
      const auto corr = poseDifference(vr.pose, views[i].fk_pose);
      vr.correction_translation = corr.first;
      vr.correction_angle = corr.second;
      world[i] = placed(*prep[i].local, vr.pose);
      placed_at[i] = vr.pose;
    }
  }
  // Every kept view's figures against the final model of all the others. With the joint stage the views' own trees
  // serve (a point is on the model within max_correspondence of any other view), and the overlap gate is applied
  // again at the final poses (the first pass judged a view against the views before it only).
  if (o.joint_iterations > 0 && res.reference >= 0) {
    std::vector<int> idx(1);
    std::vector<float> d2(1);
    const double max2 = o.max_correspondence * o.max_correspondence;
    for (std::size_t i = 0; i < nv; ++i) {
      if (!in_model[i]) continue;
      std::size_t on = 0, others = 0;
      double sum = 0.0;
      for (const auto& p : *prep[i].source) {
        const Eigen::Vector3d w = placed_at[i] * p.getVector3fMap().cast<double>();
        double best = std::numeric_limits<double>::infinity();
        for (std::size_t j = 0; j < nv; ++j) {
          if (j == i || !in_model[j]) continue;
          const Eigen::Vector3d q = placed_at[j].inverse() * w;
          const PointT pq(static_cast<float>(q.x()), static_cast<float>(q.y()), static_cast<float>(q.z()));
          if (prep[j].local_tree->nearestKSearch(pq, 1, idx, d2) > 0) best = std::min(best, static_cast<double>(d2[0]));
        }
        if (best <= max2) ++on, sum += best;
        ++others;
      }
      ViewRegistration& vr = res.views[i];
      vr.overlap = others ? static_cast<double>(on) / static_cast<double>(others) : 0.0;
      vr.fitness_rms = on ? std::sqrt(sum / static_cast<double>(on)) : 0.0;
      if (static_cast<int>(i) != res.reference && vr.overlap < o.min_overlap) {
        vr.reason = fmt("only %.0f %% of its points lie on the model (fewer than %.0f %%)", vr.overlap * 100.0,
                        o.min_overlap * 100.0);
        in_model[i] = false;
      }
    }
  } else if (res.reference >= 0) {
    // The reference's own figures against the final model.
    const std::size_t r = static_cast<std::size_t>(res.reference);
    NormalCloud::Ptr m = modelWithout(r);
    if (!m->empty()) {
      const Target target = makeTarget(*m);
      const auto ov = overlapOf(*placed(*prep[r].source, placed_at[r]), *target.tree, o.max_correspondence);
      res.views[r].overlap = ov.first;
      res.views[r].fitness_rms = ov.second;
    } else {
      res.views[r].overlap = 1.0;
    }
  }
  res.joint_s = seconds(t0);

  t0 = Clock::now();
  Cloud all;
  double fit2 = 0.0;
  for (std::size_t i = 0; i < nv; ++i) {
    res.views[i].used = in_model[i];
    if (!in_model[i]) {
      res.views[i].pose = views[i].fk_pose;
      continue;
    }
    ++res.views_used;
    fit2 += res.views[i].fitness_rms * res.views[i].fitness_rms;
    Cloud::Ptr fin = finitePoints(*views[i].cloud);
    Cloud placed_full;
    pcl::transformPointCloud(*fin, placed_full, res.views[i].pose.matrix().cast<float>());
    all += placed_full;
  }
  res.merged = voxelFilter(all, o.voxel_size);
  res.fitness_rms = res.views_used ? std::sqrt(fit2 / res.views_used) : 0.0;
  res.merge_s = seconds(t0);
  return res;
}

}  // namespace snake_vision
