/**
 * @file capture_io.h
 * @brief A capture on disk, so it can be registered again offline from the files alone: one binary PCD per view
 *        (optical frame, organised when captured so, NaN kept), the merged model as PCD (world frame), and a pose
 *        file `poses.txt`:
 *
 * @code
 * # comments
 * frame odom                                   # the world frame of the poses
 * hand_eye x y z qx qy qz qw                   # tool0_T_optical the FK poses were made with
 * view <id> <file> <used 0|1> <FK world_T_optical: x y z qx qy qz qw> <registered: x y z qx qy qz qw> [reason]
 * @endcode
 */
#pragma once

#include <Eigen/Geometry>
#include <string>
#include <vector>

#include "snake_vision/registration.h"
#include "snake_vision/surface.h"

namespace snake_vision {

/** @brief A capture: its views and the frames they are in. */
struct Capture {
  std::string frame = "odom";                                  ///< world frame of the poses
  Eigen::Isometry3d hand_eye = Eigen::Isometry3d::Identity();  ///< tool0_T_optical of the FK poses
  std::vector<CapturedView> views;                             ///< clouds, FK and registered poses, used, reason
  Cloud::Ptr merged;                                           ///< merged model (world frame), may be null
};

/**
 * @brief Writes the capture into directory @p dir (created if missing): <id>.pcd per view, merged.pcd when
 *        capture.merged is set, poses.txt. @throws std::runtime_error naming the file that cannot be written
 */
void writeCapture(const std::string& dir, const Capture& capture);

/**
 * @brief Reads a capture written by writeCapture (merged.pcd if present).
 * @throws std::runtime_error naming the file and line of the problem
 */
Capture readCapture(const std::string& dir);

/**
 * @brief Writes the part model beside a capture in @p dir (created if missing): `part.pcd` (the segmented part,
 *        world frame), `surface.ply` (the fitted surface as a triangle mesh with normals, world frame, m) and
 *        `surface.yaml` (base shape, origin, axes, radius, parameter range, fit residuals).
 * @throws std::runtime_error naming the file that cannot be written
 */
void writePartModel(const std::string& dir, const Cloud& part, const BSplineSurface& surface, const FitReport& fit,
                    const SurfaceMesh& mesh, const std::string& frame);

/**
 * @brief How far the point of @p cloud farthest from @p reference lies from its nearest point there, m (how two
 *        models of the same capture compare); infinity when @p reference is empty and @p cloud is not, 0 when
 *        @p cloud is empty.
 */
double farthestFrom(const Cloud& cloud, const Cloud& reference);

/** @brief Copies the registration's outcome (poses, used, reason) into the capture's views. */
void applyRegistration(const RegistrationResult& result, Capture* capture);

}  // namespace snake_vision
