/**
 * @file scene_cloud.h
 * @brief Test and bench helper: a scene file's surfaces (snake_world::tessellate of every object) sampled into the
 *        point clouds a depth camera would deliver from a given origin (faces turned away from it are left out; no
 *        occlusion), and the plate_behind_wall set-up used by the insertion test and bench_insertion.
 */
#ifndef SNAKE_MOTION_PLANNING_TEST_SCENE_CLOUD_H
#define SNAKE_MOTION_PLANNING_TEST_SCENE_CLOUD_H

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "snake_kinematics/kinematics.h"
#include "snake_motion_planning/world_model.h"
#include "snake_world/collision.h"
#include "snake_world/scene.h"

namespace snake_motion_planning {
namespace test {

/// @brief Axis-aligned box.
struct Box {
  Eigen::Vector3d lo, hi;
  bool contains(const Eigen::Vector3d& p) const {
    return (p.array() >= lo.array()).all() && (p.array() <= hi.array()).all();
  }
};

/**
 * @brief Points on the faces of @p objects inside @p region that face @p origin, about @p spacing apart.
 * @param objects scene objects (scene frame)  @param origin sensor origin  @param spacing m  @param region crop box
 */
inline std::vector<Eigen::Vector3d> sampleSurfaces(const std::vector<snake_world::SceneObject>& objects,
                                                   const Eigen::Vector3d& origin, double spacing, const Box& region,
                                                   double chord_tolerance = 1e-3) {
  std::vector<Eigen::Vector3d> out;
  for (const snake_world::SceneObject& object : objects) {
    snake_world::TriangleMesh mesh = snake_world::tessellate(object.shape, chord_tolerance);
    mesh.transform(object.pose);
    for (const Eigen::Vector3i& t : mesh.triangles) {
      const Eigen::Vector3d a = mesh.vertices[t[0]], b = mesh.vertices[t[1]], c = mesh.vertices[t[2]];
      const Eigen::Vector3d normal = (b - a).cross(c - a);
      if (normal.norm() < 1e-12) continue;
      const Eigen::Vector3d centroid = (a + b + c) / 3.0;
      if (normal.dot(origin - centroid) <= 0.0) continue;  // turned away from the sensor
      // Crop the triangle's bounding box first: most of a large face lies outside the region.
      const Eigen::Vector3d tlo = a.cwiseMin(b).cwiseMin(c), thi = a.cwiseMax(b).cwiseMax(c);
      if ((thi.array() < region.lo.array()).any() || (tlo.array() > region.hi.array()).any()) continue;
      const double edge = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
      const int n = std::max(1, static_cast<int>(std::ceil(edge / spacing)));
      for (int i = 0; i <= n; ++i) {
        for (int j = 0; i + j <= n; ++j) {
          const Eigen::Vector3d p = a + (b - a) * (static_cast<double>(i) / n) + (c - a) * (static_cast<double>(j) / n);
          if (region.contains(p)) out.push_back(p);
        }
      }
    }
  }
  return out;
}

/// @brief The plate_behind_wall set-up: world model, nominal arm mount and the standoff goal before the plate.
struct PlateBehindWall {
  snake_world::Scene scene;
  Eigen::Isometry3d goal =
      Eigen::Isometry3d::Identity();  ///< tool0 goal: the tool's end standoff before the plate, in line with the hole
  Eigen::Vector3d hole_centre = Eigen::Vector3d::Zero();  ///< centre of the hole on the wall's front face
  double hole_radius = 0.0;                               ///< m
  double wall_front_x = 0.0;                              ///< world x of the wall's front face
};

/**
 * @brief Loads plate_behind_wall.yaml and fills @p world from two views: the wall as seen from in front of it, and
 *        what lies behind it as seen through the hole (the merged model of the capture stage).
 * @param scenes_dir config/scenes  @param world the world model to fill
 * @param standoff m from the tool's end (tool0 + @p tool_length along its x) to the plate face
 * @param tool_length m beyond tool0 (CollisionOptions::tool_length, the probe)
 * @param block_hole true: a disc of points closes the hole (the "blocked opening" case)
 * @param at_plate_centre true: the goal faces the plate centre (45 mm below the hole axis) instead of the point of
 *        the plate in line with the hole
 */
inline PlateBehindWall loadPlateBehindWall(const std::string& scenes_dir, WorldModel* world, double standoff,
                                           double tool_length, bool block_hole = false, bool at_plate_centre = false) {
  PlateBehindWall s;
  s.scene = snake_world::loadScene(scenes_dir + "/plate_behind_wall.yaml");
  const std::vector<snake_world::SceneObject> objects = s.scene.objects();
  std::vector<snake_world::SceneObject> front, behind;
  for (const snake_world::SceneObject& o : objects) {
    if (o.shape.type == snake_world::ShapeType::kPlane) continue;  // the floor lies far below the arm
    if (o.shape.type == snake_world::ShapeType::kWallWithHole) {
      front.push_back(o);
      s.hole_radius = o.shape.hole_radius;
      const Eigen::Vector3d local(o.shape.hole_center.x(), o.shape.hole_center.y(), -0.5 * o.shape.size.z());
      s.hole_centre = o.pose * local;
      s.wall_front_x = s.hole_centre.x();
    } else {
      behind.push_back(o);
    }
  }
  const Box region{Eigen::Vector3d(0.9, -0.7, 0.45), Eigen::Vector3d(2.2, 0.7, 1.65)};
  const Eigen::Vector3d front_origin(s.wall_front_x - 0.45, 0.0, s.hole_centre.z() + 0.1);
  world->insertPointCloud(sampleSurfaces(front, front_origin, 0.003, region), front_origin);
  const Eigen::Vector3d behind_origin(s.wall_front_x + 0.15, 0.0, s.hole_centre.z());
  world->insertPointCloud(sampleSurfaces(behind, behind_origin, 0.003, region), behind_origin);
  if (block_hole) {
    std::vector<Eigen::Vector3d> disc;
    for (double y = -s.hole_radius; y <= s.hole_radius; y += 0.005) {
      for (double z = -s.hole_radius; z <= s.hole_radius; z += 0.005) {
        if (y * y + z * z <= s.hole_radius * s.hole_radius) disc.push_back(s.hole_centre + Eigen::Vector3d(0, y, z));
      }
    }
    world->insertPointCloud(disc, front_origin);
  }
  const snake_world::Specimen& plate = s.scene.specimen;
  // The plate frame: z into the material, origin at the centre of the front face.  The goal faces the point of the
  // front face in line with the hole's axis (45 mm above the plate centre, inside the 200 mm plate).
  const Eigen::Vector3d into = plate.pose.linear().col(2);
  const Eigen::Vector3d centre = plate.pose.translation();
  const Eigen::Vector3d face = at_plate_centre ? centre : s.hole_centre + (centre - s.hole_centre).dot(into) * into;
  s.goal.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitX(), into).toRotationMatrix();
  s.goal.translation() = face - (standoff + tool_length) * into;
  return s;
}

/// Nominal robot base x in odom for plate_behind_wall: the straight arm's probe ends 73 mm before the wall.
constexpr double kNominalBaseX = -0.05;

/// @brief base_link at (x, y, yaw) in odom.
inline Eigen::Isometry3d basePose(double x, double y, double yaw) {
  Eigen::Isometry3d base = Eigen::Isometry3d::Identity();
  base.translation() = Eigen::Vector3d(x, y, 0.0);
  base.linear() = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return base;
}

/// @brief arm_mount in the world for the robot base at (x, y, yaw) in odom (arm.yaml mount: base_link -> arm_mount).
inline Eigen::Isometry3d mountFor(const Eigen::Isometry3d& base_to_mount, double x, double y, double yaw) {
  return basePose(x, y, yaw) * base_to_mount;
}

/// @brief Ground truth along a motion: the collision monitor's model (snake_world::CollisionWorld on the scene
///        itself, not the perceived world), the tool added as one more cylinder.
struct TruthCheck {
  int contacts = 0;           ///< configurations in which some link touches a scene object
  double min_distance = 1e9;  ///< m, smallest link-object separation
};

inline TruthCheck checkAgainstScene(const snake_world::CollisionWorld& truth, const snake_kinematics::ArmModel& model,
                                    const Eigen::Isometry3d& base, const std::vector<snake_kinematics::DofVector>& path,
                                    double tool_length) {
  TruthCheck out;
  for (const snake_kinematics::DofVector& x : path) {
    std::vector<snake_world::LinkCylinder> links = snake_world::armCylinders(model, base, x);
    if (tool_length > 0.0) {
      const Eigen::Isometry3d tool = base * model.mount * snake_kinematics::forwardKinematics(model, x);
      links.push_back(
          {"tool", tool.translation(), tool * Eigen::Vector3d(tool_length, 0.0, 0.0), 0.5 * model.link_diameter});
    }
    const snake_world::CollisionReport r = truth.check(links);
    if (r.in_collision) ++out.contacts;
    out.min_distance = std::min(out.min_distance, r.min_distance);
  }
  return out;
}

}  // namespace test
}  // namespace snake_motion_planning

#endif  // SNAKE_MOTION_PLANNING_TEST_SCENE_CLOUD_H
