#include "snake_vision/pose_tracker.h"

#include "snake_vision/plane_refine.h"

#include <pcl/common/transforms.h>
#include <pcl/features/normal_3d.h>
#include <pcl/registration/gicp.h>
#include <pcl/search/kdtree.h>

#include <Eigen/Eigenvalues>

#include <chrono>
#include <cmath>
#include <cstdio>

namespace snake_vision {

namespace {

using snake_common::require;
using Gicp = pcl::GeneralizedIterativeClosestPoint<PointT, PointT>;
using Clock = std::chrono::steady_clock;

std::string key(const std::string& prefix, const std::string& k) { return prefix.empty() ? k : prefix + "." + k; }

std::string fmt(const char* f, double a, double b = 0.0, double c = 0.0, double d = 0.0) {
  char buf[200];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

constexpr double kDeg = 180.0 / M_PI;

}  // namespace

std::string toString(TrackStatus s) {
  switch (s) {
    case TrackStatus::kOk: return "ok";
    case TrackStatus::kNoModel: return "no_model";
    case TrackStatus::kTooFewPoints: return "too_few_points";
    case TrackStatus::kJump: return "jump";
    case TrackStatus::kPoorOverlap: return "poor_overlap";
    case TrackStatus::kPoorFit: return "poor_fit";
    case TrackStatus::kOffRegion: return "off_region";
    case TrackStatus::kDegenerate: return "degenerate";
  }
  return "?";
}

void TrackerOptions::validate(const std::string& p) const {
  require(snake_common::finiteIn(voxel_size, 1e-4, 0.1), key(p, "voxel_size"), "must be in [0.0001, 0.1] m");
  require(snake_common::finiteIn(max_correspondence, 1e-4, 0.5), key(p, "max_correspondence"),
          "must be in [0.0001, 0.5] m");
  require(coarse_correspondence == 0.0 || snake_common::finiteIn(coarse_correspondence, max_correspondence, 1.0),
          key(p, "coarse_correspondence"), "must be 0 (no coarse stage) or in [max_correspondence, 1] m");
  require(coarse_iterations >= 0 && coarse_iterations <= 1000, key(p, "coarse_iterations"), "must be in [0, 1000]");
  require(max_iterations >= 1 && max_iterations <= 1000, key(p, "max_iterations"), "must be in [1, 1000]");
  require(pixel_stride >= 1 && pixel_stride <= 32, key(p, "pixel_stride"), "must be in [1, 32]");
  require(refine_iterations >= 0 && refine_iterations <= 100, key(p, "refine_iterations"), "must be in [0, 100]");
  require(snake_common::finiteIn(min_range, 0.0, 10.0), key(p, "min_range"), "must be in [0, 10] m");
  require(snake_common::finiteIn(max_range, min_range, 20.0) && max_range > min_range, key(p, "max_range"),
          "must be in (min_range, 20] m");
  require(min_points >= 10 && min_points <= 10000000, key(p, "min_points"), "must be in [10, 1e7]");
  require(max_source_points >= min_points && max_source_points <= 10000000, key(p, "max_source_points"),
          "must be in [min_points, 1e7]");
  require(normal_neighbours >= 5 && normal_neighbours <= 100, key(p, "normal_neighbours"), "must be in [5, 100]");
  require(snake_common::finiteIn(max_jump_angle, 0.0, M_PI), key(p, "max_jump_angle_deg"), "must be in [0, 180] deg");
  require(snake_common::finiteIn(max_jump_translation, 0.0, 1.0), key(p, "max_jump_translation"),
          "must be in [0, 1] m");
  require(snake_common::finiteIn(min_overlap, 0.0, 1.0), key(p, "min_overlap"), "must be in [0, 1]");
  require(snake_common::finiteIn(max_fitness_rms, 1e-5, 0.1), key(p, "max_fitness_rms"), "must be in [1e-5, 0.1] m");
  require(snake_common::finiteIn(min_region_fraction, 0.0, 1.0), key(p, "min_region_fraction"), "must be in [0, 1]");
  require(snake_common::finiteIn(min_constraint, 0.0, 1.0), key(p, "min_constraint"), "must be in [0, 1]");
}

TrackerOptions loadTrackerOptions(const snake_common::OptionsReader& r) {
  TrackerOptions o;
  o.voxel_size = r.getInRange("voxel_size", 1e-4, 0.1, o.voxel_size);
  o.max_correspondence = r.getInRange("max_correspondence", 1e-4, 0.5, o.max_correspondence);
  o.coarse_correspondence = r.getInRange("coarse_correspondence", 0.0, 1.0, o.coarse_correspondence);
  o.coarse_iterations = r.getInt("coarse_iterations", 0, 1000, o.coarse_iterations);
  o.max_iterations = r.getInt("max_iterations", 1, 1000, o.max_iterations);
  o.pixel_stride = r.getInt("pixel_stride", 1, 32, o.pixel_stride);
  o.refine_iterations = r.getInt("refine_iterations", 0, 100, o.refine_iterations);
  o.min_range = r.getInRange("min_range", 0.0, 10.0, o.min_range);
  o.max_range = r.getInRange("max_range", 0.0, 20.0, o.max_range);
  o.min_points = r.getInt("min_points", 10, 10000000, o.min_points);
  o.max_source_points = r.getInt("max_source_points", 10, 10000000, o.max_source_points);
  o.normal_neighbours = r.getInt("normal_neighbours", 5, 100, o.normal_neighbours);
  o.max_jump_angle = r.getInRange("max_jump_angle_deg", 0.0, 180.0, o.max_jump_angle * kDeg) / kDeg;
  o.max_jump_translation = r.getInRange("max_jump_translation", 0.0, 1.0, o.max_jump_translation);
  o.min_overlap = r.getInRange("min_overlap", 0.0, 1.0, o.min_overlap);
  o.max_fitness_rms = r.getInRange("max_fitness_rms", 1e-5, 0.1, o.max_fitness_rms);
  o.min_region_fraction = r.getInRange("min_region_fraction", 0.0, 1.0, o.min_region_fraction);
  o.min_constraint = r.getInRange("min_constraint", 0.0, 1.0, o.min_constraint);
  snake_common::validateIn(r, [&] { o.validate(r.path()); });
  return o;
}

/** The model: voxelled points, their k-d tree and normals, and a GICP whose target (and its covariances) is set. */
struct PoseTracker::Model {
  Cloud::Ptr points;
  pcl::search::KdTree<PointT>::Ptr tree;
  std::vector<Eigen::Vector3f> normals;
  Gicp gicp;
};

PoseTracker::PoseTracker(const TrackerOptions& options) : options_(options) { options_.validate(); }

PoseTracker::~PoseTracker() = default;

std::size_t PoseTracker::setModel(const Cloud& model_world) {
  auto m = std::make_unique<Model>();
  m->points = voxelFilter(model_world, options_.voxel_size);
  if (m->points->size() < static_cast<std::size_t>(options_.normal_neighbours)) {
    model_.reset();
    return m->points->size();
  }
  m->tree.reset(new pcl::search::KdTree<PointT>);
  m->tree->setInputCloud(m->points);
  pcl::NormalEstimation<PointT, pcl::Normal> ne;
  ne.setInputCloud(m->points);
  ne.setSearchMethod(m->tree);
  ne.setKSearch(options_.normal_neighbours);
  pcl::PointCloud<pcl::Normal> normals;
  ne.compute(normals);
  m->normals.resize(normals.size());
  for (std::size_t i = 0; i < normals.size(); ++i) {
    Eigen::Vector3f n(normals[i].normal_x, normals[i].normal_y, normals[i].normal_z);
    m->normals[i] = n.allFinite() ? n : Eigen::Vector3f::Zero();
  }
  m->gicp.setInputTarget(m->points);
  m->gicp.setSearchMethodTarget(m->tree, true);
  m->gicp.setCorrespondenceRandomness(options_.normal_neighbours);
  // Stops when no entry of the transform moves by more than these in one iteration: 1 um, 1e-6 rad.
  m->gicp.setTransformationEpsilon(1e-6);
  m->gicp.setRotationEpsilon(1e-6);
  const std::size_t n = m->points->size();
  model_ = std::move(m);
  return n;
}

bool PoseTracker::hasModel() const { return static_cast<bool>(model_); }

std::size_t PoseTracker::modelPoints() const { return model_ ? model_->points->size() : 0; }

TrackResult PoseTracker::track(const Cloud& live, const Eigen::Isometry3d& prediction,
                               const TrackRegion& region) const {
  const auto t0 = Clock::now();
  const TrackerOptions& o = options_;
  TrackResult r;
  r.pose = prediction;
  auto done = [&](TrackStatus s, std::string why) {
    r.status = s;
    r.message = std::move(why);
    r.time_s = std::chrono::duration<double>(Clock::now() - t0).count();
    return r;
  };
  if (!model_) return done(TrackStatus::kNoModel, "no part model");

  // Working range, voxel filter, stride.
  Cloud near;
  near.reserve(live.size());
  const double lo2 = o.min_range * o.min_range, hi2 = o.max_range * o.max_range;
  const bool organised = live.height > 1 && live.width * live.height == live.size();
  const std::size_t step = organised ? static_cast<std::size_t>(o.pixel_stride) : 1;
  const std::size_t rows = organised ? live.height : 1, cols = organised ? live.width : live.size();
  for (std::size_t row = 0; row < rows; row += step) {
    for (std::size_t col = 0; col < cols; col += step) {
      const PointT& p = live[row * cols + col];
      if (!std::isfinite(p.x) || !std::isfinite(p.y) || !std::isfinite(p.z)) continue;
      const double d2 =
          static_cast<double>(p.x) * p.x + static_cast<double>(p.y) * p.y + static_cast<double>(p.z) * p.z;
      if (d2 >= lo2 && d2 <= hi2) near.push_back(p);
    }
  }
  Cloud::Ptr down = voxelFilter(near, o.voxel_size);
  r.points = down->size();
  if (static_cast<int>(down->size()) < o.min_points)
    return done(TrackStatus::kTooFewPoints,
                std::to_string(down->size()) + " live points in [" + fmt("%.2f, %.2f", o.min_range, o.max_range) +
                    "] m after the voxel filter (fewer than " + std::to_string(o.min_points) + ")");
  Cloud::Ptr source(new Cloud);
  const std::size_t stride = std::max<std::size_t>(
      1, (down->size() + o.max_source_points - 1) / static_cast<std::size_t>(o.max_source_points));
  for (std::size_t k = 0; k < down->size(); k += stride) source->push_back((*down)[k]);

  // GICP from the prediction: the source placed there (its covariances computed in the model's frame), coarse,
  // then fine; the correction found is applied to the prediction.
  Cloud::Ptr placed(new Cloud);
  pcl::transformPointCloud(*source, *placed, prediction.matrix().cast<float>());
  Gicp& icp = model_->gicp;
  icp.setInputSource(placed);
  Eigen::Matrix4f guess = Eigen::Matrix4f::Identity();
  Cloud aligned;
  if (o.coarse_correspondence > 0.0 && o.coarse_iterations > 0) {
    icp.setMaxCorrespondenceDistance(o.coarse_correspondence);
    icp.setMaximumIterations(o.coarse_iterations);
    icp.align(aligned, guess);
    guess = icp.getFinalTransformation();
  }
  icp.setMaxCorrespondenceDistance(o.max_correspondence);
  icp.setMaximumIterations(o.max_iterations);
  icp.align(aligned, guess);
  Eigen::Isometry3d correction(icp.getFinalTransformation().cast<double>());
  Eigen::Isometry3d pose = correction * prediction;
  pose.linear() = Eigen::Quaterniond(pose.rotation()).normalized().toRotationMatrix();
  // Point-to-plane Gauss-Newton on the model's normals: PCL's GICP leaves the turn about a near-flat part's normal
  // where it started (measured: the whole 1.2 deg of a synthetic offset), the linearised plane distance does not.
  if (o.refine_iterations > 0) {
    PlaneRefineOptions ro;
    ro.distance = o.max_correspondence;
    ro.iterations = o.refine_iterations;
    pose =
        refinePointToPlane(*source, pose, PlaneTarget{model_->points.get(), model_->tree.get(), &model_->normals}, ro);
  }
  if (!pose.matrix().allFinite()) return done(TrackStatus::kPoorFit, "GICP diverged (non-finite pose)");
  r.pose = pose;
  const auto jump = poseDifference(pose, prediction);
  r.jump_translation = jump.first;
  r.jump_angle = jump.second;

  // Overlap, fitness, region, information (point-to-plane, model normals, rotation about the camera).
  Cloud world;
  pcl::transformPointCloud(*down, world, pose.matrix().cast<float>());
  const Eigen::Vector3d cam = pose.translation();
  std::vector<int> idx(1);
  std::vector<float> d2(1);
  const double max2 = o.max_correspondence * o.max_correspondence;
  const double region2 = region.radius * region.radius;
  std::size_t on = 0, inside = 0;
  double sum2 = 0.0;
  Eigen::Matrix<double, 6, 6> h = Eigen::Matrix<double, 6, 6>::Zero();
  for (const auto& p : world) {
    const Eigen::Vector3d q = p.getVector3fMap().cast<double>();
    if (region.radius > 0.0 && (q - region.centre).squaredNorm() <= region2) ++inside;
    if (model_->tree->nearestKSearch(p, 1, idx, d2) < 1 || d2[0] > max2) continue;
    ++on;
    const std::size_t k = static_cast<std::size_t>(idx[0]);
    const Eigen::Vector3d n = model_->normals[k].cast<double>();
    if (n.squaredNorm() < 0.5) {
      sum2 += d2[0];
      continue;
    }
    const double dist = n.dot(q - (*model_->points)[k].getVector3fMap().cast<double>());
    sum2 += dist * dist;
    Eigen::Matrix<double, 6, 1> j;
    j.head<3>() = n;
    j.tail<3>() = (q - cam).cross(n);
    h += j * j.transpose();
  }
  const double total = static_cast<double>(world.size());
  r.overlap = on / total;
  r.fitness_rms = on ? std::sqrt(sum2 / static_cast<double>(on)) : 0.0;
  r.region_fraction = region.radius > 0.0 ? inside / total : 1.0;
  if (on > 0) {
    Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> es(h.topLeftCorner<3, 3>() / static_cast<double>(on));
    r.constraint = std::max(0.0, es.eigenvalues()(0));
    const double sigma2 = std::max(r.fitness_rms * r.fitness_rms, 1e-10);
    Eigen::Matrix<double, 6, 6> reg = h + 1e-9 * Eigen::Matrix<double, 6, 6>::Identity();
    r.covariance = sigma2 * reg.inverse();
  }

  if (jump.first > o.max_jump_translation || jump.second > o.max_jump_angle)
    return done(TrackStatus::kJump,
                fmt("%.1f mm / %.2f deg from the prediction (limit %.0f mm / %.1f deg)", jump.first * 1e3,
                    jump.second * kDeg, o.max_jump_translation * 1e3, o.max_jump_angle * kDeg));
  if (r.overlap < o.min_overlap)
    return done(TrackStatus::kPoorOverlap, fmt("only %.0f %% of the live points lie on the model (at least %.0f %%)",
                                               r.overlap * 100.0, o.min_overlap * 100.0));
  if (r.fitness_rms > o.max_fitness_rms)
    return done(TrackStatus::kPoorFit,
                fmt("fitness RMS %.2f mm (at most %.2f mm)", r.fitness_rms * 1e3, o.max_fitness_rms * 1e3));
  if (region.radius > 0.0 && r.region_fraction < o.min_region_fraction)
    return done(TrackStatus::kOffRegion,
                fmt("only %.0f %% of the view lies within %.0f mm of the region (at least %.0f %%)",
                    r.region_fraction * 100.0, region.radius * 1e3, o.min_region_fraction * 100.0));
  if (o.min_constraint > 0.0 && r.constraint < o.min_constraint)
    return done(TrackStatus::kDegenerate, fmt("the view constrains the position too little (%.4f, at least %.4f): "
                                              "one plane",
                                              r.constraint, o.min_constraint));
  return done(TrackStatus::kOk, "");
}

}  // namespace snake_vision
