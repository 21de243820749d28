/**
 * @file collision.h
 * @brief Collision monitor core: the snake arm as a chain of cylinders (forward kinematics from snake_kinematics)
 *        checked with FCL against every collidable solid of a Scene.
 *
 * Not modelled: self-collision between links, the drive unit and base, the probe and camera on the tool.
 */
#ifndef SNAKE_WORLD_COLLISION_H
#define SNAKE_WORLD_COLLISION_H

#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "snake_kinematics/arm_model.h"
#include "snake_world/scene.h"

namespace snake_world {

/// @brief One arm link as a flat-ended cylinder between two points.
struct LinkCylinder {
  std::string name;                                 ///< "snake_link_<i>" (the frame the segment starts at) or "tool0"
  Eigen::Vector3d start = Eigen::Vector3d::Zero();  ///< axis start, scene frame, m
  Eigen::Vector3d end = Eigen::Vector3d::Zero();    ///< axis end, scene frame, m
  double radius = 0.0;                              ///< m
};

/**
 * @brief The arm's link cylinders: one per non-degenerate segment between consecutive frames
 *        snake_link_0 .. snake_link_16, tool0 (feed included), radius = link_diameter / 2.
 * @param model arm model (mount pose base_link -> arm_mount, D-H rows, link diameter)
 * @param world_T_base pose of base_link in the scene frame
 * @param x feed (m) and snake_joint_1..16 (rad)
 */
std::vector<LinkCylinder> armCylinders(const snake_kinematics::ArmModel& model, const Pose& world_T_base,
                                       const snake_kinematics::DofVector& x);

/**
 * @brief The link cylinders through given frame origins: the segment from origin i to origin i + 1 is link
 *        "snake_link_<min(i, 16)>"; zero-length segments (snake_link_0 and snake_link_1 share their origin) are
 *        skipped. armCylinders() is this on the forward kinematics; the collision monitor also uses it on the
 *        simulated true arm's frames (tf sim/snake_link_0 .. 16, sim/tool0), which carry the plant's errors.
 * @param origins the origins of snake_link_0 .. snake_link_16 and tool0, in the scene frame (m)
 * @param radius cylinder radius (m)
 */
std::vector<LinkCylinder> cylindersThroughOrigins(const std::vector<Eigen::Vector3d>& origins, double radius);

/// @brief Clearance between one link and one scene object.
struct LinkContact {
  std::string link;                                           ///< link name
  std::string object;                                         ///< scene object name
  bool collision = false;                                     ///< the two solids intersect
  double distance = 0.0;                                      ///< m, separation (0 when in collision)
  Eigen::Vector3d point_on_link = Eigen::Vector3d::Zero();    ///< nearest point, scene frame (when separated)
  Eigen::Vector3d point_on_object = Eigen::Vector3d::Zero();  ///< nearest point, scene frame (when separated)
};

/// @brief Result of one check.
struct CollisionReport {
  bool in_collision = false;          ///< any link touches any object
  double min_distance = 0.0;          ///< m, smallest separation over all pairs (0 when in collision)
  std::vector<LinkContact> contacts;  ///< every colliding pair
  LinkContact closest;                ///< the pair with the smallest separation
  std::size_t pairs = 0;              ///< number of link-object pairs checked
};

/**
 * @brief FCL collision world built once from a Scene.  Boxes, cylinders and spheres are FCL primitives, planes
 *        half-spaces (solid behind the plane's -z side), tubes, walls with holes and meshes OBBRSS BVH meshes.
 *        Objects with collision: false are left out.
 */
class CollisionWorld {
 public:
  /**
   * @brief Builds the FCL objects.
   * @param scene the world (its frame is the frame of every LinkCylinder)
   */
  explicit CollisionWorld(const Scene& scene);
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;

  /// @brief Names of the collidable objects, in check order.
  std::vector<std::string> objectNames() const;

  /**
   * @brief Checks every link against every object: collision flags and separations.
   * @param links arm cylinders in the scene frame (see armCylinders())
   */
  CollisionReport check(const std::vector<LinkCylinder>& links) const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace snake_world

#endif  // SNAKE_WORLD_COLLISION_H
