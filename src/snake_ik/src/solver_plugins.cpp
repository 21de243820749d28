// The three IK solver plugins: thin adapters from IkRequest/IkReply to the ROS-free solvers of snake_kinematics.
#include <chrono>
#include <cmath>
#include <exception>
#include <memory>

#include <snake_common/options.h>
#include <pluginlib/class_list_macros.hpp>

#include "snake_ik/conversions.h"
#include "snake_ik/ik_solver_plugin.h"
#include "snake_kinematics/differential_ik.h"
#include "snake_kinematics/ftl.h"
#include "snake_kinematics/hybrid_ik.h"
#include "snake_kinematics/kinematics.h"
#include "snake_kinematics/spine.h"

namespace snake_ik {
namespace sk = snake_kinematics;

namespace {

constexpr double kDefaultPositionTolerance = 0.05e-3;
constexpr double kDefaultOrientationTolerance = 0.05 * M_PI / 180.0;

bool isRigid(const sk::Pose& p) {
  if (!p.matrix().allFinite()) return false;
  const Eigen::Matrix3d& r = p.linear();
  return (r.transpose() * r - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff() < 1e-9 && r.determinant() > 0.0;
}

bool validTolerance(double v) { return std::isfinite(v) && v >= 0.0; }

/// Common part of the plugins: model, parameters, input checks, defaults, timing and errors by FK.
class SolverPluginBase : public IkSolverPlugin {
 public:
  void initialize(const std::string& arm_yaml, const ros::NodeHandle& params) override {
    try {
      model_ = sk::loadArmModel(arm_yaml);
    } catch (const snake_common::OptionsError& e) {
      throw PluginInitError(e.keyPath().empty() ? arm_yaml : e.keyPath(), e.what());
    }
    int max_iterations = max_iterations_;
    if (params.getParam("max_iterations", max_iterations) && max_iterations < 1) {
      throw PluginInitError("max_iterations", "must be >= 1, got " + std::to_string(max_iterations));
    }
    max_iterations_ = max_iterations;
    loadParameters(params);
    initialized_ = true;
  }

  IkReply solve(const IkRequest& request) const override {
    const auto start = std::chrono::steady_clock::now();
    IkReply reply;
    reply.solution = request.seed;
    if (!initialized_) {
      reply.message = "initialize() was not called";
    } else if (!isRigid(request.target)) {
      reply.message = "target is not a finite rigid transform";
    } else if (!request.seed.allFinite() || !model_.withinLimits(request.seed)) {
      reply.message = "seed is not finite or outside the joint / feed limits";
    } else if (!validTolerance(request.position_tolerance) || !validTolerance(request.orientation_tolerance) ||
               !validTolerance(request.timeout)) {
      reply.message = "tolerances and timeout must be finite and >= 0";
    } else {
      IkRequest resolved = request;
      if (resolved.position_tolerance == 0.0) resolved.position_tolerance = kDefaultPositionTolerance;
      if (resolved.orientation_tolerance == 0.0) resolved.orientation_tolerance = kDefaultOrientationTolerance;
      try {
        reply = solveResolved(resolved);
      } catch (const std::exception& e) {
        // Typed library errors (a spine that cannot be built, invalid options) end at this edge.
        reply = IkReply();
        reply.solution = request.seed;
        reply.status = snake_msgs::IkStatus::INVALID_INPUT;
        reply.message = e.what();
      }
      const sk::Pose reached = sk::forwardKinematics(model_, reply.solution);
      reply.position_error = (reached.translation() - request.target.translation()).norm();
      reply.orientation_error = sk::rotationDistance(reached, request.target);
    }
    reply.solve_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return reply;
  }

 protected:
  /// Reads the plugin's own parameters; throws PluginInitError naming the key.
  virtual void loadParameters(const ros::NodeHandle& params) { (void)params; }
  /// Solves a validated request with its defaults filled in; errors are measured by the caller.
  virtual IkReply solveResolved(const IkRequest& request) const = 0;

  sk::DifferentialIkOptions differentialOptions(sk::DifferentialIkOptions o, const IkRequest& request) const {
    o.joint_weights = model_.defaultWeights().tail<sk::kNumJoints>();
    o.position_tolerance = request.position_tolerance;
    o.orientation_tolerance = request.orientation_tolerance;
    o.timeout = request.timeout;
    o.max_iterations = max_iterations_;
    o.record_path = false;
    return o;
  }

  /// The request's spine, or the seed's own (then *nodes receives the seed's node parameters; else count = 0).
  sk::CubicBSpline spineOf(const IkRequest& request, sk::FtlNodes* nodes) const {
    *nodes = sk::FtlNodes();
    return request.spine ? *request.spine
                         : sk::spineFromConfiguration(model_, request.seed, sk::SpineExtension(), nodes);
  }

  static double positiveParam(const ros::NodeHandle& params, const std::string& key, double value) {
    if (params.getParam(key, value) && !(std::isfinite(value) && value > 0.0)) {
      throw PluginInitError(key, "must be > 0, got " + std::to_string(value));
    }
    return value;
  }

  sk::ArmModel model_;
  int max_iterations_ = 200;  // thesis value
  bool initialized_ = false;
};

IkReply fromIkResult(const sk::IkResult& r) {
  IkReply reply;
  reply.status = toMsgStatus(r.status);
  reply.solution = r.solution;
  reply.iterations = static_cast<uint32_t>(std::max(0, r.iterations));
  reply.spine_joints = r.spine_joints;
  if (!r.success()) reply.message = sk::toString(r.status);
  return reply;
}

}  // namespace

/// Algorithm 2 on the feed and all 16 joints.
class PseudoInversePlugin : public SolverPluginBase {
 public:
  std::string solverName() const override { return "pseudo_inverse"; }

 protected:
  IkReply solveResolved(const IkRequest& request) const override {
    const sk::DifferentialIkOptions o =
        differentialOptions(sk::DifferentialIkOptions::withModelWeights(model_), request);
    const sk::DifferentialIkSolver solver(model_, o);
    return fromIkResult(solver.solve(request.target, request.seed));
  }
};

/// Algorithm 3: feeds the arm along the spine to the spine point closest to the target.
class FtlPlugin : public SolverPluginBase {
 public:
  std::string solverName() const override { return "ftl"; }

 protected:
  void loadParameters(const ros::NodeHandle& params) override {
    feed_gain_ = positiveParam(params, "feed_gain", feed_gain_);
  }

  IkReply solveResolved(const IkRequest& request) const override {
    sk::FtlOptions o;
    o.feed_gain = feed_gain_;
    o.max_base_iterations = max_iterations_;
    // The arm's pose follows from where its nodes sit on the spine: keep them well inside the requested tolerance.
    o.tip_tolerance = std::min(o.tip_tolerance, 0.1 * request.position_tolerance);
    o.intersection_tolerance = std::min(o.intersection_tolerance, 0.1 * request.position_tolerance);
    const sk::FtlSolver ftl(model_, o);
    sk::FtlNodes nodes;
    const sk::CubicBSpline spine = spineOf(request, &nodes);

    IkReply reply;
    reply.solution = request.seed;
    const sk::FtlResult placed = ftl.place(spine, request.seed, sk::kNumSegments, nodes.count ? &nodes : nullptr);
    if (placed.status == sk::FtlStatus::kSpineEnd || placed.status == sk::FtlStatus::kInvalidInput) {
      reply.status = snake_msgs::IkStatus::INVALID_INPUT;
      reply.message = "the seed cannot be placed on the spine";
      return reply;
    }
    const sk::CurveHit goal = spine.closestPoint(request.target.translation());
    if (goal.residual > request.position_tolerance) {
      reply.status = snake_msgs::IkStatus::UNREACHABLE;
      reply.message = "target is " + std::to_string(goal.residual * 1e3) + " mm off the spine";
      return reply;
    }
    const double distance = spine.arcLength(placed.nodes.u[sk::kNumSegments - 1], goal.u);
    const sk::FtlResult moved = ftl.advance(spine, placed.solution, distance, sk::kNumSegments, &placed.nodes);
    reply.status = toMsgStatus(moved.status);
    reply.solution = moved.solution;
    reply.iterations = static_cast<uint32_t>(moved.base_iterations);
    if (!moved.success()) {
      reply.message = std::string("FTL: ") + sk::toString(moved.status);
      return reply;
    }
    const sk::Pose reached = sk::forwardKinematics(model_, moved.solution);
    const double ori = sk::rotationDistance(reached, request.target);
    const double pos = (reached.translation() - request.target.translation()).norm();
    if (pos > request.position_tolerance || ori > request.orientation_tolerance) {
      reply.status = snake_msgs::IkStatus::UNREACHABLE;
      reply.message = "advancing along the spine reaches the target point but not its pose (" +
                      std::to_string(pos * 1e3) + " mm, " + std::to_string(ori * 180.0 / M_PI) + " deg off)";
    }
    return reply;
  }

 private:
  double feed_gain_ = sk::FtlOptions().feed_gain;
};

/// Algorithm 4: joints 1..m on the spine as one virtual joint, joints m+1..16 by the weighted pseudo-inverse.
class HybridPlugin : public SolverPluginBase {
 public:
  std::string solverName() const override { return "hybrid"; }

 protected:
  void loadParameters(const ros::NodeHandle& params) override {
    int m = options_.spine_joints;
    if (params.getParam("spine_joints", m) && (m < 2 || m > sk::kNumJoints - 2 || m % 2 != 0)) {
      throw PluginInitError("spine_joints", "must be even and in [2, 14], got " + std::to_string(m));
    }
    options_.spine_joints = m;
    int keep = options_.min_spine_joints;
    if (params.getParam("min_spine_joints", keep) && (keep < 0 || keep > m || keep % 2 != 0)) {
      throw PluginInitError("min_spine_joints", "must be even and in [0, spine_joints = " + std::to_string(m) +
                                                    "], got " + std::to_string(keep));
    }
    options_.min_spine_joints = keep;
    options_.virtual_weight = positiveParam(params, "virtual_weight", options_.virtual_weight);
    options_.ftl.feed_gain = positiveParam(params, "feed_gain", options_.ftl.feed_gain);
  }

  IkReply solveResolved(const IkRequest& request) const override {
    sk::HybridIkOptions o = options_;
    o.ik = differentialOptions(o.ik, request);
    if (request.spine_joints != 0) {
      if (request.spine_joints < 2 || request.spine_joints > sk::kNumJoints - 2 || request.spine_joints % 2 != 0) {
        IkReply bad;
        bad.message =
            "spine_joints: must be even and in [2, 14] (0: the solver's), got " + std::to_string(request.spine_joints);
        return bad;
      }
      o.spine_joints = o.min_spine_joints = request.spine_joints;
    }
    const sk::HybridIkSolver solver(model_, o);
    sk::FtlNodes nodes;
    const sk::CubicBSpline spine = spineOf(request, &nodes);
    return fromIkResult(solver.solve(spine, request.target, request.seed, nodes.count ? &nodes : nullptr));
  }

 private:
  sk::HybridIkOptions options_;
};

}  // namespace snake_ik

PLUGINLIB_EXPORT_CLASS(snake_ik::PseudoInversePlugin, snake_ik::IkSolverPlugin)
PLUGINLIB_EXPORT_CLASS(snake_ik::FtlPlugin, snake_ik::IkSolverPlugin)
PLUGINLIB_EXPORT_CLASS(snake_ik::HybridPlugin, snake_ik::IkSolverPlugin)
