/**
 * @file ray_scene.h
 * @brief The one Embree 3 ray-casting scene of a Scene, shared by the simulated sensors (the depth camera, the 2-D
 *        lidar) and by tests that ask what is visible from where.  Embree stays behind this header: the sensors that
 *        trace packets of rays reach its handles through the library's internal src/embree_scene.h.
 */
#ifndef SNAKE_WORLD_RAY_SCENE_H
#define SNAKE_WORLD_RAY_SCENE_H

#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "snake_world/scene.h"

namespace snake_world {

/// @brief The first surface a ray meets.
struct RayHit {
  bool hit = false;                                  ///< false: nothing within the ray's reach
  double distance = 0.0;                             ///< m, along the (unit) direction
  Eigen::Vector3d normal = Eigen::Vector3d::Zero();  ///< unit geometric normal of the surface hit (either side)
  int object = -1;                                   ///< index into Scene::objects() of the solid hit, -1 if none
};

/**
 * @brief Embree BVH of every solid of a scene (Scene::objects(), in the scene frame): spheres are intersected
 *        exactly, every other solid as its tessellation at the scene's chord tolerance.  Built once; casting is
 *        thread-safe (const).
 */
class RayScene {
 public:
  /**
   * @brief Builds the BVH.
   * @param scene the world (its frame is the frame of every ray)
   * @throws WorldError when Embree fails
   */
  explicit RayScene(const Scene& scene);
  ~RayScene();
  RayScene(const RayScene&) = delete;
  RayScene& operator=(const RayScene&) = delete;

  /// @brief Number of triangles in the BVH.
  std::size_t triangleCount() const { return triangles_; }
  /// @brief Names of the solids, indexed as RayHit::object (Scene::objects() order).
  const std::vector<std::string>& objectNames() const { return names_; }

  /**
   * @brief Casts one ray.  Surfaces at any distance in [0, @p max_distance] count (nothing near is skipped).
   * @param origin ray origin, scene frame  @param direction unit direction, scene frame
   * @param max_distance m, the ray's reach
   */
  RayHit cast(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double max_distance) const;

  /// @brief The Embree handles (defined in the library's src/embree_scene.h, for packet tracing).
  struct Native;
  /// @brief The Embree handles.
  const Native& native() const { return *native_; }

 private:
  std::unique_ptr<Native> native_;
  std::size_t triangles_ = 0;
  std::vector<std::string> names_;
};

}  // namespace snake_world

#endif  // SNAKE_WORLD_RAY_SCENE_H
