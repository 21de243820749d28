/**
 * @file depth_camera.h
 * @brief Simulated D435-class depth camera: Embree 3 ray casting of a Scene from the camera pose, pinhole
 *        intrinsics from the field of view, the stereo depth-noise model and grazing-angle dropouts.
 *
 * Output is an organised cloud in the optical frame (z forward, x right, y down), NaN where no return.
 */
#ifndef SNAKE_WORLD_DEPTH_CAMERA_H
#define SNAKE_WORLD_DEPTH_CAMERA_H

#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Geometry>

#include "snake_world/ray_scene.h"
#include "snake_world/scene.h"

namespace snake_world {

/// @brief Camera parameters; validate() names the offending key.
struct CameraOptions {
  int width = 1280;                                ///< full sensor width, px
  int height = 720;                                ///< full sensor height, px
  int decimation = 1;                              ///< output is width/decimation x height/decimation (>= 1)
  double horizontal_fov = 87.0 * M_PI / 180;       ///< rad, (0, pi)
  double vertical_fov = 58.0 * M_PI / 180;         ///< rad, (0, pi)
  double min_range = 0.25;                         ///< m, depth (z) below which nothing is returned
  double max_range = 3.0;                          ///< m, depth (z) beyond which nothing is returned
  bool noise = true;                               ///< apply depth noise and dropouts
  double subpixel = 0.08;                          ///< stereo matcher subpixel accuracy, px (noise model)
  double baseline = 0.05;                          ///< stereo baseline, m (noise model)
  double dropout_start_angle = 70.0 * M_PI / 180;  ///< rad: no dropout below this incidence angle
  double dropout_exponent = 2.0;                   ///< dropout probability ((angle - start) / (90deg - start))^exponent
  double dropout_base = 0.0;                       ///< extra dropout probability at any angle, [0, 1)
  std::uint64_t seed = 1;                          ///< RNG seed; frame n of a camera always draws the same numbers
  int threads = 2;                                 ///< worker threads over image rows (>= 1)

  /// @brief Throws ConfigError naming the first invalid field (keys as the field names).
  void validate() const;
};

/// @brief Pinhole intrinsics of the output image (pixel centres at integer coordinates).
struct Intrinsics {
  int width = 0;    ///< px
  int height = 0;   ///< px
  double fx = 0.0;  ///< px
  double fy = 0.0;  ///< px
  double cx = 0.0;  ///< px
  double cy = 0.0;  ///< px
};

/**
 * @brief Intrinsics from the field of view at the decimated resolution: fx = (w/2) / tan(hfov/2), cx = (w-1)/2.
 * @param options camera options (decimation applied)
 */
Intrinsics intrinsicsFromFov(const CameraOptions& options);

/**
 * @brief The stereo depth error model of a D435: RMS sigma(z) = z^2 * subpixel / (f_px * baseline), and the
 *        probability of a dropout rising as the incidence angle nears 90 degrees.
 */
class DepthNoiseModel {
 public:
  /**
   * @brief Builds the model.
   * @param options subpixel, baseline and dropout fields are used
   * @param focal_px focal length of the stereo matcher in pixels (the FULL-resolution fx: decimation does not
   *        change the matcher's disparity noise)
   */
  DepthNoiseModel(const CameraOptions& options, double focal_px);
  /// @brief Depth RMS error at depth @p z (m), m.
  double sigma(double z) const { return z * z * k_; }
  /**
   * @brief Dropout probability at an incidence angle.
   * @param incidence angle between the ray and the surface normal, rad, [0, pi/2]
   */
  double dropoutProbability(double incidence) const;

 private:
  double k_;
  double start_;
  double exponent_;
  double base_;
};

/// @brief An organised cloud: width x height points, row-major, x y z float triples, NaN where no return.
struct OrganizedCloud {
  int width = 0;           ///< px
  int height = 0;          ///< px
  std::vector<float> xyz;  ///< 3 * width * height floats, m, optical frame
  /// @brief Pointer to the 3 floats of pixel (u, v).
  const float* at(int u, int v) const { return &xyz[3 * (static_cast<std::size_t>(v) * width + u)]; }
  /// @brief Number of finite points.
  std::size_t validCount() const;
};

/// @brief Timing and counts of the last render.
struct RenderStats {
  std::size_t rays = 0;  ///< rays cast
  std::size_t hits = 0;  ///< points returned
  double seconds = 0.0;  ///< wall time of render()
};

/**
 * @brief Ray-cast depth camera of one scene.  Construction builds the Embree BVH; render() is thread-safe with
 *        respect to the scene but not reentrant (it advances the frame counter that seeds the noise).
 */
class RayCastCamera {
 public:
  /**
   * @brief Builds the ray-casting scene (RayScene: spheres exact, every other solid as its tessellation).
   * @param scene the world (its frame is the render frame)
   * @param options camera options (validated here)
   * @throws ConfigError for invalid options, WorldError when Embree fails
   */
  RayCastCamera(const Scene& scene, const CameraOptions& options);
  ~RayCastCamera();
  RayCastCamera(const RayCastCamera&) = delete;
  RayCastCamera& operator=(const RayCastCamera&) = delete;

  /// @brief Output intrinsics.
  const Intrinsics& intrinsics() const { return intrinsics_; }
  /// @brief Options in use.
  const CameraOptions& options() const { return options_; }
  /// @brief The noise model in use.
  const DepthNoiseModel& noiseModel() const { return noise_; }
  /// @brief Statistics of the last render().
  const RenderStats& lastStats() const { return stats_; }
  /// @brief Number of triangles in the Embree scene.
  std::size_t triangleCount() const { return world_.triangleCount(); }

  /**
   * @brief Renders one frame.
   * @param world_T_optical pose of the optical frame (z forward, x right, y down) in the scene frame
   * @param[out] cloud resized to the output resolution
   */
  void render(const Pose& world_T_optical, OrganizedCloud* cloud);

 private:
  void renderRows(const Pose& pose, std::uint64_t frame, int row_begin, int row_end, OrganizedCloud* cloud,
                  std::size_t* hits) const;

  CameraOptions options_;
  Intrinsics intrinsics_;
  DepthNoiseModel noise_;
  RayScene world_;
  std::uint64_t frame_ = 0;
  RenderStats stats_;
};

}  // namespace snake_world

#endif  // SNAKE_WORLD_DEPTH_CAMERA_H
