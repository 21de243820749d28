#include "snake_ut/tfm.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <condition_variable>
#include <functional>
#include <limits>
#include <mutex>
#include <thread>

#include "options_util.h"
#include "snake_ut/errors.h"
#include "snake_ut/ray_tracing.h"
#include "tfm_kernel.h"

namespace snake_ut {

using detail::joinKey;
using detail::require;

// ---------------------------------------------------------------------------------------------------------
// Options and loading

void ImagingGrid::validate(const std::string& p) const {
  require(nx >= 1 && nx <= 100000, joinKey(p, "nx"), "must be in [1, 100000]");
  require(nz >= 1 && nz <= 100000, joinKey(p, "nz"), "must be in [1, 100000]");
  require(std::isfinite(x_min) && std::isfinite(x_max) && (nx == 1 ? x_max >= x_min : x_max > x_min),
          joinKey(p, "x_max"), "must exceed x_min");
  require(std::isfinite(z_min) && std::isfinite(z_max) && (nz == 1 ? z_max >= z_min : z_max > z_min),
          joinKey(p, "z_max"), "must exceed z_min");
  require(z_min > -1.0 && z_max < 10.0, joinKey(p, "z_min"), "grid must lie within [-1, 10] m");
}

ImagingGrid ImagingGrid::centred(double xc, double zc, double d, int nx, int nz) {
  ImagingGrid g;
  g.nx = nx;
  g.nz = nz;
  g.x_min = xc - 0.5 * d * (nx - 1);
  g.x_max = xc + 0.5 * d * (nx - 1);
  g.z_min = zc - 0.5 * d * (nz - 1);
  g.z_max = zc + 0.5 * d * (nz - 1);
  return g;
}

void TfmOptions::validate(const std::string& p) const {
  grid.validate(joinKey(p, "grid"));
  require(threads >= 0 && threads <= 256, joinKey(p, "threads"), "must be in [0, 256]");
  require(tile_pixels >= 8 && tile_pixels <= 65536 && tile_pixels % 8 == 0, joinKey(p, "tile_pixels"),
          "must be a multiple of 8 in [8, 65536]");
  band_pass.validate(joinKey(p, "band_pass"));
  require(interpolation == TfmInterpolation::kNearest || interpolation == TfmInterpolation::kLinear,
          joinKey(p, "interpolation"), "must be nearest or linear");
  require(upsample >= 1 && upsample <= 8, joinKey(p, "upsample"), "must be an integer in [1, 8]");
}

ImagingGrid loadImagingGrid(const snake_common::OptionsReader& r) {
  ImagingGrid g;
  g.x_min = r.get<double>("x_min", g.x_min);
  g.x_max = r.get<double>("x_max", g.x_max);
  g.z_min = r.get<double>("z_min", g.z_min);
  g.z_max = r.get<double>("z_max", g.z_max);
  g.nx = r.get<int>("nx", g.nx);
  g.nz = r.get<int>("nz", g.nz);
  detail::validateIn(r, [&] { g.validate(r.path()); });
  return g;
}

TfmOptions loadTfmOptions(const snake_common::OptionsReader& r) {
  TfmOptions o;
  if (r.has("grid")) o.grid = loadImagingGrid(r.map("grid"));
  o.matrix = r.getChoice("matrix", {{"half", MatrixMode::kHalf}, {"full", MatrixMode::kFull}}, o.matrix);
  o.threads = r.get<int>("threads", o.threads);
  o.tile_pixels = r.get<int>("tile_pixels", o.tile_pixels);
  o.portable_kernel = r.get<bool>("portable_kernel", o.portable_kernel);
  if (r.has("band_pass")) o.band_pass = loadBandPass(r.map("band_pass"));
  o.interpolation =
      r.getChoice("interpolation", {{"nearest", TfmInterpolation::kNearest}, {"linear", TfmInterpolation::kLinear}},
                  o.interpolation);
  o.upsample = r.get<int>("upsample", o.upsample);
  detail::validateIn(r, [&] { o.validate(r.path()); });
  return o;
}

WaveMode loadWaveMode(const snake_common::OptionsReader& root) {
  return root.getChoice("wave_mode", {{"longitudinal", WaveMode::kLongitudinal}, {"shear", WaveMode::kShear}},
                        WaveMode::kLongitudinal);
}

TfmSetupFile loadTfmSetup(const snake_common::OptionsReader& root, bool require_tfm) {
  TfmSetupFile f;
  f.has_tfm = require_tfm || root.has("tfm");
  if (f.has_tfm) f.tfm = loadTfmOptions(root.map("tfm"));
  if (root.has("couplant")) {
    const snake_common::OptionsReader c = root.map("couplant");
    f.setup.couplant = loadCouplant(c);
    f.couplant_x_offset = c.has("x_offset");
  }
  if (root.has("front_surface")) f.setup.surface = loadFrontSurface(root.map("front_surface"));
  f.setup.mode = loadWaveMode(root);
  if (root.has("specimen")) {
    const snake_common::OptionsReader s = root.map("specimen");
    f.setup.specimen = loadSpecimen(s);
    f.specimen_velocity = s.has(f.setup.mode == WaveMode::kShear ? "c_s" : "c_l");
  }
  root.ignore("forward_model");  // the instrument emulator's (loadForwardModelFile)
  root.finish();
  return f;
}

TfmConfig loadTfmConfigFiles(const std::string& tfm_path, const std::string& probe_path) {
  TfmConfig c;
  const TfmSetupFile f = loadTfmSetup(snake_common::OptionsReader::fromFile(tfm_path));
  c.tfm = f.tfm;
  c.setup = f.setup;
  c.setup.probe = loadProbeFile(probe_path);
  try {
    c.setup.validate();
  } catch (const snake_common::OptionsError& e) {
    throw e.withFile(tfm_path + " + " + probe_path);
  }
  return c;
}

// ---------------------------------------------------------------------------------------------------------
// Thread pool: workers wait for a job; parallelFor hands out indices through an atomic counter and the
// calling thread works too.

namespace {

class ThreadPool {
 public:
  explicit ThreadPool(int workers) {
    for (int i = 0; i < workers; ++i) threads_.emplace_back([this] { loop(); });
  }
  ~ThreadPool() {
    {
      std::lock_guard<std::mutex> l(m_);
      stop_ = true;
    }
    cv_.notify_all();
    for (auto& t : threads_) t.join();
  }
  // body(index, worker) for index in [0, count); worker in [0, workers].
  void run(int count, const std::function<void(int, int)>& body) {
    std::atomic<int> next{0};
    std::atomic<int> done_workers{0};
    auto work = [&](int worker) {
      for (int i = next.fetch_add(1); i < count; i = next.fetch_add(1)) body(i, worker);
    };
    {
      std::lock_guard<std::mutex> l(m_);
      job_ = [&](int worker) {
        work(worker);
        done_workers.fetch_add(1);
      };
      ++generation_;
    }
    cv_.notify_all();
    work(0);
    std::unique_lock<std::mutex> l(m_);
    done_cv_.wait(l, [&] { return done_workers.load() == static_cast<int>(threads_.size()); });
    job_ = nullptr;
  }

 private:
  void loop() {
    int seen = 0;
    int me;
    {
      std::lock_guard<std::mutex> l(m_);
      me = ++registered_;
    }
    for (;;) {
      std::function<void(int)> job;
      {
        std::unique_lock<std::mutex> l(m_);
        cv_.wait(l, [&] { return stop_ || generation_ != seen; });
        if (stop_) return;
        seen = generation_;
        job = job_;
      }
      job(me);
      { std::lock_guard<std::mutex> l(m_); }
      done_cv_.notify_all();
    }
  }

  std::vector<std::thread> threads_;
  std::mutex m_;
  std::condition_variable cv_, done_cv_;
  std::function<void(int)> job_;
  int generation_ = 0;
  int registered_ = 0;
  bool stop_ = false;
};

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

constexpr int kFracBits = 16;
constexpr double kFixedOne = 65536.0;
constexpr int kTileWidth = 32;  // pixels per tile row; tiles are compact blocks so each pair's time window is short
// Per element, in (upsampled) samples: the 16.16 delay fits int32 (30000 x 2^16 < 2^31).
constexpr double kMaxDelaySamples = 30000.0;
// Padded pair buffer, in (upsampled) samples: indices fit 16 bits and pair sums (+ 1/2) stay below 2^32.
constexpr int64_t kMaxPaddedLength = 65536;

}  // namespace

// ---------------------------------------------------------------------------------------------------------

struct TfmEngine::Cache {
  std::vector<double> signature;
  int elements = 0;
  int samples = 0;
  int kept = 0;  // analytic samples [0, kept) stored per pair (the grid reads no later one)
  int tile = 0;
  int tiles = 0;
  std::vector<int32_t> delays;     // [tile][block][element][q % 8], 16.16 fixed-point sample index
                                   // halves (block = q / 8)
  std::vector<uint32_t> pixel_of;  // [tile][q] flat image index, UINT32_MAX for padding
  int pad_front = 0;
  int padded_length = 0;  // complex samples per pair buffer
  int pairs = 0;
  std::vector<int> pair_index;  // [i * E + j] -> buffer index, -1 when not summed
  std::vector<float> analytic;  // pairs x padded_length x (re, im)
  std::unique_ptr<ThreadPool> pool;
  std::vector<std::unique_ptr<AnalyticSignal<float>>> transformers;  // one per worker
  std::vector<std::vector<float>> scratch;                           // per worker
};

TfmEngine::TfmEngine(const TfmOptions& options) : options_(options), cache_(new Cache) {
  options_.validate("tfm");
  const int hw = std::max(1u, std::thread::hardware_concurrency());
  threads_ = options_.threads > 0 ? options_.threads : hw;
  if (threads_ > 1) cache_->pool.reset(new ThreadPool(threads_ - 1));
}

TfmEngine::~TfmEngine() = default;

std::string TfmEngine::kernelName() const {
  return detail::tfmKernelName(options_.portable_kernel, options_.interpolation == TfmInterpolation::kNearest);
}

template <typename F>
void TfmEngine::parallelFor(int count, F&& body) {
  if (cache_->pool) {
    cache_->pool->run(count, body);
  } else {
    for (int i = 0; i < count; ++i) body(i, 0);
  }
}

std::vector<double> delayTableSignature(const AcousticSetup& s, const ImagingGrid& g, const FmcData& fmc) {
  std::vector<double> v = {static_cast<double>(s.probe.elements),
                           s.probe.pitch,
                           s.probe.element_width,
                           static_cast<double>(static_cast<int>(s.couplant.type)),
                           s.couplant.velocity,
                           s.couplant.angle,
                           s.couplant.height,
                           s.couplant.x_offset,
                           s.specimen.c_l,
                           s.specimen.c_s,
                           static_cast<double>(static_cast<int>(s.mode)),
                           static_cast<double>(s.surface.planar),
                           g.x_min,
                           g.x_max,
                           g.z_min,
                           g.z_max,
                           static_cast<double>(g.nx),
                           static_cast<double>(g.nz),
                           fmc.samplingRate(),
                           fmc.startTime(),
                           static_cast<double>(fmc.sampleCount())};
  for (const auto& p : s.surface.points) {
    v.push_back(p.x);
    v.push_back(p.z);
  }
  return v;
}

bool sameDelayTableSignature(const std::vector<double>& a, const std::vector<double>& b) {
  if (a.size() != b.size()) return false;
  for (std::size_t i = 0; i < a.size(); ++i) {
    if (!(a[i] == b[i]) && !(std::isnan(a[i]) && std::isnan(b[i]))) return false;
  }
  return true;
}

namespace {

std::vector<double> setupSignature(const AcousticSetup& s, const ImagingGrid& g, const FmcData& fmc, int tile) {
  std::vector<double> v = delayTableSignature(s, g, fmc);
  v.push_back(static_cast<double>(tile));
  return v;
}

}  // namespace

void TfmEngine::buildDelays(const AcousticSetup& setup, const FmcData& fmc) {
  Cache& c = *cache_;
  const ImagingGrid& g = options_.grid;
  const int E = setup.probe.elements;
  const int T = options_.tile_pixels;
  const int tile_rows = T / kTileWidth > 0 ? T / kTileWidth : 1;
  const int tw = std::min(kTileWidth, T);
  const int tiles_x = (g.nx + tw - 1) / tw;
  const int tiles_z = (g.nz + tile_rows - 1) / tile_rows;
  c.elements = E;
  c.samples = fmc.sampleCount() * options_.upsample;
  c.tile = T;
  c.tiles = tiles_x * tiles_z;
  c.delays.assign(static_cast<std::size_t>(c.tiles) * E * T, 0);
  c.pixel_of.assign(static_cast<std::size_t>(c.tiles) * T, std::numeric_limits<uint32_t>::max());

  const RaySolver solver(setup);
  const std::vector<Point2> elements = setup.elementPositions();
  // Delays in samples of the upsampled record: fs U.
  const double fs = fmc.samplingRate() * options_.upsample;
  const double half_start = 0.5 * fmc.startTime() * fs;
  std::vector<int32_t> lo(threads_, std::numeric_limits<int32_t>::max());
  std::vector<int32_t> hi(threads_, std::numeric_limits<int32_t>::min());
  bool too_far = false;
  parallelFor(c.tiles, [&](int tile, int worker) {
    const int tx0 = (tile % tiles_x) * tw, tz0 = (tile / tiles_x) * tile_rows;
    int32_t* d = &c.delays[static_cast<std::size_t>(tile) * E * T];
    uint32_t* pix = &c.pixel_of[static_cast<std::size_t>(tile) * T];
    for (int q = 0; q < T; ++q) {
      // Padding pixels repeat the tile's last valid pixel so their (discarded) sums stay in range.
      int ix = tx0 + q % tw, iz = tz0 + q / tw;
      const bool valid = ix < g.nx && iz < g.nz;
      ix = std::min(ix, g.nx - 1);
      iz = std::min(iz, g.nz - 1);
      if (valid) pix[q] = static_cast<uint32_t>(iz) * g.nx + ix;
      const Point2 p{g.x(ix), g.z(iz)};
      for (int e = 0; e < E; ++e) {
        const double s = solver.time(elements[e], p) * fs - half_start;
        if (!(std::fabs(s) < kMaxDelaySamples)) {
          too_far = true;
          continue;
        }
        const int32_t v = static_cast<int32_t>(std::lround(s * kFixedOne));
        d[(static_cast<std::size_t>(q / detail::kTfmBlock) * E + e) * detail::kTfmBlock + q % detail::kTfmBlock] = v;
        lo[worker] = std::min(lo[worker], v);
        hi[worker] = std::max(hi[worker], v);
      }
    }
  });
  if (too_far)
    throw DataError("TfmEngine: a pixel lies more than 30000 samples (of the record upsampled x" +
                    std::to_string(options_.upsample) + ") away; shrink the grid or lower tfm.upsample");
  const int64_t min_d = *std::min_element(lo.begin(), lo.end());
  const int64_t max_d = *std::max_element(hi.begin(), hi.end());
  // Sample index of a pair sum is (d_i + d_j) >> 16; pad so that it and the next sample are always inside.
  const int64_t min_k = (2 * min_d) >> kFracBits;
  const int64_t max_k = ((2 * max_d) >> kFracBits) + 1;
  // (Nearest reads (d_i + d_j + 2^15) >> 16, at most max_k as well.)
  int64_t pad_front = std::max<int64_t>(0, -min_k) + 1;
  pad_front += pad_front % 2;  // even, so that each delay can carry half of it exactly
  // Only the samples the grid reads are kept (indices up to max_k): a long record imaged near its start costs no
  // memory, and the 16-bit index limit is the grid's reach, not the record's length.
  const int64_t kept = std::clamp<int64_t>(max_k + 1, 0, c.samples);
  const int64_t padded_length = pad_front + std::max<int64_t>(0, max_k + 1) + 2;
  if (padded_length > kMaxPaddedLength)
    throw DataError("TfmEngine: the grid's delays span " + std::to_string(padded_length) +
                    " samples of the record upsampled x" + std::to_string(options_.upsample) + " (" +
                    std::to_string(pad_front) + " before its start, up to sample " + std::to_string(max_k) + " of " +
                    std::to_string(c.samples) +
                    " recorded), more than the kernel's 16-bit sample index "
                    "reaches (" +
                    std::to_string(kMaxPaddedLength) + "); shrink the grid or lower tfm.upsample");
  c.kept = static_cast<int>(kept);
  c.pad_front = static_cast<int>(pad_front);
  c.padded_length = static_cast<int>(padded_length);
  const int32_t half_pad = static_cast<int32_t>(c.pad_front / 2) << kFracBits;
  for (int32_t& v : c.delays) v += half_pad;

  c.pair_index.assign(static_cast<std::size_t>(E) * E, -1);
  int pairs = 0;
  for (int i = 0; i < E; ++i) {
    for (int j = (options_.matrix == MatrixMode::kHalf ? i : 0); j < E; ++j) c.pair_index[i * E + j] = pairs++;
  }
  c.pairs = pairs;
  c.analytic.assign(static_cast<std::size_t>(pairs) * c.padded_length * 2, 0.0f);
  c.transformers.clear();
  c.scratch.clear();
  ++builds_;
}

void TfmEngine::preprocess(const FmcData& fmc) {
  Cache& c = *cache_;
  const int E = c.elements, N = fmc.sampleCount();  // c.samples = N x upsample analytic samples per pair
  if (c.transformers.size() != static_cast<std::size_t>(threads_)) {
    c.transformers.clear();
    for (int t = 0; t < threads_; ++t)
      c.transformers.emplace_back(
          new AnalyticSignal<float>(N, fmc.samplingRate(), options_.band_pass, options_.upsample));
    c.scratch.assign(threads_, std::vector<float>(2 * static_cast<std::size_t>(N)));
  }
  if (c.kept <= 0) return;  // the grid reads nothing of the record: every pair buffer stays zero
  const bool half = options_.matrix == MatrixMode::kHalf;
  parallelFor(E, [&](int i, int worker) {
    float* a = c.scratch[worker].data();
    float* b = a + N;
    for (int j = half ? i : 0; j < E; ++j) {
      fmc.ascan(i, j, a);
      if (half && j != i) {
        // Reciprocity: h_ij and h_ji share the delay tau_i + tau_j, so their sum is imaged once.
        fmc.ascan(j, i, b);
        for (int t = 0; t < N; ++t) a[t] += b[t];
      }
      auto* dst = reinterpret_cast<std::complex<float>*>(
          &c.analytic[(static_cast<std::size_t>(c.pair_index[i * E + j]) * c.padded_length + c.pad_front) * 2]);
      c.transformers[worker]->transform(a, dst, c.kept);
    }
  });
}

TfmImage TfmEngine::form(const FmcData& fmc, const AcousticSetup& setup) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const int E = setup.probe.elements;
  if (fmc.txCount() != E || fmc.rxCount() != E)
    throw DataError("TfmEngine::form: FMC is " + std::to_string(fmc.txCount()) + "x" + std::to_string(fmc.rxCount()) +
                    " but the probe has " + std::to_string(E) + " elements");
  if (fmc.sampleCount() < 2) throw DataError("TfmEngine::form: A-scans need at least 2 samples");
  setup.validate();
  Cache& c = *cache_;
  const std::vector<double> sig = setupSignature(setup, options_.grid, fmc, options_.tile_pixels);
  timings_ = TfmTimings{};
  if (!sameDelayTableSignature(sig, c.signature)) {
    c.signature.clear();
    buildDelays(setup, fmc);
    c.signature = sig;
  }
  const auto t1 = Clock::now();
  preprocess(fmc);
  const auto t2 = Clock::now();

  TfmImage image;
  image.grid = options_.grid;
  image.amplitude.assign(options_.grid.pixels(), 0.0f);
  const int T = c.tile;
  std::vector<std::vector<float>> acc(threads_, std::vector<float>(2 * static_cast<std::size_t>(T)));
  detail::KernelArgs args;
  args.nearest = options_.interpolation == TfmInterpolation::kNearest;
  args.elements = E;
  args.tile = T;
  args.half = options_.matrix == MatrixMode::kHalf;
  args.padded_length = c.padded_length;
  args.pad_front = c.pad_front;
  args.analytic = c.analytic.data();
  args.pair_index = c.pair_index.data();
  parallelFor(c.tiles, [&](int tile, int worker) {
    float* re = acc[worker].data();
    float* im = re + T;
    detail::sumTile(args, &c.delays[static_cast<std::size_t>(tile) * E * T], re, im, options_.portable_kernel);
    const uint32_t* pix = &c.pixel_of[static_cast<std::size_t>(tile) * T];
    for (int q = 0; q < T; ++q) {
      if (pix[q] != std::numeric_limits<uint32_t>::max())
        image.amplitude[pix[q]] = std::sqrt(re[q] * re[q] + im[q] * im[q]);
    }
  });
  const auto t3 = Clock::now();
  timings_.delay_table = seconds(t0, t1);
  timings_.preprocess = seconds(t1, t2);
  timings_.sum = seconds(t2, t3);
  return image;
}

// ---------------------------------------------------------------------------------------------------------

TfmImage naiveTfm(const FmcData& fmc, const AcousticSetup& setup, const TfmOptions& options,
                  const std::vector<std::size_t>& pixel_subset, NaiveDelays delays) {
  setup.validate();
  const ImagingGrid& grid = options.grid;
  grid.validate("grid");
  options.band_pass.validate("band_pass");
  // A reference may be finer than the engine allows (1..8).
  require(options.upsample >= 1 && options.upsample <= 64, "upsample", "naiveTfm: must be in [1, 64]");
  const int E = setup.probe.elements, N = fmc.sampleCount();
  if (fmc.txCount() != E || fmc.rxCount() != E) throw DataError("naiveTfm: FMC size does not match the probe");
  const int U = options.upsample;
  const long M = static_cast<long>(N) * U;  // samples of the upsampled analytic record
  const double fs = fmc.samplingRate() * U, t0 = fmc.startTime();
  const bool nearest = options.interpolation == TfmInterpolation::kNearest;
  AnalyticSignal<double> hilbert(N, fmc.samplingRate(), options.band_pass, U);
  std::vector<std::complex<double>> h(static_cast<std::size_t>(E) * E * M);
  std::vector<double> real(N);
  std::vector<float> tmp(N);
  for (int i = 0; i < E; ++i) {
    for (int j = 0; j < E; ++j) {
      fmc.ascan(i, j, tmp.data());
      for (int t = 0; t < N; ++t) real[t] = tmp[t];
      hilbert.transform(real.data(), &h[(static_cast<std::size_t>(i) * E + j) * M]);
    }
  }
  const RaySolver solver(setup);
  const std::vector<Point2> elements = setup.elementPositions();
  TfmImage image;
  image.grid = grid;
  image.amplitude.assign(grid.pixels(), 0.0f);
  std::vector<std::size_t> pixels = pixel_subset;
  if (pixels.empty()) {
    pixels.resize(grid.pixels());
    for (std::size_t k = 0; k < pixels.size(); ++k) pixels[k] = k;
  }
  auto sample = [M](const std::complex<double>* a, long k) { return (k >= 0 && k < M) ? a[k] : 0.0; };
  std::vector<double> tau(E);
  // kEngineRounding: each element's delay in samples, less half the start offset, rounded to 2^-16 (TfmEngine).
  std::vector<int64_t> fixed(E);
  const bool rounded = delays == NaiveDelays::kEngineRounding;
  for (std::size_t pixel : pixels) {
    const Point2 p{grid.x(static_cast<int>(pixel % grid.nx)), grid.z(static_cast<int>(pixel / grid.nx))};
    for (int e = 0; e < E; ++e) {
      tau[e] = solver.time(elements[e], p);
      if (rounded) fixed[e] = std::llround((tau[e] * fs - 0.5 * t0 * fs) * 65536.0);
    }
    std::complex<double> sum(0.0, 0.0);
    for (int i = 0; i < E; ++i) {
      for (int j = 0; j < E; ++j) {
        const double s = rounded ? static_cast<double>(fixed[i] + fixed[j]) / 65536.0 : (tau[i] + tau[j] - t0) * fs;
        const std::complex<double>* a = &h[(static_cast<std::size_t>(i) * E + j) * M];
        if (nearest) {
          sum += sample(a, static_cast<long>(std::floor(s + 0.5)));  // round half up
        } else {
          const double k = std::floor(s);
          const double f = s - k;
          const long k0 = static_cast<long>(k);
          sum += sample(a, k0) * (1.0 - f) + sample(a, k0 + 1) * f;
        }
      }
    }
    image.amplitude[pixel] = static_cast<float>(std::abs(sum));
  }
  return image;
}

}  // namespace snake_ut
