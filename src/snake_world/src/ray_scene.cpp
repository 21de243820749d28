#include "snake_world/ray_scene.h"

#include <string>

#include "embree_scene.h"

namespace snake_world {

namespace {

void checkDevice(RTCDevice device, const char* what) {
  const RTCError e = rtcGetDeviceError(device);
  if (e != RTC_ERROR_NONE) {
    throw WorldError(std::string("Embree: ") + what + " failed (error " + std::to_string(e) + ")");
  }
}

}  // namespace

RayScene::RayScene(const Scene& scene) : native_(std::make_unique<Native>()) {
  native_->device = rtcNewDevice(nullptr);
  if (native_->device == nullptr) throw WorldError("Embree: rtcNewDevice failed");
  native_->scene = rtcNewScene(native_->device);
  rtcSetSceneBuildQuality(native_->scene, RTC_BUILD_QUALITY_HIGH);
  const std::vector<SceneObject> objects = scene.objects();
  for (std::size_t index = 0; index < objects.size(); ++index) {
    const SceneObject& object = objects[index];
    names_.push_back(object.name);
    RTCGeometry geometry = nullptr;
    if (object.shape.type == ShapeType::kSphere) {
      geometry = rtcNewGeometry(native_->device, RTC_GEOMETRY_TYPE_SPHERE_POINT);
      auto* v = static_cast<float*>(
          rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT4, 4 * sizeof(float), 1));
      const Eigen::Vector3d c = object.pose.translation();
      v[0] = static_cast<float>(c.x());
      v[1] = static_cast<float>(c.y());
      v[2] = static_cast<float>(c.z());
      v[3] = static_cast<float>(object.shape.radius);
    } else {
      TriangleMesh mesh = tessellate(object.shape, scene.chord_tolerance);
      mesh.transform(object.pose);
      geometry = rtcNewGeometry(native_->device, RTC_GEOMETRY_TYPE_TRIANGLE);
      auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3,
                                                            3 * sizeof(float), mesh.vertices.size()));
      for (std::size_t i = 0; i < mesh.vertices.size(); ++i) {
        for (int j = 0; j < 3; ++j) v[3 * i + j] = static_cast<float>(mesh.vertices[i][j]);
      }
      auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(geometry, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3,
                                                               3 * sizeof(unsigned), mesh.triangles.size()));
      for (std::size_t i = 0; i < mesh.triangles.size(); ++i) {
        for (int j = 0; j < 3; ++j) t[3 * i + j] = static_cast<unsigned>(mesh.triangles[i][j]);
      }
      triangles_ += mesh.triangles.size();
    }
    checkDevice(native_->device, "geometry creation");
    rtcCommitGeometry(geometry);
    // Geometry id = object index, so a hit names its solid.
    rtcAttachGeometryByID(native_->scene, geometry, static_cast<unsigned>(index));
    rtcReleaseGeometry(geometry);
  }
  rtcCommitScene(native_->scene);
  checkDevice(native_->device, "scene commit");
}

RayScene::~RayScene() = default;

RayHit RayScene::cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_distance) const {
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  RTCRayHit rh;
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(direction.x());
  rh.ray.dir_y = static_cast<float>(direction.y());
  rh.ray.dir_z = static_cast<float>(direction.z());
  rh.ray.tnear = 0.0f;
  rh.ray.tfar = static_cast<float>(max_distance);
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0.0f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(native_->scene, &context, &rh);
  RayHit out;
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return out;
  out.hit = true;
  out.distance = rh.ray.tfar;
  const Eigen::Vector3d n(rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z);
  const double norm = n.norm();
  out.normal = norm > 0.0 ? Eigen::Vector3d(n / norm) : Eigen::Vector3d::Zero();
  out.object = static_cast<int>(rh.hit.geomID);
  return out;
}

}  // namespace snake_world
