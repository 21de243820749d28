// TFM benchmark: 64-element FMC (2,048 samples) into a 1,024 x 512 grid.
// Usage: bench_tfm --out bench/results/tfm.json [--frames N] [--threads N] [--nx N] [--nz N]
//                  [--naive-pixels N] [--setup contact|wedge] [--tile N] [--matrix half|full]
//                  [--interpolation nearest|linear] [--upsample U]
// Also times today's linear engine on the raw record (fps_linear_x1) in the same run.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <ctime>
#include <fstream>
#include <iostream>
#include <string>
#include <thread>
#include <vector>

#include "snake_ut/forward_model.h"
#include "snake_ut/tfm.h"

using namespace snake_ut;

namespace {

double cpuNow() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

double now() { return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count(); }

// First "cpu MHz" of /proc/cpuinfo (what the kernel reports; under a hypervisor often the nominal clock); 0 if absent.
double procCpuMhz() {
  std::ifstream f("/proc/cpuinfo");
  std::string line;
  while (std::getline(f, line)) {
    if (line.compare(0, 7, "cpu MHz") == 0) {
      const auto colon = line.find(':');
      if (colon != std::string::npos) return std::atof(line.c_str() + colon + 1);
    }
  }
  return 0.0;
}

// The core clock as this thread sees it: a chain of dependent integer adds retires one per cycle on every x86
// core of the last decade, timed in thread CPU time so that other processes on the host do not count. 0 elsewhere.
double measuredClockHz() {
#if defined(__x86_64__) && defined(__GNUC__)
  auto thread_now = [] {
    timespec t;
    clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
    return t.tv_sec + 1e-9 * t.tv_nsec;
  };
  double best = 0.0;
  for (int rep = 0; rep < 3; ++rep) {
    const long n = 50000000;
    long x = 0;
    const double t0 = thread_now();
    for (long i = 0; i < n; ++i) __asm__ volatile("add $1, %0\n\tadd $1, %0\n\tadd $1, %0\n\tadd $1, %0" : "+r"(x));
    const double dt = thread_now() - t0;
    if (dt > 0) best = std::max(best, 4.0 * n / dt);
  }
  return best;
#else
  return 0.0;
#endif
}

// 1-minute load average (how busy the shared host was), -1 if unreadable.
double loadAverage() {
  std::ifstream f("/proc/loadavg");
  double l = -1.0;
  f >> l;
  return f ? l : -1.0;
}

void usage() {
  std::cerr << "usage: bench_tfm --out FILE [--frames N] [--threads N] [--nx N] [--nz N] [--naive-pixels N]"
               " [--setup contact|wedge] [--tile N] [--matrix half|full] [--interpolation nearest|linear]"
               " [--upsample U]\n";
}

// Wall seconds per frame of `engine` over `frames` frames (after one untimed frame that builds the delay table).
double secondsPerFrame(TfmEngine& engine, const FmcData& fmc, const AcousticSetup& setup, int frames) {
  engine.form(fmc, setup);
  const double t0 = now();
  for (int f = 0; f < frames; ++f) engine.form(fmc, setup);
  return (now() - t0) / frames;
}

}  // namespace

int main(int argc, char** argv) {
  std::string out, setup_name = "contact", matrix = "half", interpolation = "nearest";
  int frames = 5, threads = 0, nx = 1024, nz = 512, naive_pixels = 512, tile = 1024, upsample = 2;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto next = [&]() -> std::string {
      if (i + 1 >= argc) {
        usage();
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--out") out = next();
    else if (a == "--frames") frames = std::stoi(next());
    else if (a == "--threads") threads = std::stoi(next());
    else if (a == "--nx") nx = std::stoi(next());
    else if (a == "--nz") nz = std::stoi(next());
    else if (a == "--naive-pixels") naive_pixels = std::stoi(next());
    else if (a == "--setup") setup_name = next();
    else if (a == "--tile") tile = std::stoi(next());
    else if (a == "--matrix") matrix = next();
    else if (a == "--interpolation") interpolation = next();
    else if (a == "--upsample") upsample = std::stoi(next());
    else {
      usage();
      return 2;
    }
  }
  if (out.empty() || frames < 1 || naive_pixels < 1 || (interpolation != "nearest" && interpolation != "linear")) {
    usage();
    return 2;
  }
  try {
    AcousticSetup setup;  // 5L64 on steel
    if (setup_name == "wedge") {
      setup.couplant.type = CouplingType::kWedge;
      setup.couplant.velocity = 2330.0;
      setup.couplant.angle = 10.0 * M_PI / 180.0;
      setup.couplant.height = 0.008;
      setup.couplant.x_offset = std::nan("");
    } else if (setup_name != "contact") {
      usage();
      return 2;
    }
    ForwardModelOptions fm;  // 60 MHz, 2,048 samples, 12 bit
    fm.noise_rms = 2e-3;
    fm.gain_db = 12.0;
    const std::vector<Defect> defects = {
        {DefectType::kSideDrilledHole, {0.0, 0.020}, 1e-3, 1e-3, 1.0},
        {DefectType::kSideDrilledHole, {-0.008, 0.012}, 1e-3, 1e-3, 1.0},
        {DefectType::kSideDrilledHole, {0.010, 0.030}, 2e-3, 1e-3, 1.0},
    };
    const FmcData fmc = FmcSimulator(setup, fm).simulate(defects);

    TfmOptions opt;
    opt.grid.nx = nx;
    opt.grid.nz = nz;
    opt.grid.x_min = -0.0192;
    opt.grid.x_max = 0.0192;
    opt.grid.z_min = 0.002;
    opt.grid.z_max = 0.040;
    opt.threads = threads;
    opt.tile_pixels = tile;
    opt.matrix = matrix == "full" ? MatrixMode::kFull : MatrixMode::kHalf;
    opt.interpolation = interpolation == "linear" ? TfmInterpolation::kLinear : TfmInterpolation::kNearest;
    opt.upsample = upsample;
    TfmEngine engine(opt);
    const double load_before = loadAverage();

    const double t_build0 = now();
    TfmImage image = engine.form(fmc, setup);  // builds and caches the delay table
    const double first_frame = now() - t_build0;
    const double table_s = engine.lastTimings().delay_table;
    double total = 0.0, pre = 0.0, sum = 0.0;
    const double cpu0 = cpuNow();
    for (int f = 0; f < frames; ++f) {
      const double t0 = now();
      image = engine.form(fmc, setup);
      total += now() - t0;
      pre += engine.lastTimings().preprocess;
      sum += engine.lastTimings().sum;
    }
    const double fps = frames / total;
    // The host is shared: CPU seconds per frame show what the engine costs whatever else runs beside it.
    const double cpu_per_frame = (cpuNow() - cpu0) / frames;
    const double load_after = loadAverage();
    // Today's engine (linear interpolation on the raw record), same grid, threads and tiles, timed in this run.
    TfmOptions linear_opt = opt;
    linear_opt.interpolation = TfmInterpolation::kLinear;
    linear_opt.upsample = 1;
    std::string linear_kernel;
    double linear_frame_s = 0.0;
    {
      TfmEngine linear(linear_opt);
      linear_kernel = linear.kernelName();
      linear_frame_s = secondsPerFrame(linear, fmc, setup, frames);
    }

    // Reference on an evenly spaced subset of pixels plus a patch around the first hole, scaled to the grid.
    std::vector<std::size_t> subset;
    const std::size_t n_pix = opt.grid.pixels();
    const int patch = 8;
    const int cx = static_cast<int>(std::lround((0.0 - opt.grid.x_min) / opt.grid.dx()));
    const int cz = static_cast<int>(std::lround((0.0195 - opt.grid.z_min) / opt.grid.dz()));
    for (int dz = -patch / 2; dz < patch / 2; ++dz)
      for (int dx = -patch / 2; dx < patch / 2; ++dx) {
        const int ix = cx + dx, iz = cz + dz;
        if (ix >= 0 && ix < opt.grid.nx && iz >= 0 && iz < opt.grid.nz)
          subset.push_back(static_cast<std::size_t>(iz) * opt.grid.nx + ix);
      }
    const std::size_t spread =
        static_cast<std::size_t>(naive_pixels) > subset.size() ? naive_pixels - subset.size() : 1;
    for (std::size_t k = 0; k < spread; ++k) subset.push_back((k * n_pix) / spread + (k * 7919) % 97);
    for (auto& p : subset) p = std::min(p, n_pix - 1);
    std::sort(subset.begin(), subset.end());
    subset.erase(std::unique(subset.begin(), subset.end()), subset.end());
    const double tn0 = now();
    const TfmImage ref = naiveTfm(fmc, setup, opt, subset);
    const double naive_s = now() - tn0;
    const double naive_frame_s = naive_s * static_cast<double>(n_pix) / subset.size();
    double ref_max = 0.0, err = 0.0;
    for (std::size_t p : subset) ref_max = std::max(ref_max, static_cast<double>(ref.amplitude[p]));
    for (std::size_t p : subset)
      err = std::max(err, std::fabs(static_cast<double>(image.amplitude[p]) - ref.amplitude[p]));
    const double max_rel_err = ref_max > 0 ? err / ref_max : 0.0;

    const int E = setup.probe.elements;
    const double pairs = opt.matrix == MatrixMode::kHalf ? E * (E + 1) / 2.0 : double(E) * E;
    const double pair_pixels = pairs * n_pix;
    const double clock_hz = measuredClockHz();
    const double proc_mhz = procCpuMhz();
    // CPU cycles of the whole frame (preprocessing included) per pair-pixel sum, from the process CPU time.
    const double cycles_per_pair_pixel = clock_hz > 0 ? cpu_per_frame * clock_hz / pair_pixels : 0.0;
    char buf[6144];
    std::snprintf(
        buf, sizeof buf,
        "{\n"
        "  \"fps\": %.3f,\n"
        "  \"fps_linear_x1\": %.3f,\n"
        "  \"fps_linear_x1_note\": \"the linear engine on the raw record (interpolation linear, upsample 1,"
        " kernel %s), same grid, threads and tiles, timed in this run after the main engine\",\n"
        "  \"interpolation\": \"%s\",\n"
        "  \"upsample\": %d,\n"
        "  \"threads\": %d,\n"
        "  \"fps_naive\": %.6f,\n"
        "  \"naive_pixels_timed\": %zu,\n"
        "  \"naive_note\": \"reference (double precision, full matrix, delays traced per pixel) timed on"
        " naive_pixels_timed pixels and scaled to the full grid\",\n"
        "  \"pixels\": %zu,\n"
        "  \"nx\": %d,\n"
        "  \"nz\": %d,\n"
        "  \"elements\": %d,\n"
        "  \"samples\": %d,\n"
        "  \"setup\": \"%s\",\n"
        "  \"matrix\": \"%s\",\n"
        "  \"kernel\": \"%s\",\n"
        "  \"tile_pixels\": %d,\n"
        "  \"max_rel_err\": %.3e,\n"
        "  \"max_rel_err_note\": \"max |engine - reference| over the timed pixels / max reference amplitude;"
        " the reference (naiveTfm) uses the engine's interpolation and upsampling\",\n"
        "  \"pair_sums_per_s\": %.4e,\n"
        "  \"pair_sums_per_cpu_s\": %.4e,\n"
        "  \"clock_ghz_measured\": %.3f,\n"
        "  \"cpu_mhz_proc\": %.1f,\n"
        "  \"cycles_per_pair_pixel\": %.3f,\n"
        "  \"cycles_note\": \"cpu_s_per_frame (all threads, preprocessing included) x clock_ghz_measured"
        " (dependent add chain in thread CPU time; /proc/cpuinfo shows the hypervisor's nominal clock)"
        " / pair-pixel sums\",\n"
        "  \"load_average_1min\": [%.2f, %.2f],\n"
        "  \"frame_s\": %.4f,\n"
        "  \"preprocess_s\": %.4f,\n"
        "  \"sum_s\": %.4f,\n"
        "  \"delay_table_s\": %.3f,\n"
        "  \"first_frame_s\": %.3f,\n"
        "  \"frames_timed\": %d,\n"
        "  \"cpu_s_per_frame\": %.4f,\n"
        "  \"fps_cpu_bound\": %.3f,\n"
        "  \"fps_cpu_bound_note\": \"threads / cpu_s_per_frame: the frame rate if the threads had their cores to"
        " themselves (the machine is shared)\",\n"
        "  \"hardware_threads\": %u\n"
        "}\n",
        fps, 1.0 / linear_frame_s, linear_kernel.c_str(), interpolation.c_str(), opt.upsample, engine.threads(),
        1.0 / naive_frame_s, subset.size(), n_pix, opt.grid.nx, opt.grid.nz, E, fmc.sampleCount(), setup_name.c_str(),
        matrix.c_str(), engine.kernelName().c_str(), opt.tile_pixels, max_rel_err, pair_pixels * fps,
        pair_pixels / cpu_per_frame, clock_hz * 1e-9, proc_mhz, cycles_per_pair_pixel, load_before, load_after,
        total / frames, pre / frames, sum / frames, table_s, first_frame, frames, cpu_per_frame,
        engine.threads() / cpu_per_frame, std::thread::hardware_concurrency());
    std::ofstream f(out);
    if (!f) {
      std::cerr << "bench_tfm: cannot write " << out << "\n";
      return 1;
    }
    f << buf;
    std::cout << buf;
  } catch (const std::exception& e) {
    std::cerr << "bench_tfm: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
