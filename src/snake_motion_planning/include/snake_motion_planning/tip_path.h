/**
 * @file tip_path.h
 * @brief Curvature-bounded tip paths: corners of a polyline rounded by circular arcs of a given radius (so the path
 *        is tangent-continuous and its curvature never exceeds 1 / radius), sampling, and the curvature check of a
 *        B-spline spine.  Pure geometry (Eigen only).
 */
#ifndef SNAKE_MOTION_PLANNING_TIP_PATH_H
#define SNAKE_MOTION_PLANNING_TIP_PATH_H

#include <string>
#include <vector>

#include <Eigen/Core>

#include "snake_kinematics/bspline.h"

namespace snake_motion_planning {

using Points = std::vector<Eigen::Vector3d>;

/// @brief A polyline with its corners rounded: the first and last point kept, each interior vertex replaced by an arc.
struct RoundedPath {
  bool feasible = false;               ///< false: two neighbouring arcs overlap on a leg (the polyline is too tight)
  std::string why;                     ///< the reason when not feasible
  Points samples;                      ///< points along the path, at most the requested spacing apart, ends included
  std::vector<double> tangent_length;  ///< per polyline vertex: how far its arc starts before it (0 at the ends)
  double length = 0.0;                 ///< m, arc length of the rounded path
};

/**
 * @brief Rounds every interior vertex of @p polyline with a circular arc of @p radius tangent to both legs.
 *        Feasible when, on every leg, the tangent lengths radius * tan(turn / 2) of its two ends fit into it and no
 *        turn exceeds @p max_turn.
 * @param polyline at least 2 finite points, consecutive points distinct
 * @param radius arc radius, m (> 0)
 * @param spacing largest distance between samples, m (> 0)
 * @param max_turn largest turn at one vertex, rad
 */
RoundedPath roundCorners(const Points& polyline, double radius, double spacing, double max_turn = 2.6);

/**
 * @brief Largest curvature of @p curve over the parameter range [u0, u1], sampled every @p step of arc length.
 * @param[out] at if not null, the parameter where it was found
 */
double maxCurvature(const snake_kinematics::CubicBSpline& curve, double u0, double u1, double step,
                    double* at = nullptr);

/// @brief Largest discrete curvature of a sampled polyline (turn angle over mean leg length at each vertex), 1/m.
double maxDiscreteCurvature(const Points& samples);

}  // namespace snake_motion_planning

#endif  // SNAKE_MOTION_PLANNING_TIP_PATH_H
