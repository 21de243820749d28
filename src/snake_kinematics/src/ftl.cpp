#include "snake_kinematics/ftl.h"

#include <algorithm>
#include <cmath>
#include <limits>

namespace snake_kinematics {
namespace {

constexpr double kGeometryEps = 1e-9;

void requirePositive(double v, const char* name) {
  if (!(std::isfinite(v) && v > 0.0)) throw FtlError(std::string("FtlOptions.") + name + " must be > 0");
}

}  // namespace

const char* toString(FtlStatus status) {
  switch (status) {
    case FtlStatus::kSuccess: return "SUCCESS";
    case FtlStatus::kMaxIterations: return "MAX_ITERATIONS";
    case FtlStatus::kFeedLimit: return "FEED_LIMIT";
    case FtlStatus::kSpineEnd: return "SPINE_END";
    case FtlStatus::kInvalidInput: return "INVALID_INPUT";
  }
  return "UNKNOWN";
}

void FtlOptions::validate() const {
  requirePositive(feed_gain, "feed_gain");
  requirePositive(tip_tolerance, "tip_tolerance");
  requirePositive(intersection_tolerance, "intersection_tolerance");
  if (max_base_iterations < 1) throw FtlError("FtlOptions.max_base_iterations must be >= 1");
  if (max_intersection_iterations < 1) throw FtlError("FtlOptions.max_intersection_iterations must be >= 1");
}

FtlSolver::FtlSolver(const ArmModel& model, const FtlOptions& options) : model_(model), options_(options) {
  options_.validate();
  for (int i = 0; i < kNumJoints; ++i) {
    if (std::abs(model_.dh[i].d) > kGeometryEps) {
      throw FtlError("FTL needs d = 0 on every D-H row; " + model_.dh[i].joint + " has d != 0");
    }
  }
  for (int s = 0; s < kNumSegments; ++s) {
    const DhRow& distal = model_.dh[2 * s + 1];
    if (std::abs(distal.cos_alpha) > kGeometryEps) {
      throw FtlError("FTL (eq. 3-29) needs alpha = +-90 deg on " + distal.joint);
    }
    surface_offset_[s] = dhTransform(model_.dh[2 * s], 1.0, 0.0);  // the proximal joint at theta = 0
    l1_[s] = distal.a;
    sign_[s] = distal.sin_alpha > 0 ? 1.0 : -1.0;
    if (s + 1 < kNumSegments) {
      l2_[s] = model_.dh[2 * s + 2].a;
    } else {
      const Eigen::Vector3d t = model_.tool.translation();
      if (std::abs(t.y()) > kGeometryEps || std::abs(t.z()) > kGeometryEps) {
        throw FtlError("FTL needs the tool offset along x of the last link");
      }
      l2_[s] = t.x();
    }
    // The segment origin must lie inside the torus tube of S (l1 < l2) for the r_min bracket to hold.
    if (!(l1_[s] > 0.0 && l2_[s] > l1_[s])) {
      throw FtlError("FTL needs 0 < l1 < l2 in segment " + std::to_string(s) + " (" + distal.joint + ")");
    }
  }
}

SegmentSurface FtlSolver::segmentSurface(const LinkFrames& frames, int s) const {
  const DhRow& distal = model_.dh[2 * s + 1];
  SegmentSurface surface;
  surface.frame = composeRigid(frames[2 * s], surface_offset_[s]);
  surface.l1 = l1_[s];
  surface.l2 = l2_[s];
  surface.sign = sign_[s];
  surface.max_distal_angle =
      std::max(std::abs(distal.lower + distal.theta_offset), std::abs(distal.upper + distal.theta_offset));
  return surface;
}

Eigen::Vector3d FtlSolver::nodePoint(const LinkFrames& frames, int s) const {
  const Pose& f = frames[2 * s + 2];
  return f.translation() + l2_[s] * f.linear().col(0);
}

bool FtlSolver::validInput(const DofVector& x, int num_segments, FtlResult* result) const {
  result->solution = x;
  if (num_segments < 1 || num_segments > kNumSegments || !x.allFinite() || !model_.withinLimits(x)) {
    result->status = FtlStatus::kInvalidInput;
    return false;
  }
  return true;
}

FtlNodes FtlSolver::projectNodes(const CubicBSpline& spine, const DofVector& x, int num_segments) const {
  LinkFrames frames;
  linkFrames(model_, x, &frames);
  FtlNodes nodes;
  nodes.base_u = spine.closestPoint(frames[0].translation()).u;
  double u_prev = nodes.base_u;
  Eigen::Vector3d p_prev = frames[0].translation();
  Eigen::Vector3d d[2];
  for (int s = 0; s < std::clamp(num_segments, 0, kNumSegments); ++s) {
    const Eigen::Vector3d p = nodePoint(frames, s);
    spine.derivatives(u_prev, 1, d);
    const double guess = u_prev + (p - p_prev).norm() / std::max(d[1].norm(), 1e-9);
    nodes.u[s] = spine.closestPoint(p, guess).u;
    nodes.count = s + 1;
    u_prev = nodes.u[s];
    p_prev = p;
  }
  return nodes;
}

FtlResult FtlSolver::placeImpl(const CubicBSpline& spine, const DofVector& x, int num_segments, const FtlNodes* guess,
                               double guess_shift) const {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  FtlResult result;
  result.solution = x;
  result.status = FtlStatus::kSuccess;
  Pose frame = Pose::Identity();  // frame_{2s}, starting with snake_link_0 = Tx(feed)
  frame.translation().x() = x[kFeedIndex];
  const double base_guess = guess ? guess->base_u + guess_shift : nan;
  result.nodes.base_u = spine.closestPoint(frame.translation(), base_guess).u;
  double u_from = result.nodes.base_u;
  LinkFrames frames;
  frames[0] = frame;
  for (int s = 0; s < num_segments; ++s) {
    const SegmentSurface surface = segmentSurface(frames, s);
    double u_guess = (guess && s < guess->count) ? guess->u[s] + guess_shift : nan;
    if (std::isnan(u_guess)) {
      // No warm start: the node lies about l1 + l2 of arc ahead, which spares the sphere search its marching.
      Eigen::Vector3d d[2];
      spine.derivatives(u_from, 1, d);
      u_guess = u_from + 0.97 * surface.rMax() / std::max(d[1].norm(), 1e-9);
    }
    const std::optional<CurveHit> hit = spine.intersectSegmentSurface(surface, u_from, options_.intersection_tolerance,
                                                                      options_.max_intersection_iterations, u_guess);
    if (!hit) {
      result.status = FtlStatus::kSpineEnd;
      return result;
    }
    const DhRow& proximal = model_.dh[2 * s];
    const DhRow& distal = model_.dh[2 * s + 1];
    const SegmentSurface::Angles angles = surface.anglesWithCosines(hit->point);
    const double qi_raw = angles.ti - proximal.theta_offset;
    const double qj_raw = angles.tj - distal.theta_offset;
    const double qi = std::clamp(qi_raw, proximal.lower, proximal.upper);
    const double qj = std::clamp(qj_raw, distal.lower, distal.upper);
    if (qi != qi_raw || qj != qj_raw) result.joints_limited = true;
    result.solution[2 * s + 1] = qi;
    result.solution[2 * s + 2] = qj;
    // Unlimited angles reuse the geometry's cosines and sines (theta = angle); limited ones are recomputed.
    const Pose ti = qi == qi_raw ? dhTransform(proximal, angles.cos_ti, angles.sin_ti) : dhTransform(proximal, qi);
    const Pose tj = qj == qj_raw ? dhTransform(distal, angles.cos_tj, angles.sin_tj) : dhTransform(distal, qj);
    frames[2 * s + 1] = composeRigid(frames[2 * s], ti);
    frames[2 * s + 2] = composeRigid(frames[2 * s + 1], tj);
    const double residual = (nodePoint(frames, s) - hit->point).norm();
    result.max_node_residual = std::max({result.max_node_residual, residual, hit->residual});
    if (hit->residual > options_.intersection_tolerance) result.status = FtlStatus::kMaxIterations;
    result.nodes.u[s] = hit->u;
    result.nodes.count = s + 1;
    u_from = hit->u;
  }
  return result;
}

FtlResult FtlSolver::place(const CubicBSpline& spine, const DofVector& x, int num_segments, const FtlNodes* guess,
                           double guess_shift) const {
  FtlResult result;
  if (!validInput(x, num_segments, &result)) return result;
  return placeImpl(spine, x, num_segments, guess, std::isfinite(guess_shift) ? guess_shift : 0.0);
}

FtlResult FtlSolver::advance(const CubicBSpline& spine, const DofVector& x, double distance, int num_segments,
                             const FtlNodes* guess, double tip_tolerance) const {
  tip_tolerance = std::max(tip_tolerance, options_.tip_tolerance);
  FtlResult result;
  if (!validInput(x, num_segments, &result) || !std::isfinite(distance)) {
    result.status = FtlStatus::kInvalidInput;
    return result;
  }
  FtlNodes nodes = (guess && guess->count >= num_segments) ? *guess : projectNodes(spine, x, num_segments);
  result.nodes = nodes;
  const double u_tip0 = nodes.u[num_segments - 1];
  const double s_tip0 = spine.arcLength(spine.minParameter(), u_tip0);
  const double room = distance >= 0 ? spine.length() - s_tip0 : s_tip0;
  if (std::abs(distance) > room + tip_tolerance) {
    result.status = FtlStatus::kSpineEnd;
    result.tip_error = distance;
    return result;
  }
  const double u_target = spine.parameterAtArcLength(s_tip0 + distance);
  Eigen::Vector3d d[2];
  spine.derivatives(u_tip0, 1, d);
  const double inv_speed = 1.0 / std::max(d[1].norm(), 1e-9);

  const double feed_lower = model_.feed.lower;
  const double feed_upper = model_.feed.upper;
  double err = distance;
  DofVector current = x;
  result.tip_error = err;
  if (std::abs(err) <= tip_tolerance) {
    result.status = FtlStatus::kSuccess;
    return result;
  }
  for (int it = 1; it <= options_.max_base_iterations; ++it) {
    // Eq. 3-28 / Algorithm 3 line 4: feed by k_b times the remaining (signed) tip displacement.
    const double feed_wanted = current[kFeedIndex] + options_.feed_gain * err;
    const double feed = std::clamp(feed_wanted, feed_lower, feed_upper);
    const bool clamped = feed != feed_wanted;
    DofVector trial = current;
    trial[kFeedIndex] = feed;
    // Every node moves by roughly the feed change: shift the warm start accordingly.
    FtlResult pass = placeImpl(spine, trial, num_segments, &nodes, (feed - current[kFeedIndex]) * inv_speed);
    result.base_iterations = it;
    if (pass.status == FtlStatus::kSpineEnd) {
      result.status = FtlStatus::kSpineEnd;
      return result;
    }
    current = pass.solution;
    nodes = pass.nodes;
    result.solution = current;
    result.nodes = nodes;
    result.joints_limited = pass.joints_limited;
    result.max_node_residual = pass.max_node_residual;
    err = spine.arcLength(nodes.u[num_segments - 1], u_target);
    result.tip_error = err;
    if (std::abs(err) <= tip_tolerance) {
      result.status = FtlStatus::kSuccess;
      return result;
    }
    if (clamped && (err > 0) == (feed_wanted > feed)) {
      result.status = FtlStatus::kFeedLimit;
      return result;
    }
  }
  result.status = FtlStatus::kMaxIterations;
  return result;
}

}  // namespace snake_kinematics
