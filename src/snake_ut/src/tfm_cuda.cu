// CUDA backend of the TFM engine (include/snake_ut/tfm_cuda.h). Compiled only where cmake/cuda.cmake finds a
// CUDA compiler; src/tfm_cuda_unavailable.cpp stands in elsewhere.
#include <cuda_runtime.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <complex>
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>
#include <vector>

#include "options_util.h"
#include "snake_ut/errors.h"
#include "snake_ut/ray_tracing.h"
#include "snake_ut/signal.h"
#include "snake_ut/tfm.h"
#include "snake_ut/tfm_cuda.h"

namespace snake_ut {

namespace {

constexpr int kFracBits = 16;
constexpr double kFixedOne = 65536.0;
// Per element, in samples of the upsampled record, so that a signed sum of two (+ 1/2) always fits in int32 (the
// CPU engine, which pads its records, allows 30000).
constexpr double kMaxDelaySamples = 15000.0;
constexpr int kChunks = 8;                    // upload + sum pieces per frame, overlapping the CPU transforms
constexpr int kMaxBlock = 128;                // pixels (threads) per block
constexpr std::size_t kPreferredShared = 32 * 1024;  // delays per block in shared memory, bytes

void check(cudaError_t e, const char* what) {
  if (e != cudaSuccess) {
    cudaGetLastError();  // clears a non-sticky error so that the next call starts clean
    throw CudaError(std::string("TfmEngineCuda: ") + what + ": " + cudaGetErrorString(e));
  }
}

double seconds(std::chrono::steady_clock::time_point a, std::chrono::steady_clock::time_point b) {
  return std::chrono::duration<double>(b - a).count();
}

/** Device (or pinned host) memory for n values of T, reallocated only when n changes. */
template <typename T, bool kPinnedHost>
class CudaBuffer {
 public:
  CudaBuffer() = default;
  ~CudaBuffer() { release(); }
  CudaBuffer(const CudaBuffer&) = delete;
  CudaBuffer& operator=(const CudaBuffer&) = delete;

  void resize(std::size_t n, const char* what) {
    if (n == n_ && p_) return;
    release();
    void* p = nullptr;
    check(kPinnedHost ? cudaMallocHost(&p, n * sizeof(T)) : cudaMalloc(&p, n * sizeof(T)), what);
    p_ = static_cast<T*>(p);
    n_ = n;
  }
  T* get() const { return p_; }

 private:
  void release() {
    if (p_) kPinnedHost ? cudaFreeHost(p_) : cudaFree(p_);
    p_ = nullptr;
    n_ = 0;
  }
  T* p_ = nullptr;
  std::size_t n_ = 0;
};

/** body(index, worker) for index in [0, count) on `threads` std::threads handing out indices in order. */
template <typename F>
void parallelFor(int threads, int count, F&& body) {
  std::atomic<int> next{0};
  std::exception_ptr error;
  std::mutex m;
  auto work = [&](int worker) {
    try {
      for (int i = next.fetch_add(1); i < count; i = next.fetch_add(1)) body(i, worker);
    } catch (...) {
      std::lock_guard<std::mutex> l(m);
      if (!error) error = std::current_exception();
      next = count;
    }
  };
  std::vector<std::thread> pool;
  for (int w = 1; w < threads; ++w) pool.emplace_back(work, w);
  work(0);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
}

// ---------------------------------------------------------------------------------------------------------
// Kernels

/**
 * acc[p] += sum over transmitters i in [i0, i1), receivers j (from i when half) of h_ij at sample (d_i + d_j)
 * in 16.16 fixed point, zero outside [0, samples): kNearest the sample (d_i + d_j + 2^15) >> 16 (round half up,
 * as TfmEngine), else linearly interpolated. delays: [element][pixel];
 * h: the pairs of rows i0.. in order, `samples` values each. Each thread keeps its pixel's delays in its own
 * column of shared memory ([element][thread]: conflict-free, no synchronisation needed).
 */
template <bool kNearest>
__global__ void sumPairs(const int32_t* __restrict__ delays, int pixels, int elements, int i0, int i1, int half,
                         const float2* __restrict__ h, int samples, float2* __restrict__ acc) {
  extern __shared__ int32_t column[];
  const int t = threadIdx.x, stride = blockDim.x;
  const int p = blockIdx.x * stride + t;
  const int pc = min(p, pixels - 1);
  for (int e = 0; e < elements; ++e) column[e * stride + t] = delays[static_cast<std::size_t>(e) * pixels + pc];
  const unsigned n = static_cast<unsigned>(samples);
  const float2 zero = make_float2(0.0f, 0.0f);
  float re = 0.0f, im = 0.0f;
  const float2* a = h;
  for (int i = i0; i < i1; ++i) {
    const int32_t di = column[i * stride + t];
#pragma unroll 4  // independent gathers in flight: the loop is bound by memory latency, occupancy by shared memory
    for (int j = half ? i : 0; j < elements; ++j, a += samples) {
      const int32_t s = di + column[j * stride + t];
      if (kNearest) {
        const int k = (s + (1 << (kFracBits - 1))) >> kFracBits;  // floor(s + 1/2): arithmetic shift
        const float2 v = static_cast<unsigned>(k) < n ? __ldg(a + k) : zero;
        re += v.x;
        im += v.y;
      } else {
        const int k = s >> kFracBits;  // floor: arithmetic shift
        const float f = static_cast<float>(s & 0xFFFF) * (1.0f / 65536.0f);
        const float2 v0 = static_cast<unsigned>(k) < n ? __ldg(a + k) : zero;
        const float2 v1 = static_cast<unsigned>(k + 1) < n ? __ldg(a + k + 1) : zero;
        re += v0.x + f * (v1.x - v0.x);
        im += v0.y + f * (v1.y - v0.y);
      }
    }
  }
  if (p < pixels) {
    float2 sum = acc[p];
    sum.x += re;
    sum.y += im;
    acc[p] = sum;
  }
}

__global__ void magnitude(const float2* __restrict__ acc, int pixels, float* __restrict__ out) {
  const int p = blockIdx.x * blockDim.x + threadIdx.x;
  if (p < pixels) out[p] = sqrtf(acc[p].x * acc[p].x + acc[p].y * acc[p].y);
}

}  // namespace

struct TfmEngineCuda::Impl {
  ~Impl() {
    if (stream) cudaStreamDestroy(stream);
  }
  cudaStream_t stream = nullptr;
  int shared_limit = 0;        // opt-in shared memory per block (bytes)
  std::vector<double> signature;
  int elements = 0, samples = 0, pairs = 0, pixels = 0;
  int block = kMaxBlock;       // pixels per block
  std::vector<int> row_pair0;  // first pair of transmitter row i; [elements] = pairs
  std::vector<int> chunk_row0; // first row of each chunk; back() = elements
  std::vector<int> chunk_of;   // chunk of each row
  CudaBuffer<int32_t, false> delays;          // [element][pixel], 16.16 fixed point
  CudaBuffer<float2, false> analytic;         // pairs x samples
  CudaBuffer<float2, false> acc;              // complex sum per pixel
  CudaBuffer<float, false> image;             // |acc|
  CudaBuffer<std::complex<float>, true> host; // pinned analytic A-scans, pairs x samples
  std::vector<std::unique_ptr<AnalyticSignal<float>>> transformers;  // one per worker
  std::vector<std::vector<float>> scratch;                           // per worker, 2 A-scans
};

TfmEngineCuda::TfmEngineCuda(const TfmOptions& options, int device)
    : options_(options), device_(device), impl_(new Impl) {
  options_.validate("tfm");
  if (device_ < 0) detail::invalid("device", "must be >= 0");
  const int hw = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads_ = options_.threads > 0 ? options_.threads : hw;
}

TfmEngineCuda::~TfmEngineCuda() = default;

std::string TfmEngineCuda::unavailableReason() {
  int n = 0;
  const cudaError_t e = cudaGetDeviceCount(&n);
  if (e != cudaSuccess) {
    cudaGetLastError();
    int driver = 0, runtime = 0;
    cudaDriverGetVersion(&driver);  // 0: no driver installed
    cudaRuntimeGetVersion(&runtime);
    auto version = [](int v) { return std::to_string(v / 1000) + "." + std::to_string(v % 1000 / 10); };
    return std::string("cudaGetDeviceCount: ") + cudaGetErrorString(e) +
           (driver == 0 ? std::string(" (no NVIDIA driver installed)")
                        : " (the driver supports CUDA " + version(driver) + ", this runtime is " + version(runtime) +
                              ")");
  }
  return n > 0 ? "" : "no CUDA device present";
}

bool TfmEngineCuda::available() { return unavailableReason().empty(); }

TfmImage TfmEngineCuda::form(const FmcData& fmc, const AcousticSetup& setup) {
  using Clock = std::chrono::steady_clock;
  const auto t0 = Clock::now();
  const int E = setup.probe.elements, N = fmc.sampleCount();
  const int U = options_.upsample, M = N * U;  // M: samples per pair of the upsampled analytic record
  const bool nearest = options_.interpolation == TfmInterpolation::kNearest;
  if (fmc.txCount() != E || fmc.rxCount() != E)
    throw DataError("TfmEngineCuda::form: FMC is " + std::to_string(fmc.txCount()) + "x" +
                    std::to_string(fmc.rxCount()) + " but the probe has " + std::to_string(E) + " elements");
  if (N < 2) throw DataError("TfmEngineCuda::form: A-scans need at least 2 samples");
  setup.validate();
  const ImagingGrid& g = options_.grid;
  if (g.pixels() > static_cast<std::size_t>(std::numeric_limits<int>::max()) / 2)
    throw DataError("TfmEngineCuda::form: grid of " + std::to_string(g.pixels()) + " pixels is too large");
  Impl& c = *impl_;

  if (!c.stream) {
    const std::string reason = unavailableReason();
    if (!reason.empty()) throw CudaError("TfmEngineCuda: no CUDA device: " + reason);
    int count = 0;
    check(cudaGetDeviceCount(&count), "cudaGetDeviceCount");
    if (device_ >= count)
      throw CudaError("TfmEngineCuda: device " + std::to_string(device_) + " requested, " + std::to_string(count) +
                      " present");
    check(cudaSetDevice(device_), "cudaSetDevice");
    cudaDeviceProp prop;
    check(cudaGetDeviceProperties(&prop, device_), "cudaGetDeviceProperties");
    c.shared_limit = static_cast<int>(prop.sharedMemPerBlockOptin);
    check(cudaStreamCreateWithFlags(&c.stream, cudaStreamNonBlocking), "cudaStreamCreate");
    device_name_ = prop.name;
  }
  check(cudaSetDevice(device_), "cudaSetDevice");
  timings_ = TfmTimings{};

  // Delay table, on the CPU by the package's ray solver, uploaded once per setup.
  const std::vector<double> sig = delayTableSignature(setup, g, fmc);
  if (!sameDelayTableSignature(sig, c.signature)) {
    c.signature.clear();
    const int pixels = static_cast<int>(g.pixels());
    int block = kMaxBlock;
    while (block > 32 && static_cast<std::size_t>(block) * E * sizeof(int32_t) > kPreferredShared) block /= 2;
    const std::size_t shared = static_cast<std::size_t>(block) * E * sizeof(int32_t);
    if (shared > static_cast<std::size_t>(c.shared_limit))
      throw DataError("TfmEngineCuda::form: " + std::to_string(E) + " elements need " + std::to_string(shared) +
                      " bytes of shared memory per block, the device has " + std::to_string(c.shared_limit));
    check(cudaFuncSetAttribute(sumPairs<true>, cudaFuncAttributeMaxDynamicSharedMemorySize, static_cast<int>(shared)),
          "cudaFuncSetAttribute");
    check(cudaFuncSetAttribute(sumPairs<false>, cudaFuncAttributeMaxDynamicSharedMemorySize, static_cast<int>(shared)),
          "cudaFuncSetAttribute");
    const RaySolver solver(setup);
    const std::vector<Point2> el = setup.elementPositions();
    // Delays in samples of the upsampled record (fs U), rounded as TfmEngine rounds them.
    const double fs = fmc.samplingRate() * U, half_start = 0.5 * fmc.startTime() * fs;
    std::vector<int32_t> d(static_cast<std::size_t>(E) * pixels);
    std::atomic<bool> too_far{false};
    parallelFor(threads_, g.nz, [&](int iz, int) {
      for (int ix = 0; ix < g.nx; ++ix) {
        const std::size_t p = static_cast<std::size_t>(iz) * g.nx + ix;
        for (int e = 0; e < E; ++e) {
          const double s = solver.time(el[e], Point2{g.x(ix), g.z(iz)}) * fs - half_start;
          if (!(std::fabs(s) < kMaxDelaySamples)) {
            too_far = true;
            continue;
          }
          d[static_cast<std::size_t>(e) * pixels + p] = static_cast<int32_t>(std::lround(s * kFixedOne));
        }
      }
    });
    if (too_far)
      throw DataError("TfmEngineCuda: a pixel lies more than 15000 samples (of the record upsampled x" +
                      std::to_string(U) + ") away; shrink the grid or lower tfm.upsample");

    const bool half = options_.matrix == MatrixMode::kHalf;
    c.row_pair0.assign(E + 1, 0);
    for (int i = 0; i < E; ++i) c.row_pair0[i + 1] = c.row_pair0[i] + (half ? E - i : E);
    c.pairs = c.row_pair0[E];
    // Chunks of about equal pair counts, so that each upload + sum overlaps the CPU's next chunk.
    c.chunk_row0.assign(1, 0);
    c.chunk_of.assign(E, 0);
    const int per_chunk = (c.pairs + kChunks - 1) / kChunks;
    for (int i = 0; i < E; ++i) {
      if (c.row_pair0[i] - c.row_pair0[c.chunk_row0.back()] >= per_chunk) c.chunk_row0.push_back(i);
      c.chunk_of[i] = static_cast<int>(c.chunk_row0.size()) - 1;
    }
    c.chunk_row0.push_back(E);

    const std::size_t values = static_cast<std::size_t>(c.pairs) * M;
    c.delays.resize(d.size(), "cudaMalloc(delays)");
    c.analytic.resize(values, "cudaMalloc(analytic)");
    c.acc.resize(pixels, "cudaMalloc(accumulator)");
    c.image.resize(pixels, "cudaMalloc(image)");
    c.host.resize(values, "cudaMallocHost(analytic)");
    check(cudaMemcpy(c.delays.get(), d.data(), d.size() * sizeof(int32_t), cudaMemcpyHostToDevice),
          "cudaMemcpy(delays)");
    c.transformers.clear();
    for (int w = 0; w < threads_; ++w)
      c.transformers.emplace_back(new AnalyticSignal<float>(N, fmc.samplingRate(), options_.band_pass, U));
    c.scratch.assign(threads_, std::vector<float>(2 * static_cast<std::size_t>(N)));
    c.elements = E;
    c.samples = M;
    c.pixels = pixels;
    c.block = block;
    c.signature = sig;
    ++builds_;
  }
  const auto t1 = Clock::now();

  // Analytic A-scans on the CPU workers, row by row into pinned memory; this thread uploads and sums each
  // chunk as soon as its rows are done.
  const bool half = options_.matrix == MatrixMode::kHalf;
  const int chunks = static_cast<int>(c.chunk_row0.size()) - 1;
  std::vector<int> rows_done(chunks, 0);
  std::mutex m;
  std::condition_variable cv;
  std::atomic<bool> stop{false};
  std::exception_ptr error;
  std::atomic<int> next_row{0};
  auto work = [&](int w) {
    try {
      float* a = c.scratch[w].data();
      float* b = a + N;
      for (int i = next_row.fetch_add(1); i < E && !stop; i = next_row.fetch_add(1)) {
        std::complex<float>* dst = c.host.get() + static_cast<std::size_t>(c.row_pair0[i]) * M;
        for (int j = half ? i : 0; j < E; ++j, dst += M) {
          fmc.ascan(i, j, a);
          if (half && j != i) {
            fmc.ascan(j, i, b);  // reciprocity: h_ij and h_ji share the delay tau_i + tau_j
            for (int t = 0; t < N; ++t) a[t] += b[t];
          }
          c.transformers[w]->transform(a, dst);
        }
        std::lock_guard<std::mutex> l(m);
        ++rows_done[c.chunk_of[i]];
        cv.notify_all();
      }
    } catch (...) {
      std::lock_guard<std::mutex> l(m);
      if (!error) error = std::current_exception();
      stop = true;
      cv.notify_all();
    }
  };
  std::vector<std::thread> pool;
  auto join = [&] {
    for (auto& t : pool) t.join();
    pool.clear();
  };
  auto t2 = t1;
  try {
    check(cudaMemsetAsync(c.acc.get(), 0, static_cast<std::size_t>(c.pixels) * sizeof(float2), c.stream),
          "cudaMemsetAsync(accumulator)");
    for (int w = 0; w < threads_; ++w) pool.emplace_back(work, w);
    const std::size_t shared = static_cast<std::size_t>(c.block) * E * sizeof(int32_t);
    const int blocks = (c.pixels + c.block - 1) / c.block;
    for (int k = 0; k < chunks; ++k) {
      const int i0 = c.chunk_row0[k], i1 = c.chunk_row0[k + 1];
      {
        std::unique_lock<std::mutex> l(m);
        cv.wait(l, [&] { return stop || rows_done[k] == i1 - i0; });
        if (error) std::rethrow_exception(error);
      }
      const std::size_t first = static_cast<std::size_t>(c.row_pair0[i0]) * M;
      const std::size_t count = static_cast<std::size_t>(c.row_pair0[i1] - c.row_pair0[i0]) * M;
      check(cudaMemcpyAsync(c.analytic.get() + first, c.host.get() + first, count * sizeof(float2),
                            cudaMemcpyHostToDevice, c.stream),
            "cudaMemcpyAsync(analytic)");
      const auto kernel = nearest ? sumPairs<true> : sumPairs<false>;
      kernel<<<blocks, c.block, shared, c.stream>>>(c.delays.get(), c.pixels, E, i0, i1, half ? 1 : 0,
                                                    c.analytic.get() + first, M, c.acc.get());
      check(cudaGetLastError(), "sumPairs launch");
    }
    join();
    t2 = Clock::now();
    magnitude<<<(c.pixels + 255) / 256, 256, 0, c.stream>>>(c.acc.get(), c.pixels, c.image.get());
    check(cudaGetLastError(), "magnitude launch");
  } catch (...) {
    stop = true;
    join();
    cudaStreamSynchronize(c.stream);
    throw;
  }
  TfmImage out;
  out.grid = g;
  out.amplitude.resize(g.pixels());
  check(cudaMemcpyAsync(out.amplitude.data(), c.image.get(), out.amplitude.size() * sizeof(float),
                        cudaMemcpyDeviceToHost, c.stream),
        "cudaMemcpyAsync(image)");
  check(cudaStreamSynchronize(c.stream), "cudaStreamSynchronize");
  const auto t3 = Clock::now();
  timings_.delay_table = seconds(t0, t1);
  timings_.preprocess = seconds(t1, t2);
  timings_.sum = seconds(t2, t3);
  return out;
}

}  // namespace snake_ut
