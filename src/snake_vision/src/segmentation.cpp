#include "snake_vision/segmentation.h"

#include <pcl/ModelCoefficients.h>
#include <pcl/filters/extract_indices.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>
#include <pcl/segmentation/sac_segmentation.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

namespace snake_vision {

namespace {
using snake_common::require;
std::string key(const std::string& prefix, const std::string& k) { return prefix.empty() ? k : prefix + "." + k; }
}  // namespace

void SegmentationOptions::validate(const std::string& prefix) const {
  require(snake_common::finiteIn(plane_distance, 1e-4, 0.1), key(prefix, "plane_distance"),
          "must be in [0.0001, 0.1] m");
  require(snake_common::finiteIn(plane_angle, 0.0, M_PI / 2), key(prefix, "plane_angle_deg"), "must be in [0, 90] deg");
  require(max_planes >= 0 && max_planes <= 10, key(prefix, "max_planes"), "must be in [0, 10]");
  require(snake_common::finiteIn(min_plane_points, 0.0, 1.0), key(prefix, "min_plane_points"), "must be in [0, 1]");
  require(snake_common::finiteIn(cluster_tolerance, 1e-4, 0.5), key(prefix, "cluster_tolerance"),
          "must be in [0.0001, 0.5] m");
  require(min_cluster_points >= 1, key(prefix, "min_cluster_points"), "must be at least 1");
  require(up.allFinite() && up.norm() > 0.5, key(prefix, "up"), "must be a finite, non-zero vector");
  require(snake_common::finiteIn(floor_clearance, 0.0, 10.0), key(prefix, "floor_clearance"), "must be in [0, 10] m");
}

SegmentationOptions loadSegmentationOptions(const snake_common::OptionsReader& r) {
  SegmentationOptions o;
  o.plane_distance = r.getInRange("plane_distance", 1e-4, 0.1, o.plane_distance);
  o.plane_angle = r.getInRange("plane_angle_deg", 0.0, 90.0, o.plane_angle * 180.0 / M_PI) * M_PI / 180.0;
  o.max_planes = r.getInt("max_planes", 0, 10, o.max_planes);
  o.min_plane_points = r.getInRange("min_plane_points", 0.0, 1.0, o.min_plane_points);
  o.cluster_tolerance = r.getInRange("cluster_tolerance", 1e-4, 0.5, o.cluster_tolerance);
  o.min_cluster_points = r.getInt("min_cluster_points", 1, 10000000, o.min_cluster_points);
  o.floor_clearance = r.getInRange("floor_clearance", 0.0, 10.0, o.floor_clearance);
  if (r.has("up")) {
    const std::vector<double> u = r.getFiniteList("up", 3);
    o.up = Eigen::Vector3d(u[0], u[1], u[2]);
  }
  snake_common::validateIn(r, [&] { o.validate(r.path()); });
  return o;
}

SegmentationResult segmentPart(const Cloud& cloud, const CropBox& box, const SegmentationOptions& o) {
  o.validate();
  const auto t0 = std::chrono::steady_clock::now();
  SegmentationResult res;
  res.input = cloud.size();
  const Eigen::Isometry3d inv = box.pose.inverse();
  Cloud::Ptr crop(new Cloud);
  crop->reserve(cloud.size());
  for (const auto& p : cloud) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
    const Eigen::Vector3d l = inv * Eigen::Vector3d(p.x, p.y, p.z);
    if ((l.cwiseAbs() - box.half_extents).maxCoeff() <= 0.0) crop->push_back(p);
  }
  res.cropped = crop->size();
  if (crop->empty()) throw std::runtime_error("segmentation: no point inside the region's box");

  // Floor planes: RANSAC restricted to planes whose normal is within plane_angle of up.
  const Eigen::Vector3f up = o.up.normalized().cast<float>();
  for (int k = 0; k < o.max_planes && crop->size() >= 3; ++k) {
    pcl::SACSegmentation<PointT> seg;
    seg.setOptimizeCoefficients(true);
    seg.setModelType(pcl::SACMODEL_PERPENDICULAR_PLANE);
    seg.setMethodType(pcl::SAC_RANSAC);
    seg.setAxis(up);
    seg.setEpsAngle(o.plane_angle);
    seg.setDistanceThreshold(o.plane_distance);
    seg.setMaxIterations(200);
    seg.setInputCloud(crop);
    pcl::PointIndices::Ptr inliers(new pcl::PointIndices);
    pcl::ModelCoefficients coeff;
    seg.segment(*inliers, coeff);
    if (inliers->indices.empty() ||
        static_cast<double>(inliers->indices.size()) < o.min_plane_points * static_cast<double>(res.cropped))
      break;
    // A floor lies below the region's centre: a horizontal plane through the part (the top of a pipe) is not one.
    {
      const Eigen::Vector3f nrm(coeff.values[0], coeff.values[1], coeff.values[2]);
      const Eigen::Vector3f c = box.pose.translation().cast<float>();
      // Height of the centre above the plane, along up.
      const float h = (nrm.dot(c) + coeff.values[3]) / nrm.norm() * (nrm.dot(up) >= 0 ? 1.0f : -1.0f);
      if (h < static_cast<float>(o.floor_clearance)) break;
    }
    char buf[200];
    std::snprintf(buf, sizeof buf, "floor plane (%.3f %.3f %.3f, %.3f): %zu points", coeff.values[0], coeff.values[1],
                  coeff.values[2], coeff.values[3], inliers->indices.size());
    res.removed.emplace_back(buf);
    res.plane_points += inliers->indices.size();
    pcl::ExtractIndices<PointT> ex;
    ex.setInputCloud(crop);
    ex.setIndices(inliers);
    ex.setNegative(true);
    Cloud::Ptr rest(new Cloud);
    ex.filter(*rest);
    crop = rest;
  }
  if (crop->empty()) throw std::runtime_error("segmentation: nothing is left once the floor is removed");

  pcl::search::KdTree<PointT>::Ptr tree(new pcl::search::KdTree<PointT>);
  tree->setInputCloud(crop);
  std::vector<pcl::PointIndices> clusters;
  pcl::EuclideanClusterExtraction<PointT> ec;
  ec.setClusterTolerance(o.cluster_tolerance);
  ec.setMinClusterSize(o.min_cluster_points);
  ec.setMaxClusterSize(std::numeric_limits<int>::max());
  ec.setSearchMethod(tree);
  ec.setInputCloud(crop);
  ec.extract(clusters);
  res.clusters = static_cast<int>(clusters.size());
  if (clusters.empty())
    throw std::runtime_error("segmentation: no cluster of at least " + std::to_string(o.min_cluster_points) +
                             " points in the region");
  // The cluster with the point nearest the box's centre.
  const Eigen::Vector3f c = box.pose.translation().cast<float>();
  std::size_t best = 0;
  float best_d = std::numeric_limits<float>::max();
  for (std::size_t k = 0; k < clusters.size(); ++k)
    for (int i : clusters[k].indices) {
      const float d = ((*crop)[static_cast<std::size_t>(i)].getVector3fMap() - c).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
  res.part.reset(new Cloud);
  for (std::size_t k = 0; k < clusters.size(); ++k) {
    if (k == best) {
      for (int i : clusters[k].indices) res.part->push_back((*crop)[static_cast<std::size_t>(i)]);
      continue;
    }
    Eigen::Vector3f m = Eigen::Vector3f::Zero();
    for (int i : clusters[k].indices) m += (*crop)[static_cast<std::size_t>(i)].getVector3fMap();
    m /= static_cast<float>(clusters[k].indices.size());
    char buf[160];
    std::snprintf(buf, sizeof buf, "cluster of %zu points at (%.3f %.3f %.3f)", clusters[k].indices.size(), m.x(),
                  m.y(), m.z());
    res.removed.emplace_back(buf);
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

}  // namespace snake_vision
