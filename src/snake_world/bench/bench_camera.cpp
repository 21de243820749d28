// Camera benchmark: renders the plate-behind-wall scene at 1280 x 720 from in front of the wall and prints rays per
// second and frames per second, by wall time and by process CPU time (the CPU figures do not depend on how busy a
// shared machine is: wall-time rate = CPU rate x threads when the cores are free).
// Usage: bench_camera [scene.yaml] [frames] [threads] [--out file.json]
// The scene defaults to config/scenes/plate_behind_wall.yaml under the working directory (run from the repository
// root, or name the file: the program carries no built-in source-tree path).
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>

#include "snake_world/depth_camera.h"

int main(int argc, char** argv) {
  std::string scene_path = "config/scenes/plate_behind_wall.yaml";
  int frames = 20, threads = 2;
  std::string out;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (positional == 0) {
      scene_path = a, ++positional;
    } else if (positional == 1) {
      frames = std::atoi(a.c_str()), ++positional;
    } else {
      threads = std::atoi(a.c_str());
    }
  }
  try {
    const snake_world::Scene scene = snake_world::loadScene(scene_path);
    snake_world::CameraOptions options;
    options.threads = threads;
    snake_world::RayCastCamera camera(scene, options);
    // Optical frame 0.35 m before the wall on the arm axis, looking along +x (x right = -y, y down = -z).
    snake_world::Pose pose = snake_world::Pose::Identity();
    pose.linear() << 0, 0, 1, -1, 0, 0, 0, -1, 0;
    pose.translation() = Eigen::Vector3d(1.10, 0.0, 1.045);
    snake_world::OrganizedCloud cloud;
    camera.render(pose, &cloud);  // warm-up
    double seconds = 0.0, hits = 0.0;
    const std::clock_t cpu_start = std::clock();
    for (int f = 0; f < frames; ++f) {
      camera.render(pose, &cloud);
      seconds += camera.lastStats().seconds;
      hits += camera.lastStats().hits;
    }
    const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    const double rays = static_cast<double>(camera.lastStats().rays) * frames;
    char line[768];
    std::snprintf(line, sizeof line,
                  "{\"scene\": \"%s\", \"width\": %d, \"height\": %d, \"threads\": %d, \"frames\": %d, "
                  "\"triangles\": %zu, \"rays_per_second\": %.0f, \"frames_per_second\": %.2f, \"ms_per_frame\": "
                  "%.2f, \"cpu_ms_per_frame\": %.2f, \"rays_per_cpu_second\": %.0f, \"valid_fraction\": %.3f}",
                  scene.name.c_str(), cloud.width, cloud.height, threads, frames, camera.triangleCount(),
                  rays / seconds, frames / seconds, 1e3 * seconds / frames, 1e3 * cpu_seconds / frames,
                  rays / cpu_seconds, hits / rays);
    std::cout << line << std::endl;
    if (!out.empty()) std::ofstream(out) << line << "\n";
  } catch (const std::exception& e) {
    std::cerr << "bench_camera: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
