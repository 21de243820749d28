/**
 * @file world_model.cpp
 * @brief OctoMap-backed world model (the only file that includes octomap besides collision_checker.cpp).
 */
#include "snake_motion_planning/world_model.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <fstream>

namespace snake_motion_planning {

namespace {
void check(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw WorldModelError("WorldModelOptions." + field + " " + what);
}
}  // namespace

double distanceToAxis(const LinkSegment& link, const Eigen::Vector3d& p) {
  const Eigen::Vector3d d = link.end - link.start;
  const double len2 = d.squaredNorm();
  double t = len2 > 0.0 ? (p - link.start).dot(d) / len2 : 0.0;
  t = std::clamp(t, 0.0, 1.0);
  return (link.start + t * d - p).norm();
}

void WorldModelOptions::validate() const {
  check(std::isfinite(resolution) && resolution >= 0.001 && resolution <= 0.5, "resolution",
        "must be in [0.001, 0.5] m");
  check(std::isfinite(max_range), "max_range", "must be finite");
  check(std::isfinite(hit_probability) && hit_probability > 0.5 && hit_probability < 1.0, "hit_probability",
        "must be in (0.5, 1)");
  check(std::isfinite(miss_probability) && miss_probability > 0.0 && miss_probability < 0.5, "miss_probability",
        "must be in (0, 0.5)");
  check(std::isfinite(occupancy_threshold) && occupancy_threshold > 0.0 && occupancy_threshold < 1.0,
        "occupancy_threshold", "must be in (0, 1)");
  check(std::isfinite(clamping_min) && clamping_min > 0.0 && clamping_min < occupancy_threshold, "clamping_min",
        "must be in (0, occupancy_threshold)");
  check(std::isfinite(clamping_max) && clamping_max > occupancy_threshold && clamping_max < 1.0, "clamping_max",
        "must be in (occupancy_threshold, 1)");
  check(std::isfinite(self_filter_margin) && self_filter_margin >= 0.0, "self_filter_margin", "must be >= 0");
}

WorldModel::WorldModel(const WorldModelOptions& options) : options_(options) {
  options_.validate();
  tree_ = std::make_unique<octomap::OcTree>(options_.resolution);
  configure();
}

WorldModel::~WorldModel() = default;

void WorldModel::configure() {
  tree_->setProbHit(options_.hit_probability);
  tree_->setProbMiss(options_.miss_probability);
  tree_->setOccupancyThres(options_.occupancy_threshold);
  tree_->setClampingThresMin(options_.clamping_min);
  tree_->setClampingThresMax(options_.clamping_max);
}

std::vector<Eigen::Vector3d> WorldModel::filterSelf(const std::vector<Eigen::Vector3d>& points,
                                                    const std::vector<LinkSegment>& links, InsertStats* stats) const {
  InsertStats s;
  s.points_in = points.size();
  std::vector<Eigen::Vector3d> kept;
  kept.reserve(points.size());
  // Bounding box of the links (inflated) rejects most points with four comparisons.
  Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  Eigen::Vector3d hi = -lo;
  for (const LinkSegment& l : links) {
    const double r = l.radius + options_.self_filter_margin;
    lo = lo.cwiseMin(l.start.cwiseMin(l.end) - Eigen::Vector3d::Constant(r));
    hi = hi.cwiseMax(l.start.cwiseMax(l.end) + Eigen::Vector3d::Constant(r));
  }
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) {
      ++s.points_non_finite;
      continue;
    }
    bool self = false;
    if ((p.array() >= lo.array()).all() && (p.array() <= hi.array()).all()) {
      for (const LinkSegment& l : links) {
        if (distanceToAxis(l, p) <= l.radius + options_.self_filter_margin) {
          self = true;
          break;
        }
      }
    }
    if (self) {
      ++s.points_self;
      continue;
    }
    kept.push_back(p);
  }
  if (stats != nullptr) *stats = s;
  return kept;
}

InsertStats WorldModel::insertPointCloud(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& origin,
                                         const std::vector<LinkSegment>& links) {
  if (!origin.allFinite()) throw WorldModelError("insertPointCloud: the sensor origin is not finite");
  InsertStats stats;
  const std::vector<Eigen::Vector3d> kept = filterSelf(points, links, &stats);
  octomap::Pointcloud cloud;
  cloud.reserve(kept.size());
  for (const Eigen::Vector3d& p : kept) {
    cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
  }
  const octomap::point3d o(static_cast<float>(origin.x()), static_cast<float>(origin.y()),
                           static_cast<float>(origin.z()));
  // discretize = true: one ray per end cell (a dense cloud inserts in a fraction of the time).
  tree_->insertPointCloud(cloud, o, options_.max_range > 0.0 ? options_.max_range : -1.0, false, true);
  stats.points_inserted = kept.size();
  ++revision_;
  return stats;
}

void WorldModel::clear() {
  tree_->clear();
  ++revision_;
}

void WorldModel::save(const std::string& path) const {
  std::ofstream out(path, std::ios::binary);
  if (!out || !tree_->writeBinaryConst(out) || !out.good()) throw WorldModelError("cannot write '" + path + "'");
}

void WorldModel::load(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw WorldModelError("cannot read '" + path + "'");
  auto tree = std::make_unique<octomap::OcTree>(options_.resolution);
  if (!tree->readBinary(in)) throw WorldModelError("'" + path + "' is not an OctoMap binary (.bt) file");
  if (std::fabs(tree->getResolution() - options_.resolution) > 1e-9) {
    throw WorldModelError("'" + path + "' has resolution " + std::to_string(tree->getResolution()) +
                          " m, the world model " + std::to_string(options_.resolution) + " m");
  }
  tree_ = std::move(tree);
  configure();
  ++revision_;
}

std::vector<Eigen::Vector3d> WorldModel::occupiedCellCentres() const {
  std::vector<Eigen::Vector3d> out;
  const double res = tree_->getResolution();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    // A pruned leaf (eight equal children merged) stands for (size / resolution)^3 cells: list each.
    const int n = std::max(1, static_cast<int>(std::lround(it.getSize() / res)));
    const Eigen::Vector3d corner(it.getX() - 0.5 * it.getSize(), it.getY() - 0.5 * it.getSize(),
                                 it.getZ() - 0.5 * it.getSize());
    for (int i = 0; i < n; ++i) {
      for (int j = 0; j < n; ++j) {
        for (int k = 0; k < n; ++k) out.push_back(corner + res * Eigen::Vector3d(i + 0.5, j + 0.5, k + 0.5));
      }
    }
  }
  return out;
}

std::size_t WorldModel::occupiedCount() const {
  std::size_t n = 0;
  const double res = tree_->getResolution();
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) continue;
    const std::size_t side = static_cast<std::size_t>(std::max(1L, std::lround(it.getSize() / res)));
    n += side * side * side;
  }
  return n;
}

bool WorldModel::isOccupied(const Eigen::Vector3d& p) const {
  const octomap::OcTreeNode* n = tree_->search(p.x(), p.y(), p.z());
  return n != nullptr && tree_->isNodeOccupied(n);
}

std::shared_ptr<const octomap::OcTree> WorldModel::snapshot() const {
  return std::make_shared<const octomap::OcTree>(*tree_);
}

}  // namespace snake_motion_planning
