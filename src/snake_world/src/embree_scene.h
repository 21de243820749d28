/**
 * @file embree_scene.h
 * @brief Internal to the snake_world library: the Embree handles behind RayScene, for the sensors that trace
 *        packets of rays (the depth camera).  Not installed.
 */
#ifndef SNAKE_WORLD_SRC_EMBREE_SCENE_H
#define SNAKE_WORLD_SRC_EMBREE_SCENE_H

#include <embree3/rtcore.h>

#include "snake_world/ray_scene.h"

namespace snake_world {

/// @brief Device and committed scene; released in this order's reverse.
struct RayScene::Native {
  RTCDevice device = nullptr;  ///< the Embree device
  RTCScene scene = nullptr;    ///< the committed BVH
  ~Native() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

}  // namespace snake_world

#endif  // SNAKE_WORLD_SRC_EMBREE_SCENE_H
