#include "snake_world/depth_camera.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <random>
#include <thread>

#include "embree_scene.h"
#include "seed_mix.h"

namespace snake_world {

void CameraOptions::validate() const {
  if (width < 1) throw ConfigError("width", "must be >= 1");
  if (height < 1) throw ConfigError("height", "must be >= 1");
  if (decimation < 1 || decimation > std::min(width, height)) {
    throw ConfigError("decimation", "must be in [1, min(width, height)]");
  }
  if (!(horizontal_fov > 0.0 && horizontal_fov < M_PI)) throw ConfigError("horizontal_fov", "must be in (0, pi)");
  if (!(vertical_fov > 0.0 && vertical_fov < M_PI)) throw ConfigError("vertical_fov", "must be in (0, pi)");
  if (!(min_range >= 0.0)) throw ConfigError("min_range", "must be >= 0");
  if (!(max_range > min_range)) throw ConfigError("max_range", "must be > min_range");
  if (!(subpixel >= 0.0)) throw ConfigError("subpixel", "must be >= 0");
  if (!(baseline > 0.0)) throw ConfigError("baseline", "must be > 0");
  if (!(dropout_start_angle >= 0.0 && dropout_start_angle < 0.5 * M_PI)) {
    throw ConfigError("dropout_start_angle", "must be in [0, pi/2)");
  }
  if (!(dropout_exponent > 0.0)) throw ConfigError("dropout_exponent", "must be > 0");
  if (!(dropout_base >= 0.0 && dropout_base < 1.0)) throw ConfigError("dropout_base", "must be in [0, 1)");
  if (threads < 1 || threads > 64) throw ConfigError("threads", "must be in [1, 64]");
}

Intrinsics intrinsicsFromFov(const CameraOptions& o) {
  Intrinsics k;
  k.width = o.width / o.decimation;
  k.height = o.height / o.decimation;
  k.fx = 0.5 * k.width / std::tan(0.5 * o.horizontal_fov);
  k.fy = 0.5 * k.height / std::tan(0.5 * o.vertical_fov);
  k.cx = 0.5 * (k.width - 1);
  k.cy = 0.5 * (k.height - 1);
  return k;
}

DepthNoiseModel::DepthNoiseModel(const CameraOptions& o, double focal_px)
    : k_(o.subpixel / (focal_px * o.baseline)),
      start_(o.dropout_start_angle),
      exponent_(o.dropout_exponent),
      base_(o.dropout_base) {}

double DepthNoiseModel::dropoutProbability(double incidence) const {
  double p = 0.0;
  if (incidence > start_) p = std::pow(std::min(1.0, (incidence - start_) / (0.5 * M_PI - start_)), exponent_);
  return std::min(1.0, base_ + (1.0 - base_) * p);
}

std::size_t OrganizedCloud::validCount() const {
  std::size_t n = 0;
  for (std::size_t i = 2; i < xyz.size(); i += 3) n += std::isfinite(xyz[i]) ? 1 : 0;
  return n;
}

RayCastCamera::RayCastCamera(const Scene& scene, const CameraOptions& options)
    : options_(options),
      intrinsics_((options.validate(), intrinsicsFromFov(options))),
      noise_(options, 0.5 * options.width / std::tan(0.5 * options.horizontal_fov)),
      world_(scene) {}

RayCastCamera::~RayCastCamera() = default;

void RayCastCamera::render(const Pose& world_T_optical, OrganizedCloud* cloud) {
  const auto start = std::chrono::steady_clock::now();
  cloud->width = intrinsics_.width;
  cloud->height = intrinsics_.height;
  cloud->xyz.resize(3 * static_cast<std::size_t>(cloud->width) * cloud->height);
  const std::uint64_t frame = frame_++;

  // Rows are handed out in small chunks so that rows with many hits do not leave one thread idle.
  constexpr int kChunk = 8;
  std::atomic<int> next_row{0};
  const int workers = std::min(options_.threads, std::max(1, intrinsics_.height / kChunk));
  std::vector<std::size_t> hits(workers, 0);
  auto work = [&](int id) {
    for (int row = next_row.fetch_add(kChunk); row < intrinsics_.height; row = next_row.fetch_add(kChunk)) {
      renderRows(world_T_optical, frame, row, std::min(row + kChunk, intrinsics_.height), cloud, &hits[id]);
    }
  };
  std::vector<std::thread> pool;
  for (int i = 1; i < workers; ++i) pool.emplace_back(work, i);
  work(0);
  for (std::thread& t : pool) t.join();

  stats_.rays = static_cast<std::size_t>(intrinsics_.width) * intrinsics_.height;
  stats_.hits = 0;
  for (std::size_t h : hits) stats_.hits += h;
  stats_.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

void RayCastCamera::renderRows(const Pose& pose, std::uint64_t frame, int row_begin, int row_end, OrganizedCloud* cloud,
                               std::size_t* hits) const {
  const Eigen::Matrix3f rotation = pose.linear().cast<float>();
  const Eigen::Vector3f origin = pose.translation().cast<float>();
  const float nan = std::numeric_limits<float>::quiet_NaN();
  const float min_z = static_cast<float>(options_.min_range);
  const float max_z = static_cast<float>(options_.max_range);
  // Below the dropout start angle only the base rate applies: skip acos for most pixels.
  const float cos_start = static_cast<float>(std::cos(options_.dropout_start_angle));
  const double base_dropout = noise_.dropoutProbability(0.0);
  const Intrinsics& k = intrinsics_;
  RTCIntersectContext context;
  rtcInitIntersectContext(&context);
  context.flags = RTC_INTERSECT_CONTEXT_FLAG_COHERENT;
  std::normal_distribution<float> gauss(0.0f, 1.0f);
  std::uniform_real_distribution<float> uniform(0.0f, 1.0f);
  constexpr int kLanes = 8;
  alignas(32) int valid[kLanes];
  alignas(32) RTCRayHit8 packet;

  for (int v = row_begin; v < row_end; ++v) {
    // One stream per (seed, frame, row): the result does not depend on the thread count or schedule.
    std::mt19937_64 rng(mixSeed(options_.seed ^ mixSeed(frame * 0x100000001B3ull + static_cast<std::uint64_t>(v))));
    const float yn = static_cast<float>((v - k.cy) / k.fy);
    float* row = &cloud->xyz[3 * static_cast<std::size_t>(v) * k.width];
    // Packets of 8 neighbouring pixels: coherent rays traverse the BVH together.
    for (int u0 = 0; u0 < k.width; u0 += kLanes) {
      for (int i = 0; i < kLanes; ++i) {
        const int u = u0 + i;
        valid[i] = u < k.width ? -1 : 0;
        // Direction with unit z in the optical frame, so the hit distance t is the depth z.
        const Eigen::Vector3f dir = rotation * Eigen::Vector3f(static_cast<float>((u - k.cx) / k.fx), yn, 1.0f);
        packet.ray.org_x[i] = origin.x();
        packet.ray.org_y[i] = origin.y();
        packet.ray.org_z[i] = origin.z();
        packet.ray.dir_x[i] = dir.x();
        packet.ray.dir_y[i] = dir.y();
        packet.ray.dir_z[i] = dir.z();
        packet.ray.tnear[i] = 0.0f;  // near objects occlude (and return nothing), they are not skipped
        packet.ray.tfar[i] = max_z;
        packet.ray.mask[i] = 0xFFFFFFFFu;
        packet.ray.flags[i] = 0;
        packet.ray.time[i] = 0.0f;
        packet.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
        packet.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
      }
      rtcIntersect8(valid, world_.native().scene, &context, &packet);
      for (int i = 0; i < kLanes && u0 + i < k.width; ++i) {
        float* out = row + 3 * (u0 + i);
        const float xn = static_cast<float>((u0 + i - k.cx) / k.fx);
        float z = packet.ray.tfar[i];
        if (packet.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID || z < min_z) {
          out[0] = out[1] = out[2] = nan;
          continue;
        }
        if (options_.noise) {
          const Eigen::Vector3f d(packet.ray.dir_x[i], packet.ray.dir_y[i], packet.ray.dir_z[i]);
          const Eigen::Vector3f n(packet.hit.Ng_x[i], packet.hit.Ng_y[i], packet.hit.Ng_z[i]);
          const float cos_incidence = std::min(1.0f, std::abs(n.dot(d)) / (n.norm() * d.norm()));
          const double p_drop =
              cos_incidence < cos_start ? noise_.dropoutProbability(std::acos(cos_incidence)) : base_dropout;
          if (p_drop > 0.0 && uniform(rng) < p_drop) {
            out[0] = out[1] = out[2] = nan;
            continue;
          }
          // The stereo error is a depth (disparity) error: it moves the point along its ray.
          z += static_cast<float>(noise_.sigma(z)) * gauss(rng);
        }
        out[0] = xn * z;
        out[1] = yn * z;
        out[2] = z;
        ++*hits;
      }
    }
  }
}

}  // namespace snake_world
