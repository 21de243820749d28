/**
 * @file insertion_planner.cpp
 * @brief OMPL tip-path planning, curvature-bounded smoothing and FTL along the spine (see insertion_planner.h).
 *        The only file that includes OMPL.
 */
#include "snake_motion_planning/insertion_planner.h"

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>

#include "snake_kinematics/kinematics.h"
#include "snake_motion_planning/tip_path.h"

namespace snake_motion_planning {

namespace ob = ompl::base;
namespace og = ompl::geometric;
using snake_kinematics::ArmModel;
using snake_kinematics::CubicBSpline;
using snake_kinematics::DofVector;
using snake_kinematics::FtlResult;

namespace {

void check(bool ok, const std::string& field, const std::string& what) {
  if (!ok) throw WorldModelError("InsertionOptions." + field + " " + what);
}

bool positive(double v) { return std::isfinite(v) && v > 0.0; }

using Clock = std::chrono::steady_clock;

/// m: clearances beyond this are reported as this (InsertionPlan::min_clearance).
constexpr double kClearanceCap = 0.25;

double secondsSince(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

bool finitePose(const Eigen::Isometry3d& p) { return p.matrix().allFinite(); }

}  // namespace

const char* toString(PlannerType type) {
  switch (type) {
    case PlannerType::kRrtConnect: return "rrt_connect";
    case PlannerType::kRrtStar: return "rrt_star";
    case PlannerType::kBitStar: return "bit_star";
  }
  return "?";
}

const char* toString(InsertionStatus status) {
  switch (status) {
    case InsertionStatus::kSuccess: return "SUCCESS";
    case InsertionStatus::kInvalidInput: return "INVALID_INPUT";
    case InsertionStatus::kStartInCollision: return "START_IN_COLLISION";
    case InsertionStatus::kGoalInCollision: return "GOAL_IN_COLLISION";
    case InsertionStatus::kOutOfReach: return "OUT_OF_REACH";
    case InsertionStatus::kNoPath: return "NO_PATH";
    case InsertionStatus::kApproachBlocked: return "APPROACH_BLOCKED";
  }
  return "?";
}

void InsertionOptions::validate() const {
  check(positive(time_limit), "time_limit", "must be > 0 s");
  check(positive(attempt_time) && attempt_time <= time_limit, "attempt_time", "must be in (0, time_limit]");
  check(max_attempts >= 1 && max_attempts <= 1000, "max_attempts", "must be in [1, 1000]");
  check(positive(range), "range", "must be > 0 m");
  check(positive(validity_resolution) && validity_resolution <= 0.05, "validity_resolution", "must be in (0, 0.05] m");
  check(positive(workspace_margin), "workspace_margin", "must be > 0 m");
  check(std::isfinite(search_radius) && search_radius >= 0.0, "search_radius", "must be >= 0 m");
  check(positive(centring_radius), "centring_radius", "must be > 0 m");
  check(std::isfinite(path_clearance) && path_clearance >= 0.0, "path_clearance", "must be >= 0 m");
  check(std::isfinite(min_bend_radius) && min_bend_radius >= 0.150, "min_bend_radius",
        "must be >= 0.150 m (the virtual-path minimum of SPEC section 5)");
  check(std::isfinite(planning_bend_radius) && planning_bend_radius >= min_bend_radius, "planning_bend_radius",
        "must be >= min_bend_radius");
  check(positive(sample_spacing) && sample_spacing <= 0.1, "sample_spacing", "must be in (0, 0.1] m");
  check(positive(lead_out), "lead_out", "must be > 0 m");
  check(std::isfinite(lead_in_margin) && lead_in_margin >= 0.0, "lead_in_margin", "must be >= 0 m");
  check(positive(goal_tolerance), "goal_tolerance", "must be > 0 m");
  check(positive(ftl_step) && ftl_step <= 0.1, "ftl_step", "must be in (0, 0.1] m");
  check(positive(approach_step) && approach_step <= 0.1, "approach_step", "must be in (0, 0.1] rad");
  try {
    ftl.validate();
  } catch (const snake_kinematics::FtlError& e) {
    throw WorldModelError(std::string("InsertionOptions.ftl: ") + e.what());
  }
}

std::vector<DofVector> InsertionPlan::retraceWaypoints() const {
  std::vector<DofVector> out(insertion.rbegin(), insertion.rend());
  for (auto it = approach.rbegin(); it != approach.rend(); ++it) {
    if (it == approach.rbegin() && !out.empty()) continue;  // the pre-insertion configuration is already there
    out.push_back(*it);
  }
  return out;
}

std::vector<DofVector> InsertionPlan::forwardWaypoints() const {
  std::vector<DofVector> out(approach.begin(), approach.end());
  for (std::size_t i = 0; i < insertion.size(); ++i) {
    if (i == 0 && !out.empty()) continue;
    out.push_back(insertion[i]);
  }
  return out;
}

struct InsertionPlanner::Impl {
  Impl() { ompl::msg::setLogLevel(ompl::msg::LOG_WARN); }
};

InsertionPlanner::InsertionPlanner(const ArmModel& model, const CollisionChecker& checker,
                                   const InsertionOptions& options)
    : impl_(std::make_unique<Impl>()), model_(model), checker_(checker), options_(options), ftl_(model, options.ftl) {
  options_.validate();
  if (options_.seed != 0) {
    // OMPL's seed is global and only takes effect before the first random generator exists.
    static std::once_flag once;
    std::call_once(once, [this] { ompl::RNG::setSeed(options_.seed); });
  }
}

InsertionPlanner::~InsertionPlanner() = default;

std::string InsertionPlanner::follow(const CubicBSpline& spine, const Eigen::Isometry3d& mount, const DofVector& from,
                                     double distance, std::vector<DofVector>* waypoints) const {
  waypoints->clear();
  waypoints->push_back(from);
  DofVector x = from;
  snake_kinematics::FtlNodes nodes = ftl_.projectNodes(spine, x);
  double remaining = distance;
  const double sign = distance < 0.0 ? -1.0 : 1.0;
  const double tool_length = checker_.options().tool_length;
  while (std::fabs(remaining) > 1e-9) {
    const double step = sign * std::min(options_.ftl_step, std::fabs(remaining));
    const FtlResult r = ftl_.advance(spine, x, step, snake_kinematics::kNumSegments, &nodes);
    std::ostringstream where;
    where << " at " << std::fabs(distance - remaining) << " m of " << std::fabs(distance) << " m";
    if (!r.success())
      return std::string("FTL step failed (") + snake_kinematics::toString(r.status) + ")" + where.str();
    if (r.joints_limited) return "FTL needs a joint beyond its limit" + where.str();
    const BodyCheck body = checker_.checkBody(armLinkSegments(model_, mount, r.solution, tool_length));
    if (body.collision) return "link " + std::to_string(body.first_link) + " collides" + where.str();
    x = r.solution;
    nodes = r.nodes;
    remaining -= step;
    waypoints->push_back(x);
  }
  return "";
}

bool InsertionPlanner::segmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b, double radius) const {
  const int m = std::max(1, static_cast<int>(std::ceil((b - a).norm() / options_.validity_resolution)));
  for (int k = 0; k <= m; ++k) {
    if (checker_.sphereInCollision(a + (b - a) * (static_cast<double>(k) / m), radius)) return false;
  }
  return true;
}

bool InsertionPlanner::centre(Points* dense, double radius, std::string* why) const {
  Points& p = *dense;
  const Eigen::Vector3d overall = (p.back() - p.front()).normalized();
  const int rings = std::max(1, static_cast<int>(std::ceil(options_.centring_radius / options_.validity_resolution)));
  constexpr int kAngles = 36;
  for (std::size_t i = 0; i < p.size(); ++i) {
    if (!checker_.sphereInCollision(p[i], radius)) continue;
    const Eigen::Vector3d local = (p[std::min(i + 1, p.size() - 1)] - p[i == 0 ? 0 : i - 1]).normalized();
    bool moved = false;
    // Sideways to the local direction first, then to the overall start -> goal direction (an opening crossed at a
    // slant is entered square).
    for (int r = 1; r <= 2 * rings && !moved; ++r) {
      const Eigen::Vector3d d = r <= rings ? local : overall;
      const Eigen::Vector3d e1 = d.unitOrthogonal(), e2 = d.cross(e1);
      const double rho = options_.centring_radius * static_cast<double>(r <= rings ? r : r - rings) / rings;
      for (int k = 0; k < kAngles && !moved; ++k) {
        const double th = 2.0 * M_PI * k / kAngles;
        const Eigen::Vector3d q = p[i] + rho * (std::cos(th) * e1 + std::sin(th) * e2);
        if (!checker_.sphereInCollision(q, radius)) {
          p[i] = q;
          moved = true;
        }
      }
    }
    if (!moved) {
      std::ostringstream o;
      o << "the arm does not fit the opening near (" << p[i].transpose() << ")";
      *why = o.str();
      return false;
    }
  }
  return true;
}

Points InsertionPlanner::lineOfSight(const Points& dense, double radius) const {
  Points out{dense.front()};
  std::size_t i = 0;
  const std::size_t n = dense.size();
  while (i + 1 < n) {
    // Exponential search for a far visible point, then bisection back to the last visible one.
    std::size_t good = i + 1, step = 1;
    while (good + step < n && segmentFree(dense[i], dense[good + step], radius)) {
      good += step;
      step *= 2;
    }
    std::size_t lo = good, hi = std::min(n - 1, good + step);
    while (hi > lo + 1) {
      const std::size_t mid = (lo + hi) / 2;
      if (segmentFree(dense[i], dense[mid], radius)) {
        lo = mid;
      } else {
        hi = mid;
      }
    }
    i = lo;
    out.push_back(dense[i]);
  }
  return out;
}

InsertionPlan InsertionPlanner::plan(const InsertionRequest& request) {
  const Clock::time_point t0 = Clock::now();
  InsertionPlan out;
  auto finish = [&](InsertionStatus status, const std::string& message) {
    out.status = status;
    out.message = message;
    out.planning_time = secondsSince(t0);
    return out;
  };
  if (!request.start.allFinite() || !finitePose(request.mount) || !finitePose(request.goal)) {
    return finish(InsertionStatus::kInvalidInput, "start, mount or goal is not finite");
  }
  if (!model_.withinLimits(request.start)) {
    return finish(InsertionStatus::kInvalidInput, "the start configuration is outside the joint or feed limits");
  }
  const Eigen::Isometry3d& mount = request.mount;
  const Eigen::Isometry3d mount_inv = mount.inverse();
  const double tool_length = checker_.options().tool_length;
  const double link_radius = 0.5 * model_.link_diameter;
  const double sphere = link_radius + checker_.options().margin + options_.path_clearance;

  const BodyCheck start_body = checker_.checkBody(armLinkSegments(model_, mount, request.start, tool_length));
  if (start_body.collision) {
    return finish(InsertionStatus::kStartInCollision,
                  "link " + std::to_string(start_body.first_link) + " touches the world at the start");
  }
  const Eigen::Vector3d goal = request.goal.translation();
  const Eigen::Vector3d goal_x = request.goal.linear().col(0).normalized();
  if (checker_.sphereInCollision(goal, sphere) ||
      (tool_length > 0.0 &&
       checker_.linkInCollision({goal, goal + tool_length * goal_x, link_radius}, checker_.options().margin))) {
    return finish(InsertionStatus::kGoalInCollision, "the arm at the goal would touch the world");
  }
  // The straight lead-out is part of the goal: the path comes in along the goal's x axis for lead_out.  Where the
  // full sphere does not fit along it (a goal off the centre of the opening it is reached through), no centring may
  // move it, and no other attempt changes that.
  if (!segmentFree(goal - options_.lead_out * goal_x, goal, sphere)) {
    std::ostringstream o;
    o << "the straight lead-out (" << options_.lead_out << " m along the goal's x axis) does not clear the world by "
      << sphere << " m (the arm's radius + margin + path clearance): the goal is off the centre of the opening it "
      << "is reached through";
    return finish(InsertionStatus::kGoalInCollision, o.str());
  }
  const Eigen::Vector3d axis = mount.linear().col(0).normalized();
  const Eigen::Vector3d base = mount * Eigen::Vector3d(request.start[snake_kinematics::kFeedIndex], 0.0, 0.0);
  const double arm_length =
      snake_kinematics::forwardKinematicsBase(model_, snake_kinematics::JointVector::Zero()).translation().norm();
  const double feed_room = model_.feed.upper - request.start[snake_kinematics::kFeedIndex];
  const double reach = (goal - base).norm();
  if (reach > arm_length + feed_room) {
    std::ostringstream o;
    o << "the goal is " << reach << " m from the arm base; the arm (" << arm_length << " m) and the feed left ("
      << feed_room << " m) reach " << arm_length + feed_room << " m";
    return finish(InsertionStatus::kOutOfReach, o.str());
  }

  double lead = std::max(0.0, reach - arm_length) + options_.lead_in_margin;
  // Rounding radius of this attempt: grows when the spine came out tighter than min_bend_radius.
  double bend = options_.planning_bend_radius;
  std::string last_reason = "no attempt made";
  bool spine_found = false;
  for (int attempt = 0; attempt < options_.max_attempts; ++attempt) {
    const double left = options_.time_limit - secondsSince(t0);
    if (left <= 0.0) {
      last_reason += " (time limit reached)";
      break;
    }
    out.attempts = attempt + 1;
    const Eigen::Vector3d a = base + lead * axis;
    const Eigen::Vector3d b = goal - options_.lead_out * goal_x;

    // ---- OMPL in R^3: a sphere of the arm's radius + margin + path clearance must be free. ----
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    for (int k = 0; k < 3; ++k) {
      const double lo = std::min({base[k], a[k], b[k], goal[k]}) - options_.workspace_margin;
      const double hi = std::max({base[k], a[k], b[k], goal[k]}) + options_.workspace_margin;
      bounds.setLow(k, lo);
      bounds.setHigh(k, hi);
    }
    space->setBounds(bounds);
    og::SimpleSetup ss(space);
    const CollisionChecker& checker = checker_;
    // The search uses a thin sphere (search_radius): a point-like tip finds the opening's topology at once, where the
    // full arm radius leaves a passage of a few millimetres that uniform sampling almost never hits.  The path is
    // then centred in the openings and shortcut with the full radius below.
    const double search = options_.search_radius;
    ss.setStateValidityChecker([&checker, search, space](const ob::State* s) {
      const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
      return space->satisfiesBounds(s) &&
             !checker.sphereInCollision(Eigen::Vector3d(v->values[0], v->values[1], v->values[2]), search);
    });
    ss.getSpaceInformation()->setStateValidityCheckingResolution(options_.validity_resolution /
                                                                 space->getMaximumExtent());
    ob::ScopedState<> start_state(space), goal_state(space);
    for (int k = 0; k < 3; ++k) {
      start_state[k] = a[k];
      goal_state[k] = b[k];
    }
    ss.setStartAndGoalStates(start_state, goal_state);
    switch (options_.planner) {
      case PlannerType::kRrtConnect: {
        auto p = std::make_shared<og::RRTConnect>(ss.getSpaceInformation());
        p->setRange(options_.range);
        ss.setPlanner(p);
        break;
      }
      case PlannerType::kRrtStar: {
        auto p = std::make_shared<og::RRTstar>(ss.getSpaceInformation());
        p->setRange(options_.range);
        ss.setPlanner(p);
        break;
      }
      case PlannerType::kBitStar: ss.setPlanner(std::make_shared<og::BITstar>(ss.getSpaceInformation())); break;
    }
    ss.setup();
    if (!ss.getSpaceInformation()->isValid(start_state.get())) {
      last_reason = "the lead-in end (feed axis) is blocked";
      lead = std::max(options_.lead_in_margin, 0.5 * lead);
      continue;
    }
    if (!ss.getSpaceInformation()->isValid(goal_state.get())) {
      return finish(InsertionStatus::kGoalInCollision, "the straight lead-out before the goal is blocked");
    }
    const ob::PlannerStatus solved = ss.solve(std::min(options_.attempt_time, left));
    if (solved != ob::PlannerStatus::EXACT_SOLUTION) {
      last_reason = "OMPL found no tip path";
      continue;
    }
    og::PathGeometric path = ss.getSolutionPath();
    og::PathSimplifier simplifier(ss.getSpaceInformation());
    simplifier.reduceVertices(path);
    simplifier.shortcutPath(path);

    // ---- centre the thin-sphere path where the full sphere does not fit, then shortcut it with the full sphere. ----
    path.interpolate();
    Points dense;
    for (std::size_t i = 0; i < path.getStateCount(); ++i) {
      const auto* v = path.getState(i)->as<ob::RealVectorStateSpace::StateType>();
      const Eigen::Vector3d q(v->values[0], v->values[1], v->values[2]);
      if (!dense.empty()) {
        const Eigen::Vector3d from = dense.back();
        const int m = std::max(1, static_cast<int>(std::ceil((q - from).norm() / options_.validity_resolution)));
        for (int k = 1; k < m; ++k) dense.push_back(from + (q - from) * (static_cast<double>(k) / m));
      }
      dense.push_back(q);
    }
    std::string centring_failure;
    if (!centre(&dense, sphere, &centring_failure)) {
      last_reason = centring_failure;
      continue;
    }
    Points poly{base};
    const Points sight = lineOfSight(dense, sphere);
    poly.insert(poly.end(), sight.begin(), sight.end());
    poly.push_back(goal);
    auto valid = [&](const Points& p, RoundedPath* rounded) {
      *rounded = roundCorners(p, bend, options_.validity_resolution);
      if (!rounded->feasible) return false;
      for (const Eigen::Vector3d& q : rounded->samples) {
        if (checker_.sphereInCollision(q, sphere)) return false;
      }
      return true;
    };
    RoundedPath rounded;
    bool changed = true;
    while (changed && poly.size() > 4) {
      changed = false;
      for (std::size_t i = 2; i + 2 < poly.size(); ++i) {
        Points shorter = poly;
        shorter.erase(shorter.begin() + static_cast<std::ptrdiff_t>(i));
        RoundedPath r;
        if (valid(shorter, &r)) {
          poly = shorter;
          changed = true;
          break;
        }
      }
    }
    out.raw_path = poly;
    if (!valid(poly, &rounded)) {
      last_reason =
          rounded.feasible ? "the rounded tip path touches the world" : "no curvature-bounded rounding: " + rounded.why;
      continue;
    }

    // ---- spine in the mount frame: straight behind the base, the rounded path, a short run past the goal. ----
    const RoundedPath fine = roundCorners(poly, bend, options_.sample_spacing);
    const double behind = 0.55;  // m: the base line behind the arm (the feed travels 0.5 m)
    Points pts;
    const int n_behind = static_cast<int>(std::ceil(behind / options_.sample_spacing));
    for (int k = n_behind; k >= 1; --k) pts.push_back(mount_inv * (base - k * options_.sample_spacing * axis));
    const std::size_t base_index = pts.size();
    for (const Eigen::Vector3d& q : fine.samples) pts.push_back(mount_inv * q);
    const std::size_t goal_index = pts.size() - 1;
    const double beyond = 0.06;
    const int n_beyond = static_cast<int>(std::ceil(beyond / options_.sample_spacing));
    for (int k = 1; k <= n_beyond; ++k) pts.push_back(mount_inv * (goal + k * options_.sample_spacing * goal_x));
    // The samples are the control points (not interpolated): a cubic B-spline stays in the convex hull of its
    // control polygon and does not ring where an arc meets a line, so its curvature stays near 1 / the arc radius;
    // it lies within spacing^2 / (6 radius) (0.2 mm) of the rounded path and exactly on its straight parts.
    std::optional<CubicBSpline> spine;
    try {
      spine.emplace(pts);
    } catch (const snake_kinematics::BSplineError& e) {
      last_reason = std::string("spine: ") + e.what();
      continue;
    }
    const double u_base = spine->closestPoint(pts[base_index]).u;
    const double u_goal = spine->closestPoint(pts[goal_index]).u;
    const double kmax = maxCurvature(*spine, u_base, u_goal, 0.001);  // every millimetre
    if (kmax > 1.0 / options_.min_bend_radius) {
      std::ostringstream o;
      o << "spine bend radius " << 1.0 / kmax << " m below the minimum " << options_.min_bend_radius << " m";
      last_reason = o.str();
      bend *= 1.15;
      continue;
    }

    // ---- the arm on the spine at its start feed, then FTL to the goal, the whole body checked at every step. ----
    DofVector seed = request.start;
    const FtlResult placed = ftl_.place(*spine, seed);
    if (!placed.success()) {
      last_reason = std::string("the arm does not fit the spine at its start feed (") +
                    snake_kinematics::toString(placed.status) + (placed.joints_limited ? ", joint limit)" : ")");
      continue;
    }
    const DofVector pre = placed.solution;
    const int last_node = placed.nodes.count - 1;
    const double tip_distance = spine->arcLength(placed.nodes.u[last_node], u_goal);
    std::vector<DofVector> insertion;
    const std::string why = follow(*spine, mount, pre, tip_distance, &insertion);
    if (!why.empty()) {
      last_reason = why;
      continue;
    }
    const double travel = insertion.back()[snake_kinematics::kFeedIndex] - pre[snake_kinematics::kFeedIndex];
    const double straight = lead - rounded.tangent_length[1];
    if (travel > straight + 1e-3) {
      std::ostringstream o;
      o << "the base feeds " << travel << " m but the spine is straight for " << straight << " m only";
      last_reason = o.str();
      lead += travel - straight + options_.lead_in_margin;
      continue;
    }
    const Eigen::Isometry3d tip = mount * snake_kinematics::forwardKinematics(model_, insertion.back());
    const double goal_error = (tip.translation() - goal).norm();
    if (goal_error > options_.goal_tolerance) {
      std::ostringstream o;
      o << "FTL ends " << goal_error << " m from the goal";
      last_reason = o.str();
      continue;
    }
    spine_found = true;

    // ---- approach: joint-space interpolation from the start onto the spine, checked at every waypoint. ----
    std::vector<DofVector> approach{request.start};
    const DofVector delta = pre - request.start;
    const double biggest = delta.tail<snake_kinematics::kNumJoints>().cwiseAbs().maxCoeff();
    const int steps = std::max(1, static_cast<int>(std::ceil(biggest / options_.approach_step)));
    bool blocked = false;
    for (int k = 1; k <= steps && !blocked; ++k) {
      const DofVector x = request.start + delta * (static_cast<double>(k) / steps);
      if (checker_.checkBody(armLinkSegments(model_, mount, x, tool_length)).collision) blocked = true;
      approach.push_back(x);
    }
    if (blocked) {
      last_reason = "the move from the start onto the spine collides";
      continue;
    }

    out.spine = std::move(spine);
    out.tip_path = fine.samples;
    out.approach = std::move(approach);
    out.insertion = std::move(insertion);
    out.max_spine_curvature = kmax;
    out.goal_error = goal_error;
    out.goal_angle_error = std::acos(std::clamp(tip.linear().col(0).dot(goal_x), -1.0, 1.0));
    double clearance = kClearanceCap;
    for (const std::vector<DofVector>* list : {&out.approach, &out.insertion}) {
      for (const DofVector& x : *list) {
        clearance = std::min(clearance, checker_.clearance(armLinkSegments(model_, mount, x, tool_length), clearance));
        ++out.body_checks;
      }
    }
    out.min_clearance = clearance;
    return finish(InsertionStatus::kSuccess, "");
  }
  if (spine_found) return finish(InsertionStatus::kApproachBlocked, last_reason);
  return finish(InsertionStatus::kNoPath, last_reason);
}

}  // namespace snake_motion_planning
