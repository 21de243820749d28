#include "snake_kinematics/spine.h"

#include <algorithm>
#include <cmath>

#include "snake_kinematics/ftl.h"

namespace snake_kinematics {
namespace {

void requirePositive(double v, const std::string& name) {
  if (!(std::isfinite(v) && v > 0.0)) throw SpineError(SpineErrorKind::kInvalidInput, name + " must be > 0");
}

/// Points on the mount x axis from (feed - backward) up to, not including, the base at feed.
void appendBaseLine(double feed, const SpineExtension& ext, CubicBSpline::Points* pts) {
  const int n = static_cast<int>(std::ceil(ext.backward / ext.step - 1e-9));
  for (int i = n; i >= 1; --i) pts->emplace_back(feed - i * ext.step, 0.0, 0.0);
}

}  // namespace

void SpineExtension::validate() const {
  requirePositive(backward, "SpineExtension.backward");
  requirePositive(forward, "SpineExtension.forward");
  requirePositive(step, "SpineExtension.step");
}

void VirtualPathOptions::validate() const {
  requirePositive(min_radius, "VirtualPathOptions.min_radius");
  requirePositive(control_point_spacing, "VirtualPathOptions.control_point_spacing");
  if (!(std::isfinite(angle_margin) && angle_margin >= 0.0)) {
    throw SpineError(SpineErrorKind::kInvalidInput, "VirtualPathOptions.angle_margin must be >= 0");
  }
  if (arc_samples < 1) throw SpineError(SpineErrorKind::kInvalidInput, "VirtualPathOptions.arc_samples must be >= 1");
  extension.validate();
}

CubicBSpline spineFromConfiguration(const ArmModel& model, const DofVector& x, const SpineExtension& extension,
                                    FtlNodes* nodes) {
  extension.validate();
  if (!x.allFinite()) throw SpineError(SpineErrorKind::kInvalidInput, "configuration is not finite");
  const FtlSolver ftl(model);
  LinkFrames frames;
  linkFrames(model, x, &frames);
  CubicBSpline::Points pts;
  appendBaseLine(x[kFeedIndex], extension, &pts);
  const std::size_t base_index = pts.size();
  pts.push_back(frames[0].translation());
  for (int s = 0; s < kNumSegments; ++s) pts.push_back(ftl.nodePoint(frames, s));
  const Pose& tool = frames[kToolFrameIndex];
  const int n = static_cast<int>(std::ceil(extension.forward / extension.step - 1e-9));
  for (int i = 1; i <= n; ++i) pts.push_back(tool * Eigen::Vector3d(i * extension.step, 0.0, 0.0));
  std::vector<double> params;
  CubicBSpline spine = CubicBSpline::interpolate(pts, &params);
  if (nodes) {
    nodes->base_u = params[base_index];
    for (int s = 0; s < kNumSegments; ++s) nodes->u[s] = params[base_index + 1 + s];
    nodes->count = kNumSegments;
  }
  return spine;
}

Eigen::Vector3d VirtualPath::point(double beta) const {
  const double off = radius * (1.0 - std::cos(beta));
  return Eigen::Vector3d(radius * std::sin(beta), std::cos(alpha) * off, std::sin(alpha) * off);
}

VirtualPathSpine::VirtualPathSpine(const ArmModel& model, const VirtualPathOptions& options)
    : model_(model), options_(options) {
  options_.validate();
}

CubicBSpline::Points VirtualPathSpine::permanentPoints() const {
  return permanent_ ? permanent_->controlPoints() : CubicBSpline::Points();
}

void VirtualPathSpine::checkFollowable(const VirtualPath& path) const {
  if (!(std::isfinite(path.alpha) && std::isfinite(path.radius) && std::isfinite(path.length) && path.length > 0)) {
    throw SpineError(SpineErrorKind::kInvalidInput, "virtual path needs finite alpha, radius and length > 0");
  }
  if (path.radius < options_.min_radius) {
    throw SpineError(SpineErrorKind::kRadiusTooSmall, "virtual path radius " + std::to_string(path.radius) +
                                                          " m is below the minimum " +
                                                          std::to_string(options_.min_radius) + " m");
  }
  // A virtual chain repeating segment 1's geometry (joints 3, 4; joint 5 next) starts at the tip frame and follows
  // the arc.  While the arm advances the arc is re-appended from the new tip, so the arm follows a circle of this
  // radius indefinitely: check enough segments for the chain to settle (3), or the whole arc if longer.
  const DhRow& proximal = model_.dh[2];
  const DhRow& distal = model_.dh[3];
  const DhRow& next = model_.dh[4];
  const double reach = distal.a + next.a;
  const int segments = std::max(3, static_cast<int>(std::ceil(path.length / reach)) + 1);
  const double beta_max = std::min(M_PI, (segments + 1) * reach / path.radius);
  CubicBSpline::Points pts = {Eigen::Vector3d(-0.02, 0, 0), Eigen::Vector3d(-0.01, 0, 0)};
  const int samples = std::max(8, static_cast<int>(std::ceil(beta_max * path.radius / 0.005)));
  for (int i = 0; i <= samples; ++i) pts.push_back(path.point(beta_max * i / samples));
  const CubicBSpline arc = CubicBSpline::interpolate(pts);

  SegmentSurface surface;
  surface.l1 = distal.a;
  surface.l2 = next.a;
  surface.sign = distal.sin_alpha > 0 ? 1.0 : -1.0;
  surface.max_distal_angle = std::max(std::abs(distal.lower), std::abs(distal.upper));
  double u_from = arc.closestPoint(Eigen::Vector3d::Zero()).u;
  for (int k = 0; k < segments; ++k) {
    const std::optional<CurveHit> hit = arc.intersectSegmentSurface(surface, u_from, 1e-7, 300);
    if (!hit) break;  // the circle's half turn is used up: the chain settled long before
    const std::array<double, 2> a = surface.anglesFor(hit->point);
    const double qi = a[0] - proximal.theta_offset;
    const double qj = a[1] - distal.theta_offset;
    const double m = options_.angle_margin;
    if (qi > proximal.upper - m || qi < proximal.lower + m || qj > distal.upper - m || qj < distal.lower + m) {
      throw SpineError(SpineErrorKind::kUnfollowable,
                       "virtual path (alpha " + std::to_string(path.alpha) + " rad, radius " +
                           std::to_string(path.radius) + " m) needs joint angles (" + std::to_string(qi) + ", " +
                           std::to_string(qj) + ") rad in segment " + std::to_string(k) + " beyond the joint limits");
    }
    Pose f = surface.frame * Pose(Eigen::AngleAxisd(a[0], Eigen::Vector3d::UnitZ()));
    f = f * dhTransform(distal, qj);
    surface.frame = f * dhTransform(next, -next.theta_offset);
    u_from = hit->u;
  }
}

void VirtualPathSpine::setVirtualPath(const VirtualPath& path) {
  checkFollowable(path);
  path_ = path;
}

void VirtualPathSpine::initialize(const DofVector& x, const VirtualPath& path) {
  if (!x.allFinite()) throw SpineError(SpineErrorKind::kInvalidInput, "configuration is not finite");
  setVirtualPath(path);
  const FtlSolver ftl(model_);
  LinkFrames frames;
  linkFrames(model_, x, &frames);
  CubicBSpline::Points pts;
  appendBaseLine(x[kFeedIndex], options_.extension, &pts);
  pts.push_back(frames[0].translation());
  for (int s = 0; s + 1 < kNumSegments; ++s) pts.push_back(ftl.nodePoint(frames, s));
  permanent_.emplace(pts);
  update(frames[kToolFrameIndex]);
}

bool VirtualPathSpine::update(const Pose& tip) {
  if (!permanent_) throw SpineError(SpineErrorKind::kInvalidInput, "update() before initialize()");
  if (!tip.matrix().allFinite()) throw SpineError(SpineErrorKind::kInvalidInput, "tip pose is not finite");
  tip_point_ = tip.translation();
  virtual_points_.clear();
  for (int j = 1; j <= options_.arc_samples; ++j) {
    virtual_points_.push_back(tip * path_.point(path_.length / path_.radius * j / options_.arc_samples));
  }
  if ((tip_point_ - permanent_->controlPoints().back()).norm() >= options_.control_point_spacing) {
    permanent_->appendControlPoint(tip_point_);
    return true;
  }
  return false;
}

CubicBSpline VirtualPathSpine::curve() const {
  if (!permanent_) throw SpineError(SpineErrorKind::kInvalidInput, "curve() before initialize()");
  CubicBSpline c = *permanent_;
  // Right after p_t became permanent it coincides with p_n: the spine then ends [..., p_n, p_v].
  if ((tip_point_ - c.controlPoints().back()).norm() > 1e-9) c.appendControlPoint(tip_point_);
  for (const Eigen::Vector3d& p : virtual_points_) c.appendControlPoint(p);
  return c;
}

}  // namespace snake_kinematics
