// GPU TFM benchmark: TfmEngineCuda frame rate for 64- and 128-element FMC (2,048 samples) into a 1,024 x 512 grid.
// Usage: bench_tfm_cuda --out bench/results/tfm_gpu.json [--frames N] [--setup contact|wedge] [--matrix half|full]
//                       [--naive-pixels N]
// Without CUDA or without a device it still writes the file: fps_gpu_64 / fps_gpu_128 null and the reason.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "snake_ut/forward_model.h"
#include "snake_ut/tfm.h"
#include "snake_ut/tfm_cuda.h"

using namespace snake_ut;

namespace {

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

void usage() {
  std::cerr << "usage: bench_tfm_cuda --out FILE [--frames N] [--setup contact|wedge] [--matrix half|full]"
               " [--naive-pixels N]\n";
}

std::string quoted(const std::string& s) {
  std::string q = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') q += '\\';
    q += (ch == '\n' || ch == '\t') ? ' ' : ch;
  }
  return q + "\"";
}

// One element count: JSON members for it (fps_gpu_<E> first).
std::string runElements(int elements, const std::string& setup_name, MatrixMode matrix, int frames, int naive_pixels) {
  AcousticSetup setup;  // 5L64 geometry on steel, `elements` elements
  setup.probe.elements = elements;
  if (setup_name == "wedge") {
    setup.couplant.type = CouplingType::kWedge;
    setup.couplant.velocity = 2330.0;
    setup.couplant.angle = 10.0 * M_PI / 180.0;
    setup.couplant.height = 0.008;
  }
  ForwardModelOptions fm;  // 60 MHz, 2,048 samples, 12 bit
  fm.noise_rms = 2e-3;
  fm.gain_db = 12.0;
  const FmcData fmc =
      FmcSimulator(setup, fm).simulate({{DefectType::kSideDrilledHole, {0.0, 0.020}, 1e-3, 1e-3, 1.0},
                                        {DefectType::kSideDrilledHole, {-0.008, 0.012}, 1e-3, 1e-3, 1.0},
                                        {DefectType::kSideDrilledHole, {0.010, 0.030}, 2e-3, 1e-3, 1.0}});
  TfmOptions opt;  // the scene and grid of bench_tfm
  opt.grid = ImagingGrid{-0.0192, 0.0192, 0.002, 0.040, 1024, 512};
  opt.matrix = matrix;
  TfmEngineCuda engine(opt);
  const double t_first = now();
  TfmImage image = engine.form(fmc, setup);
  const double first_frame = now() - t_first;
  const double table_s = engine.lastTimings().delay_table;
  double total = 0.0;
  TfmTimings parts;  // summed over the timed frames
  for (int f = 0; f < frames; ++f) {
    const double start = now();
    image = engine.form(fmc, setup);
    total += now() - start;
    parts.preprocess += engine.lastTimings().preprocess;
    parts.sum += engine.lastTimings().sum;
  }
  // Reference on evenly spread pixels.
  std::vector<std::size_t> subset;
  const std::size_t n_pix = opt.grid.pixels();
  for (int k = 0; k < naive_pixels; ++k) subset.push_back(std::min(n_pix - 1, (k * n_pix) / naive_pixels + k % 97));
  std::sort(subset.begin(), subset.end());
  subset.erase(std::unique(subset.begin(), subset.end()), subset.end());
  const TfmImage ref = naiveTfm(fmc, setup, opt, subset);
  double ref_max = 0.0, err = 0.0;
  for (std::size_t p : subset) {
    ref_max = std::max(ref_max, static_cast<double>(ref.amplitude[p]));
    err = std::max(err, std::fabs(static_cast<double>(image.amplitude[p]) - ref.amplitude[p]));
  }
  const double fps = frames / total;
  const double pairs = matrix == MatrixMode::kHalf ? elements * (elements + 1) / 2.0 : double(elements) * elements;
  const std::string e = std::to_string(elements);
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "  \"fps_gpu_%s\": %.3f,\n  \"frame_s_%s\": %.5f,\n  \"preprocess_s_%s\": %.5f,\n"
                "  \"gpu_tail_s_%s\": %.5f,\n  \"delay_table_s_%s\": %.3f,\n  \"first_frame_s_%s\": %.3f,\n"
                "  \"pair_sums_per_s_%s\": %.4e,\n  \"max_rel_err_%s\": %.3e,\n",
                e.c_str(), fps, e.c_str(), total / frames, e.c_str(), parts.preprocess / frames, e.c_str(),
                parts.sum / frames, e.c_str(), table_s, e.c_str(), first_frame, e.c_str(), pairs * n_pix * fps,
                e.c_str(), ref_max > 0 ? err / ref_max : 0.0);
  return std::string(buf) + "  \"device\": " + quoted(engine.deviceName()) +
         ",\n  \"cpu_threads\": " + std::to_string(engine.threads()) + ",\n";
}

}  // namespace

int main(int argc, char** argv) {
  std::string out, setup_name = "contact", matrix_name = "half";
  int frames = 10, naive_pixels = 256;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) {
      usage();
      return 2;
    }
    const std::string v = argv[++i];
    if (a == "--out") out = v;
    else if (a == "--frames") frames = std::atoi(v.c_str());
    else if (a == "--setup") setup_name = v;
    else if (a == "--matrix") matrix_name = v;
    else if (a == "--naive-pixels") naive_pixels = std::atoi(v.c_str());
    else {
      usage();
      return 2;
    }
  }
  if (out.empty() || frames < 1 || naive_pixels < 1 || (setup_name != "contact" && setup_name != "wedge") ||
      (matrix_name != "half" && matrix_name != "full")) {
    usage();
    return 2;
  }
  const MatrixMode matrix = matrix_name == "full" ? MatrixMode::kFull : MatrixMode::kHalf;
  const bool nearest = TfmOptions{}.interpolation == TfmInterpolation::kNearest;  // the engine's default lookup
  std::string body;
  int rc = 0;
  if (!TfmEngineCuda::available()) {
    body = "  \"fps_gpu_64\": null,\n  \"fps_gpu_128\": null,\n  \"gpu_note\": " +
           quoted("not measured: " + TfmEngineCuda::unavailableReason()) + ",\n";
  } else {
    try {
      body = runElements(64, setup_name, matrix, frames, naive_pixels);
      const std::string b128 = runElements(128, setup_name, matrix, frames, naive_pixels);
      body += b128.substr(0, b128.find("  \"device\""));
    } catch (const std::exception& e) {
      std::cerr << "bench_tfm_cuda: " << e.what() << "\n";
      body = "  \"fps_gpu_64\": null,\n  \"fps_gpu_128\": null,\n  \"gpu_note\": " + quoted(e.what()) + ",\n";
      rc = 1;
    }
  }
  const std::string json =
      "{\n" + body + "  \"nx\": 1024,\n  \"nz\": 512,\n  \"samples\": 2048,\n  \"setup\": " + quoted(setup_name) +
      ",\n  \"matrix\": " + quoted(matrix_name) + ",\n  \"interpolation\": " + quoted(nearest ? "nearest" : "linear") +
      ",\n  \"upsample\": " + std::to_string(TfmOptions{}.upsample) +
      ",\n  \"frames_timed\": " + std::to_string(frames) +
      ",\n  \"note\": \"frame_s = preprocess_s (CPU analytic signal, uploads and sums of"
      " earlier chunks overlapping) + gpu_tail_s (last chunk, |.|, image download);"
      " max_rel_err against naiveTfm on evenly spread pixels\"\n}\n";
  std::cout << json;
  if (!(std::ofstream(out) << json)) {
    std::cerr << "bench_tfm_cuda: cannot write " << out << "\n";
    return 1;
  }
  return rc;
}
