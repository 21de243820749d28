/**
 * @file collision_checker.cpp
 * @brief FCL queries of the arm's link cylinders against an fcl::OcTree over the OctoMap.
 */
#include "snake_motion_planning/collision_checker.h"

#include <fcl/fcl.h>
#include <fcl/geometry/octree/octree.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "snake_kinematics/kinematics.h"

namespace snake_motion_planning {

using snake_kinematics::ArmModel;
using snake_kinematics::DofVector;

void CollisionOptions::validate() const {
  if (!(std::isfinite(margin) && margin >= 0.0 && margin <= 0.1)) {
    throw WorldModelError("CollisionOptions.margin must be in [0, 0.1] m");
  }
  if (!(std::isfinite(tool_length) && tool_length >= 0.0 && tool_length <= 0.5)) {
    throw WorldModelError("CollisionOptions.tool_length must be in [0, 0.5] m");
  }
}

std::vector<LinkSegment> armLinkSegments(const ArmModel& model, const Eigen::Isometry3d& mount, const DofVector& x,
                                         double tool_length) {
  snake_kinematics::LinkFrames frames;
  snake_kinematics::linkFrames(model, x, &frames);
  const double r = 0.5 * model.link_diameter;
  std::vector<LinkSegment> out;
  out.reserve(snake_kinematics::kNumFrames);
  Eigen::Vector3d prev = mount * frames[0].translation();
  for (int i = 1; i < snake_kinematics::kNumFrames; ++i) {
    const Eigen::Vector3d p = mount * frames[i].translation();
    if ((p - prev).norm() < 1e-6) continue;  // joint 1 sits on the base origin
    out.push_back({prev, p, r});
    prev = p;
  }
  if (tool_length > 0.0) {
    const Eigen::Isometry3d tool = mount * frames[snake_kinematics::kToolFrameIndex];
    out.push_back({tool.translation(), tool * Eigen::Vector3d(tool_length, 0.0, 0.0), r});
  }
  return out;
}

struct CollisionChecker::Impl {
  std::shared_ptr<const octomap::OcTree> octree;
  std::unique_ptr<fcl::CollisionObjectd> tree_object;
  bool empty = true;

  /// Cylinder of a link as an FCL object (FCL's cylinder is centred on its origin along z), grown by @p extra in
  /// radius and at both ends: a superset of every point within @p extra of the link.
  static fcl::CollisionObjectd cylinder(const LinkSegment& link, double extra,
                                        std::shared_ptr<fcl::Cylinderd>* holder) {
    const Eigen::Vector3d axis = link.end - link.start;
    const double len = std::max(axis.norm(), 1e-6);
    *holder = std::make_shared<fcl::Cylinderd>(link.radius + extra, len + 2.0 * extra);
    Eigen::Isometry3d tf = Eigen::Isometry3d::Identity();
    tf.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis / len).toRotationMatrix();
    tf.translation() = 0.5 * (link.start + link.end);
    return fcl::CollisionObjectd(*holder, tf);
  }

  bool collide(const fcl::CollisionObjectd& obj) const {
    if (empty) return false;
    fcl::CollisionRequestd req;
    fcl::CollisionResultd res;
    fcl::collide(tree_object.get(), &obj, req, res);
    return res.isCollision();
  }

  double distance(const fcl::CollisionObjectd& obj) const {
    if (empty) return std::numeric_limits<double>::infinity();
    if (collide(obj)) return 0.0;
    fcl::DistanceRequestd req;
    fcl::DistanceResultd res;
    fcl::distance(tree_object.get(), &obj, req, res);
    return std::max(0.0, res.min_distance);
  }
};

CollisionChecker::CollisionChecker(std::shared_ptr<const octomap::OcTree> tree, const CollisionOptions& options)
    : impl_(std::make_unique<Impl>()), options_(options) {
  options_.validate();
  if (!tree) throw WorldModelError("CollisionChecker: no tree");
  impl_->octree = std::move(tree);
  std::size_t occupied = 0;
  for (auto it = impl_->octree->begin_leafs(), end = impl_->octree->end_leafs(); it != end && occupied == 0; ++it) {
    if (impl_->octree->isNodeOccupied(*it)) ++occupied;
  }
  impl_->empty = occupied == 0;
  auto geometry = std::make_shared<fcl::OcTreed>(impl_->octree);
  impl_->tree_object = std::make_unique<fcl::CollisionObjectd>(geometry, Eigen::Isometry3d::Identity());
}

CollisionChecker::~CollisionChecker() = default;

bool CollisionChecker::sphereInCollision(const Eigen::Vector3d& centre, double radius) const {
  auto sphere = std::make_shared<fcl::Sphered>(radius);
  Eigen::Isometry3d tf = Eigen::Isometry3d::Identity();
  tf.translation() = centre;
  return impl_->collide(fcl::CollisionObjectd(sphere, tf));
}

double CollisionChecker::sphereClearance(const Eigen::Vector3d& centre, double radius) const {
  auto sphere = std::make_shared<fcl::Sphered>(radius);
  Eigen::Isometry3d tf = Eigen::Isometry3d::Identity();
  tf.translation() = centre;
  return impl_->distance(fcl::CollisionObjectd(sphere, tf));
}

bool CollisionChecker::linkInCollision(const LinkSegment& link, double extra) const {
  std::shared_ptr<fcl::Cylinderd> holder;
  return impl_->collide(Impl::cylinder(link, extra, &holder));
}

BodyCheck CollisionChecker::checkBody(const std::vector<LinkSegment>& links) const {
  BodyCheck out;
  for (std::size_t i = 0; i < links.size(); ++i) {
    if (linkInCollision(links[i], options_.margin)) {
      out.collision = true;
      out.first_link = static_cast<int>(i);
      return out;
    }
  }
  return out;
}

double CollisionChecker::clearance(const std::vector<LinkSegment>& links, double cap, double precision) const {
  // Bisection on the extra radius at which a link first touches: FCL collision queries only (FCL's octree distance
  // query visits far more cells; measured ~10x slower on the 60k-cell plate_behind_wall model).
  double best = cap;
  for (const LinkSegment& l : links) {
    if (!linkInCollision(l, best)) continue;  // this link cannot lower the minimum
    double lo = 0.0, hi = best;
    if (linkInCollision(l, 0.0)) return 0.0;
    while (hi - lo > precision) {
      const double mid = 0.5 * (lo + hi);
      if (linkInCollision(l, mid)) {
        hi = mid;
      } else {
        lo = mid;
      }
    }
    best = lo;
  }
  return best;
}

double CollisionChecker::distance(const std::vector<LinkSegment>& links) const {
  double best = std::numeric_limits<double>::infinity();
  for (const LinkSegment& l : links) {
    std::shared_ptr<fcl::Cylinderd> holder;
    best = std::min(best, impl_->distance(Impl::cylinder(l, 0.0, &holder)));
    if (best == 0.0) break;
  }
  return best;
}

namespace {

/// Largest distance between corresponding link ends of two bodies (same arm, so the same number of links).
double largestDisplacement(const std::vector<LinkSegment>& a, const std::vector<LinkSegment>& b) {
  double d = 0.0;
  for (std::size_t i = 0; i < a.size() && i < b.size(); ++i)
    d = std::max({d, (a[i].start - b[i].start).norm(), (a[i].end - b[i].end).norm()});
  return d;
}

}  // namespace

std::string MotionCheck::describe(std::size_t waypoints) const {
  if (!collision) return "";
  char text[320];
  std::snprintf(text, sizeof(text),
                "link %d (the last link is the tool) touches the world model between waypoints %zu and %zu of %zu "
                "(at %.0f %% of that step), its axis from (%.3f %.3f %.3f) to (%.3f %.3f %.3f) m",
                link, segment, std::min(segment + 1, waypoints > 0 ? waypoints - 1 : 0), waypoints, 100.0 * fraction,
                link_start.x(), link_start.y(), link_start.z(), link_end.x(), link_end.y(), link_end.z());
  return text;
}

MotionCheck checkMotion(const CollisionChecker& checker, const ArmModel& model, const Eigen::Isometry3d& mount,
                        const std::vector<DofVector>& waypoints, double max_displacement) {
  if (waypoints.empty()) throw std::invalid_argument("checkMotion: no waypoints");
  if (!(max_displacement > 0.0)) throw std::invalid_argument("checkMotion: max_displacement must be > 0");
  const double tool = checker.options().tool_length;
  MotionCheck out;
  auto check = [&](const DofVector& x, std::size_t segment, double fraction, std::vector<LinkSegment>* links) {
    *links = armLinkSegments(model, mount, x, tool);
    ++out.checks;
    const BodyCheck c = checker.checkBody(*links);
    if (!c.collision) return false;
    out.collision = true;
    out.segment = segment;
    out.fraction = fraction;
    out.link = c.first_link;
    out.link_start = (*links)[c.first_link].start;
    out.link_end = (*links)[c.first_link].end;
    return true;
  };
  std::vector<LinkSegment> previous, current;
  if (check(waypoints.front(), 0, 0.0, &previous)) return out;
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const DofVector& a = waypoints[i];
    const DofVector& b = waypoints[i + 1];
    const std::vector<LinkSegment> end = armLinkSegments(model, mount, b, tool);
    // Subdivide by the end-to-end displacement, then refine any step that still moves too far (a rotation moves a
    // link end along an arc, longer than its chord).
    int n = std::max(1, static_cast<int>(std::ceil(largestDisplacement(previous, end) / max_displacement)));
    for (int k = 1; k <= n; ++k) {
      const double f = static_cast<double>(k) / n;
      if (check(a + f * (b - a), i, f, &current)) return out;
      const double step = largestDisplacement(previous, current);
      if (step > max_displacement && n < 100000) {  // too coarse: halve the steps of this segment and start over
        n *= 2;
        k = 0;
        previous = armLinkSegments(model, mount, a, tool);
        continue;
      }
      out.max_step = std::max(out.max_step, step);
      previous.swap(current);
    }
  }
  return out;
}

}  // namespace snake_motion_planning
