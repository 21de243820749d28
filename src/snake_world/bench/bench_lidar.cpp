// Lidar benchmark: scans the plant-room floor plan from a ring of base poses in both rooms and prints, as JSON, the
// time per revolution (wall and process CPU) and the measured range noise against the model: per range band the
// mean error, its standard deviation and the model's sigma, the normalised error (error / model sigma, mean 0 and
// standard deviation 1 if the simulator follows its model), and the dropout rate against the configured one.
// Usage: bench_lidar [scene.yaml] [sim_lidar.yaml] [revolutions] [--out file.json]
// The files default to config/scenes/plant_room.yaml and config/sim_lidar.yaml under the working directory (run
// from the repository root, or name them: the program carries no built-in source-tree path).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "snake_world/lidar.h"

namespace {

/// Running sums of one range band.
struct Band {
  double lo, hi;
  double n = 0, sum = 0, sum2 = 0, model2 = 0;
  void add(double error, double sigma) {
    n += 1;
    sum += error;
    sum2 += error * error;
    model2 += sigma * sigma;
  }
  double mean() const { return n > 0 ? sum / n : 0.0; }
  double std() const { return n > 1 ? std::sqrt(std::max(0.0, (sum2 - sum * sum / n) / (n - 1))) : 0.0; }
  double modelSigma() const { return n > 0 ? std::sqrt(model2 / n) : 0.0; }
};

}  // namespace

int main(int argc, char** argv) {
  std::string scene_path = "config/scenes/plant_room.yaml";
  std::string options_path = "config/sim_lidar.yaml";
  int revolutions = 2000;
  std::string out;
  int positional = 0;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--out" && i + 1 < argc) {
      out = argv[++i];
    } else if (positional == 0) {
      scene_path = a, ++positional;
    } else if (positional == 1) {
      options_path = a, ++positional;
    } else {
      revolutions = std::max(1, std::atoi(a.c_str()));
    }
  }
  try {
    const snake_world::Scene scene = snake_world::loadScene(scene_path);
    const snake_world::LidarOptions options = snake_world::loadLidarOptions(options_path);
    snake_world::RayCastLidar lidar(scene, options);
    // Base poses: the start, a ring in the south room, the doorway, the north room and the work pose.
    std::vector<snake_world::Pose> poses;
    const double xy[][2] = {{0.0, 0.0}, {1.5, -1.0}, {4.0, 0.5}, {-0.4, 1.2}, {-0.4, 3.0}, {2.0, 4.5}, {3.0, 4.3}};
    for (const auto& p : xy) {
      for (int k = 0; k < 8; ++k) {
        snake_world::Pose pose = snake_world::Pose::Identity();
        pose.translation() = Eigen::Vector3d(p[0], p[1], 0.0);
        pose.linear() = Eigen::AngleAxisd(k * M_PI / 4.0, Eigen::Vector3d::UnitZ()).toRotationMatrix();
        poses.push_back(pose);
      }
    }
    std::vector<Band> bands = {{0.0, 1.0}, {1.0, 2.0}, {2.0, 4.0}, {4.0, 7.0}, {7.0, 100.0}};
    double norm_n = 0, norm_sum = 0, norm_sum2 = 0, wall = 0, wall_max = 0;
    double returns = 0, dropouts = 0, grazing = 0, no_returns = 0, beams = 0;
    snake_world::LidarScan scan;
    lidar.scan(poses[0], &scan);  // warm-up
    const std::clock_t cpu_start = std::clock();
    for (int r = 0; r < revolutions; ++r) {
      lidar.scan(poses[static_cast<std::size_t>(r) % poses.size()], &scan);
      wall += scan.seconds;
      wall_max = std::max(wall_max, scan.seconds);
      returns += static_cast<double>(scan.returns);
      dropouts += static_cast<double>(scan.dropouts);
      grazing += static_cast<double>(scan.grazing);
      no_returns += static_cast<double>(scan.no_returns);
      beams += static_cast<double>(scan.ranges.size());
      for (std::size_t i = 0; i < scan.ranges.size(); ++i) {
        if (scan.status[i] != snake_world::BeamStatus::kReturn) continue;
        const double truth = scan.truth[i];
        const double error = scan.ranges[i] - truth;
        const double sigma = lidar.rangeSigma(truth);
        for (Band& b : bands) {
          if (truth >= b.lo && truth < b.hi) b.add(error, sigma);
        }
        if (sigma > 0.0) {
          norm_n += 1;
          norm_sum += error / sigma;
          norm_sum2 += (error / sigma) * (error / sigma);
        }
      }
    }
    const double cpu_seconds = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
    const double norm_mean = norm_n > 0 ? norm_sum / norm_n : 0.0;
    const double norm_std = norm_n > 1 ? std::sqrt((norm_sum2 - norm_sum * norm_sum / norm_n) / (norm_n - 1)) : 0.0;
    std::string band_json;
    for (const Band& b : bands) {
      char item[320];
      std::snprintf(item, sizeof item,
                    "%s{\"range_m\": [%.1f, %.1f], \"samples\": %.0f, \"mean_error_mm\": %.3f, \"std_mm\": %.3f, "
                    "\"model_sigma_mm\": %.3f, \"std_over_model\": %.4f}",
                    band_json.empty() ? "" : ", ", b.lo, b.hi, b.n, 1e3 * b.mean(), 1e3 * b.std(), 1e3 * b.modelSigma(),
                    b.modelSigma() > 0 ? b.std() / b.modelSigma() : 0.0);
      band_json += item;
    }
    char line[4096];
    std::snprintf(line, sizeof line,
                  "{\"scene\": \"%s\", \"beams\": %d, \"rate_hz\": %.1f, \"revolutions\": %d, \"poses\": %zu, "
                  "\"triangles\": %zu, \"ms_per_revolution\": %.4f, \"ms_per_revolution_max\": %.4f, "
                  "\"cpu_ms_per_revolution\": %.4f, \"cpu_fraction_at_rate\": %.5f, "
                  "\"normalised_error_mean\": %.4f, \"normalised_error_std\": %.4f, \"noise_samples\": %.0f, "
                  "\"dropout_fraction\": %.5f, \"dropout_probability_model\": %.5f, \"grazing_fraction\": %.5f, "
                  "\"no_return_fraction\": %.5f, \"bands\": [%s]}",
                  scene.name.c_str(), lidar.beamCount(), options.rate, revolutions, poses.size(), lidar.triangleCount(),
                  1e3 * wall / revolutions, 1e3 * wall_max, 1e3 * cpu_seconds / revolutions,
                  cpu_seconds / revolutions * options.rate, norm_mean, norm_std, norm_n,
                  dropouts / std::max(1.0, returns + dropouts), options.noise ? options.dropout_probability : 0.0,
                  grazing / beams, no_returns / beams, band_json.c_str());
    std::cout << line << std::endl;
    if (!out.empty()) std::ofstream(out) << line << "\n";
  } catch (const std::exception& e) {
    std::cerr << "bench_lidar: " << e.what() << std::endl;
    return 1;
  }
  return 0;
}
