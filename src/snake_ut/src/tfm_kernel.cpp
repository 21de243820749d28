#include "tfm_kernel.h"

#include <algorithm>
#include <cstddef>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <cstdlib>

namespace snake_ut {
namespace detail {

namespace {

// One pair's contribution to the tile. Written so the compiler vectorises the index arithmetic; the sample
// fetch is a gather either way. h points at the start of the pair buffer (the delays include the front padding).
template <int kUnused>
__attribute__((always_inline)) inline void accumulatePair(const float* __restrict h, const int32_t* __restrict di, const int32_t* __restrict dj,
                           int tile, float* __restrict re, float* __restrict im) {
  constexpr float kScale = 1.0f / 65536.0f;
  for (int q = 0; q < tile; ++q) {
    const uint32_t d = static_cast<uint32_t>(di[q]) + static_cast<uint32_t>(dj[q]);
    const uint32_t k = d >> 16;
    const float f = static_cast<float>(d & 0xFFFF) * kScale;
    const float* s = h + 2 * k;
    re[q] += s[0] + f * (s[2] - s[0]);
    im[q] += s[1] + f * (s[3] - s[1]);
  }
}

template <int kVariant>
__attribute__((always_inline)) inline void sumTileImpl(const KernelArgs& a, const int32_t* delays, float* re, float* im) {
  const int E = a.elements, T = a.tile;
  std::fill(re, re + T, 0.0f);
  std::fill(im, im + T, 0.0f);
  for (int i = 0; i < E; ++i) {
    const int32_t* di = delays + static_cast<std::size_t>(i) * T;
    for (int j = a.half ? i : 0; j < E; ++j) {
      const float* h = a.analytic + static_cast<std::size_t>(a.pair_index[i * E + j]) * a.padded_length * 2;
      accumulatePair<kVariant>(h, di, delays + static_cast<std::size_t>(j) * T, T, re, im);
    }
  }
}

void sumTileGeneric(const KernelArgs& a, const int32_t* delays, float* re, float* im) {
  sumTileImpl<0>(a, delays, re, im);
}

#if defined(__x86_64__) && defined(__GNUC__)
#define SNAKE_UT_HAVE_AVX2_CLONE 1
// Hand-scheduled x86 kernel. Per transmitter i and block of 8 pixels the accumulators stay in registers
// while the receivers j stream past; one unaligned 16-byte load fetches samples k and k+1 (re, im, re, im)
// of a pixel, and the interpolation weights (1 - f, f) are applied in lane pairs that a final hadd folds.
// 128-bit vectors on purpose: on the 2-core Zen host 256-bit ops are split in two and gathers are slow.
__attribute__((target("avx2,fma"))) void sumTileAvx2(const KernelArgs& a, const int32_t* delays, float* re,
                                                      float* im) {
  const int E = a.elements, T = a.tile;
  const __m128i mask = _mm_set1_epi32(0xFFFF);
  const __m128 scale = _mm_set1_ps(1.0f / 65536.0f);
  const __m128 one = _mm_set1_ps(1.0f);
  alignas(16) uint32_t k[8];
  std::fill(re, re + T, 0.0f);
  std::fill(im, im + T, 0.0f);
  const double* base = reinterpret_cast<const double*>(a.analytic);  // one complex float = 8 bytes
  for (int i = 0; i < E; ++i) {
    const int32_t* di = delays + static_cast<std::size_t>(i) * T;
    const int j0 = a.half ? i : 0;
    for (int q = 0; q < T; q += 8) {
      __m128 r01 = _mm_setzero_ps(), r23 = _mm_setzero_ps(), r45 = _mm_setzero_ps(), r67 = _mm_setzero_ps();
      __m128 i01 = _mm_setzero_ps(), i23 = _mm_setzero_ps(), i45 = _mm_setzero_ps(), i67 = _mm_setzero_ps();
      const __m128i* dq = reinterpret_cast<const __m128i*>(di + q);
      for (int j = j0; j < E; ++j) {
        // Delays include half the front padding each, so the pair sum is a non-negative index into the buffer.
        const double* h = base + static_cast<std::size_t>(a.pair_index[i * E + j]) * a.padded_length;
        const int32_t* dj = delays + static_cast<std::size_t>(j) * T + q;
        const __m128i d0 = _mm_add_epi32(_mm_loadu_si128(dq), _mm_loadu_si128(reinterpret_cast<const __m128i*>(dj)));
        const __m128i d1 =
            _mm_add_epi32(_mm_loadu_si128(dq + 1), _mm_loadu_si128(reinterpret_cast<const __m128i*>(dj + 4)));
        _mm_store_si128(reinterpret_cast<__m128i*>(k), _mm_srli_epi32(d0, 16));
        _mm_store_si128(reinterpret_cast<__m128i*>(k + 4), _mm_srli_epi32(d1, 16));
        // Read the indices back as scalar loads (2 per cycle) rather than let the compiler turn them into
        // vpextrd, which costs two micro-ops each on AMD.
        __asm__ __volatile__("" : "+m"(k));
        const __m128 f0 = _mm_mul_ps(_mm_cvtepi32_ps(_mm_and_si128(d0, mask)), scale);
        const __m128 f1 = _mm_mul_ps(_mm_cvtepi32_ps(_mm_and_si128(d1, mask)), scale);
        const __m128 g0 = _mm_sub_ps(one, f0), g1 = _mm_sub_ps(one, f1);
        const __m128 w01 = _mm_unpacklo_ps(g0, f0), w23 = _mm_unpackhi_ps(g0, f0);
        const __m128 w45 = _mm_unpacklo_ps(g1, f1), w67 = _mm_unpackhi_ps(g1, f1);
#define SNAKE_UT_PAIR(A, B, W, R, I)                                                       \
  {                                                                                        \
    const __m128 va = _mm_loadu_ps(reinterpret_cast<const float*>(h + k[A]));              \
    const __m128 vb = _mm_loadu_ps(reinterpret_cast<const float*>(h + k[B]));              \
    R = _mm_fmadd_ps(_mm_shuffle_ps(va, vb, _MM_SHUFFLE(2, 0, 2, 0)), W, R);               \
    I = _mm_fmadd_ps(_mm_shuffle_ps(va, vb, _MM_SHUFFLE(3, 1, 3, 1)), W, I);               \
  }
        SNAKE_UT_PAIR(0, 1, w01, r01, i01)
        SNAKE_UT_PAIR(2, 3, w23, r23, i23)
        SNAKE_UT_PAIR(4, 5, w45, r45, i45)
        SNAKE_UT_PAIR(6, 7, w67, r67, i67)
#undef SNAKE_UT_PAIR
      }
      _mm_storeu_ps(re + q, _mm_add_ps(_mm_loadu_ps(re + q), _mm_hadd_ps(r01, r23)));
      _mm_storeu_ps(re + q + 4, _mm_add_ps(_mm_loadu_ps(re + q + 4), _mm_hadd_ps(r45, r67)));
      _mm_storeu_ps(im + q, _mm_add_ps(_mm_loadu_ps(im + q), _mm_hadd_ps(i01, i23)));
      _mm_storeu_ps(im + q + 4, _mm_add_ps(_mm_loadu_ps(im + q + 4), _mm_hadd_ps(i45, i67)));
    }
  }
}
#endif

using KernelFn = void (*)(const KernelArgs&, const int32_t*, float*, float*);

KernelFn pickKernel() {
  // SNAKE_UT_KERNEL=generic forces the portable loop (for comparisons and for testing both paths).
  const char* force = std::getenv("SNAKE_UT_KERNEL");
  if (force && std::string(force) == "generic") return sumTileGeneric;
#ifdef SNAKE_UT_HAVE_AVX2_CLONE
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) return sumTileAvx2;
#endif
  return sumTileGeneric;
}

const KernelFn kKernel = pickKernel();

}  // namespace

void sumTile(const KernelArgs& args, const int32_t* delays, float* re, float* im, bool portable) {
  (portable ? sumTileGeneric : kKernel)(args, delays, re, im);
}

std::string tfmKernelName(bool portable) {
#ifdef SNAKE_UT_HAVE_AVX2_CLONE
  if (!portable && kKernel == sumTileAvx2) return "avx2-fma";
#endif
  return "generic";
}

}  // namespace detail
}  // namespace snake_ut
