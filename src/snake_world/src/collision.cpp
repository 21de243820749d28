#include "snake_world/collision.h"

#include <limits>

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/math/bv/OBBRSS.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/distance.h>

#include "snake_kinematics/kinematics.h"

namespace snake_world {

std::vector<LinkCylinder> armCylinders(const snake_kinematics::ArmModel& model, const Pose& world_T_base,
                                       const snake_kinematics::DofVector& x) {
  snake_kinematics::LinkFrames frames;
  snake_kinematics::linkFrames(model, x, &frames);
  const Pose world_T_mount = world_T_base * model.mount;
  std::vector<Eigen::Vector3d> origins;
  origins.reserve(snake_kinematics::kNumFrames);
  for (int i = 0; i < snake_kinematics::kNumFrames; ++i) origins.push_back(world_T_mount * frames[i].translation());
  return cylindersThroughOrigins(origins, 0.5 * model.link_diameter);
}

std::vector<LinkCylinder> cylindersThroughOrigins(const std::vector<Eigen::Vector3d>& origins, double radius) {
  std::vector<LinkCylinder> out;
  for (std::size_t i = 0; i + 1 < origins.size(); ++i) {
    const Eigen::Vector3d& a = origins[i];
    const Eigen::Vector3d& b = origins[i + 1];
    if ((b - a).norm() < 1e-9) continue;  // a_0 = 0: snake_link_0 and snake_link_1 share their origin
    LinkCylinder c;
    // The segment from frame i to frame i + 1 is rigid with link i (the last frame is tool0, fixed to link 16).
    c.name = "snake_link_" + std::to_string(std::min(static_cast<int>(i), snake_kinematics::kNumJoints));
    c.start = a;
    c.end = b;
    c.radius = radius;
    out.push_back(c);
  }
  return out;
}

struct CollisionWorld::Impl {
  std::vector<std::string> names;
  std::vector<std::unique_ptr<fcl::CollisionObjectd>> objects;
};

namespace {

fcl::Transform3d toFcl(const Pose& pose) {
  fcl::Transform3d t = fcl::Transform3d::Identity();
  t.linear() = pose.linear();
  t.translation() = pose.translation();
  return t;
}

std::shared_ptr<fcl::CollisionGeometryd> meshGeometry(const TriangleMesh& mesh) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Vector3d> points(mesh.vertices.begin(), mesh.vertices.end());
  std::vector<fcl::Triangle> triangles;
  triangles.reserve(mesh.triangles.size());
  for (const Eigen::Vector3i& t : mesh.triangles) triangles.emplace_back(t[0], t[1], t[2]);
  model->beginModel(static_cast<int>(triangles.size()), static_cast<int>(points.size()));
  model->addSubModel(points, triangles);
  model->endModel();
  return model;
}

}  // namespace

CollisionWorld::CollisionWorld(const Scene& scene) : impl_(std::make_unique<Impl>()) {
  // A plane is a 20 mm slab behind its surface: FCL's half-space has no distance query against cylinders.
  constexpr double kPlaneSlab = 0.02;
  for (const SceneObject& object : scene.objects()) {
    if (!object.collision) continue;
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    Pose pose = object.pose;
    const Shape& s = object.shape;
    switch (s.type) {
      case ShapeType::kBox: geometry = std::make_shared<fcl::Boxd>(s.size); break;
      case ShapeType::kCylinder: geometry = std::make_shared<fcl::Cylinderd>(s.radius, s.length); break;
      case ShapeType::kSphere: geometry = std::make_shared<fcl::Sphered>(s.radius); break;
      case ShapeType::kPlane:
        geometry = std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), kPlaneSlab);
        pose = pose * Eigen::Translation3d(0.0, 0.0, -0.5 * kPlaneSlab);
        break;
      case ShapeType::kTube:
      case ShapeType::kWallWithHole:
      case ShapeType::kMesh: geometry = meshGeometry(tessellate(s, scene.chord_tolerance)); break;
    }
    impl_->objects.push_back(std::make_unique<fcl::CollisionObjectd>(geometry, toFcl(pose)));
    impl_->names.push_back(object.name);
  }
}

CollisionWorld::~CollisionWorld() = default;

std::vector<std::string> CollisionWorld::objectNames() const { return impl_->names; }

CollisionReport CollisionWorld::check(const std::vector<LinkCylinder>& links) const {
  CollisionReport report;
  report.min_distance = std::numeric_limits<double>::infinity();
  report.closest.distance = report.min_distance;
  for (const LinkCylinder& link : links) {
    const Eigen::Vector3d axis = link.end - link.start;
    Pose pose = Pose::Identity();
    pose.translation() = 0.5 * (link.start + link.end);
    pose.linear() = Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), axis).toRotationMatrix();
    fcl::CollisionObjectd cylinder(std::make_shared<fcl::Cylinderd>(link.radius, axis.norm()), toFcl(pose));
    for (std::size_t k = 0; k < impl_->objects.size(); ++k) {
      const fcl::CollisionObjectd& object = *impl_->objects[k];
      LinkContact contact;
      contact.link = link.name;
      contact.object = impl_->names[k];
      fcl::CollisionRequestd request;
      fcl::CollisionResultd result;
      fcl::collide(&cylinder, &object, request, result);
      contact.collision = result.isCollision();
      if (!contact.collision) {
        fcl::DistanceRequestd distance_request(true);
        fcl::DistanceResultd distance_result;
        fcl::distance(&cylinder, &object, distance_request, distance_result);
        contact.distance = std::max(0.0, distance_result.min_distance);
        contact.point_on_link = distance_result.nearest_points[0];
        contact.point_on_object = distance_result.nearest_points[1];
      } else {
        report.in_collision = true;
        report.contacts.push_back(contact);
      }
      ++report.pairs;
      if (contact.distance < report.min_distance) {
        report.min_distance = contact.distance;
        report.closest = contact;
      }
    }
  }
  return report;
}

}  // namespace snake_world
