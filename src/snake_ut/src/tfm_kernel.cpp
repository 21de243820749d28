#include "tfm_kernel.h"

#include <algorithm>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace snake_ut {
namespace detail {

namespace {

constexpr float kScale = 1.0f / 65536.0f;

constexpr uint32_t kHalfSample = 0x8000;  // 1/2 in 16.16: nearest = floor(d_i + d_j + 1/2)

// Portable loops, same layout and summation order per pixel as the x86 kernels: per transmitter i and block of
// kTfmBlock pixels, the receivers j stream past; the pair buffers of (i, j0), (i, j0 + 1), ... are consecutive.
// kNearest: the sample at (d_i + d_j + 2^15) >> 16; else linear interpolation between samples k and k + 1.
template <bool kNearest>
void sumTileGeneric(const KernelArgs& a, const int32_t* delays, float* re, float* im) {
  const int E = a.elements, T = a.tile;
  const std::size_t pair_stride = static_cast<std::size_t>(a.padded_length) * 2;
  std::fill(re, re + T, 0.0f);
  std::fill(im, im + T, 0.0f);
  for (int i = 0; i < E; ++i) {
    const int j0 = a.half ? i : 0;
    const float* h0 = a.analytic + static_cast<std::size_t>(a.pair_index[i * E + j0]) * pair_stride;
    for (int q = 0; q < T; q += kTfmBlock) {
      const int32_t* block = delays + static_cast<std::size_t>(q) * E;
      const int32_t* di = block + i * kTfmBlock;
      float sr[kTfmBlock] = {}, si[kTfmBlock] = {};
      const float* h = h0;
      for (int j = j0; j < E; ++j, h += pair_stride) {
        const int32_t* dj = block + j * kTfmBlock;
        for (int p = 0; p < kTfmBlock; ++p) {
          if (kNearest) {
            const uint32_t d = static_cast<uint32_t>(di[p]) + kHalfSample + static_cast<uint32_t>(dj[p]);
            const float* s = h + 2 * (d >> 16);
            sr[p] += s[0];
            si[p] += s[1];
          } else {
            const uint32_t d = static_cast<uint32_t>(di[p]) + static_cast<uint32_t>(dj[p]);
            const float f = static_cast<float>(d & 0xFFFF) * kScale;
            const float* s = h + 2 * (d >> 16);
            sr[p] += s[0] + f * (s[2] - s[0]);
            si[p] += s[1] + f * (s[3] - s[1]);
          }
        }
      }
      for (int p = 0; p < kTfmBlock; ++p) {
        re[q + p] += sr[p];
        im[q + p] += si[p];
      }
    }
  }
}

#if defined(__x86_64__) && defined(__GNUC__)
#define SNAKE_UT_HAVE_AVX2_CLONE 1
// Hand-scheduled x86 kernel (measured on the 2-core Zen-1 host, see README "TFM engine (CPU)"). Per transmitter i
// and block of 8 pixels the accumulators stay in registers while the receivers j stream past:
// - one unaligned 16-byte load fetches samples k and k+1 (re, im, re, im) of a pixel and one FMA applies the
//   weights (g, g, f, f), so a pixel costs one load, one shuffle and one FMA per pair;
// - the weights are kept in units of 2^-16 (g = 65536 - F, f = F with F the 16-bit fraction, both exact in float),
//   which saves the multiply; the block's sums are scaled back by 2^-16 (exact) at the end;
// - the sample index of a pixel is computed in a general register, (d_i + d_j) >> 16 with the transmitter's eight
//   delays held in registers: no vector-to-scalar extracts (two micro-ops each on AMD) and no store/reload;
// - 128-bit vectors: on Zen 1 256-bit ops are split in two and gathers are slow.
__attribute__((target("avx2,fma"))) void sumTileAvx2(const KernelArgs& a, const int32_t* delays, float* re, float* im) {
  const int E = a.elements, T = a.tile;
  const __m128i frac_mask = _mm_set1_epi32(0xFFFF);
  const __m128 full = _mm_set1_ps(65536.0f);
  const __m128 unscale = _mm_set1_ps(kScale);
  std::fill(re, re + T, 0.0f);
  std::fill(im, im + T, 0.0f);
  const double* base = reinterpret_cast<const double*>(a.analytic);  // one complex float = 8 bytes
  const std::size_t pair_stride = static_cast<std::size_t>(a.padded_length);
  for (int i = 0; i < E; ++i) {
    const int j0 = a.half ? i : 0;
    const double* h0 = base + static_cast<std::size_t>(a.pair_index[i * E + j0]) * pair_stride;
    for (int q = 0; q < T; q += kTfmBlock) {
      const int32_t* block = delays + static_cast<std::size_t>(q) * E;
      const int32_t* di = block + i * kTfmBlock;
      const __m128i di0 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(di));
      const __m128i di1 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(di + 4));
      const uint32_t e0 = di[0], e1 = di[1], e2 = di[2], e3 = di[3], e4 = di[4], e5 = di[5], e6 = di[6], e7 = di[7];
      __m128 a0 = _mm_setzero_ps(), a1 = a0, a2 = a0, a3 = a0, a4 = a0, a5 = a0, a6 = a0, a7 = a0;
      const double* h = h0;
      const int32_t* const end = block + E * kTfmBlock;
      for (const int32_t* dj = block + j0 * kTfmBlock; dj < end; dj += kTfmBlock, h += pair_stride) {
        const __m128i d0 = _mm_add_epi32(di0, _mm_loadu_si128(reinterpret_cast<const __m128i*>(dj)));
        const __m128i d1 = _mm_add_epi32(di1, _mm_loadu_si128(reinterpret_cast<const __m128i*>(dj + 4)));
        const __m128 f0 = _mm_cvtepi32_ps(_mm_and_si128(d0, frac_mask));
        const __m128 f1 = _mm_cvtepi32_ps(_mm_and_si128(d1, frac_mask));
        const __m128 g0 = _mm_sub_ps(full, f0), g1 = _mm_sub_ps(full, f1);
        const __m128 w01 = _mm_unpacklo_ps(g0, f0), w23 = _mm_unpackhi_ps(g0, f0);
        const __m128 w45 = _mm_unpacklo_ps(g1, f1), w67 = _mm_unpackhi_ps(g1, f1);
        const uint32_t* u = reinterpret_cast<const uint32_t*>(dj);
        // Delays include half the front padding each, so the pair sum is a non-negative index into the buffer.
#define SNAKE_UT_SAMPLES(P) _mm_loadu_ps(reinterpret_cast<const float*>(h + ((e##P + u[P]) >> 16)))
#define SNAKE_UT_LO(W) _mm_permute_ps(W, 0x50)  // (g, g, f, f) of the first pixel of a weight pair
#define SNAKE_UT_HI(W) _mm_permute_ps(W, 0xFA)  // ... of the second
        a0 = _mm_fmadd_ps(SNAKE_UT_LO(w01), SNAKE_UT_SAMPLES(0), a0);
        a1 = _mm_fmadd_ps(SNAKE_UT_HI(w01), SNAKE_UT_SAMPLES(1), a1);
        a2 = _mm_fmadd_ps(SNAKE_UT_LO(w23), SNAKE_UT_SAMPLES(2), a2);
        a3 = _mm_fmadd_ps(SNAKE_UT_HI(w23), SNAKE_UT_SAMPLES(3), a3);
        a4 = _mm_fmadd_ps(SNAKE_UT_LO(w45), SNAKE_UT_SAMPLES(4), a4);
        a5 = _mm_fmadd_ps(SNAKE_UT_HI(w45), SNAKE_UT_SAMPLES(5), a5);
        a6 = _mm_fmadd_ps(SNAKE_UT_LO(w67), SNAKE_UT_SAMPLES(6), a6);
        a7 = _mm_fmadd_ps(SNAKE_UT_HI(w67), SNAKE_UT_SAMPLES(7), a7);
#undef SNAKE_UT_SAMPLES
#undef SNAKE_UT_LO
#undef SNAKE_UT_HI
      }
      // a_p = (g re_k, g im_k, f re_k1, f im_k1) summed: fold lanes (0, 2) and (1, 3), then undo the 2^16 scale.
      const __m128 s01 = _mm_add_ps(_mm_unpacklo_ps(a0, a1), _mm_unpackhi_ps(a0, a1));  // re0 re1 im0 im1
      const __m128 s23 = _mm_add_ps(_mm_unpacklo_ps(a2, a3), _mm_unpackhi_ps(a2, a3));
      const __m128 s45 = _mm_add_ps(_mm_unpacklo_ps(a4, a5), _mm_unpackhi_ps(a4, a5));
      const __m128 s67 = _mm_add_ps(_mm_unpacklo_ps(a6, a7), _mm_unpackhi_ps(a6, a7));
      _mm_storeu_ps(re + q, _mm_fmadd_ps(_mm_movelh_ps(s01, s23), unscale, _mm_loadu_ps(re + q)));
      _mm_storeu_ps(re + q + 4, _mm_fmadd_ps(_mm_movelh_ps(s45, s67), unscale, _mm_loadu_ps(re + q + 4)));
      _mm_storeu_ps(im + q, _mm_fmadd_ps(_mm_movehl_ps(s23, s01), unscale, _mm_loadu_ps(im + q)));
      _mm_storeu_ps(im + q + 4, _mm_fmadd_ps(_mm_movehl_ps(s67, s45), unscale, _mm_loadu_ps(im + q + 4)));
    }
  }
}

// Nearest-sample x86 kernel (measured on the 2-core Zen-1 host, see README "TFM engine (CPU)"): per pair-pixel one
// 8-byte load of the complex sample and half an add, no weights.
// - Two pixels' receiver delays come with one 64-bit load and are added to the transmitter's two delays packed in
//   one register, E = (e_0 + 2^15) | (e_1 + 2^15) << 32 (SWAR: no carry crosses the halves since every half-sum is
//   below 2^32, see sumTile); the sample indices are bits 16..31 (bextr) and 48..63 (shift) of the sum.
// - The two pixels' samples are combined into one register (vmovsd + vmovhpd: re0 im0 re1 im1) and added with one
//   vaddps: 1.39 cycles per pair-pixel against 1.44 for one vmovsd + vaddps per pixel (whole frame, same runs).
// - 128-bit vectors, as the linear kernel.
__attribute__((target("avx2,bmi"))) void sumTileAvx2Nearest(const KernelArgs& a, const int32_t* delays, float* re,
                                                            float* im) {
  const int E = a.elements, T = a.tile;
  std::fill(re, re + T, 0.0f);
  std::fill(im, im + T, 0.0f);
  const double* base = reinterpret_cast<const double*>(a.analytic);  // one complex float = 8 bytes
  const std::size_t pair_stride = static_cast<std::size_t>(a.padded_length);
  auto pack = [](const uint32_t* e) {
    return (static_cast<uint64_t>(e[0]) + kHalfSample) | ((static_cast<uint64_t>(e[1]) + kHalfSample) << 32);
  };
  for (int i = 0; i < E; ++i) {
    const int j0 = a.half ? i : 0;
    const double* h0 = base + static_cast<std::size_t>(a.pair_index[i * E + j0]) * pair_stride;
    for (int q = 0; q < T; q += kTfmBlock) {
      const int32_t* block = delays + static_cast<std::size_t>(q) * E;
      const uint32_t* di = reinterpret_cast<const uint32_t*>(block + i * kTfmBlock);
      const uint64_t e01 = pack(di), e23 = pack(di + 2), e45 = pack(di + 4), e67 = pack(di + 6);
      __m128 a01 = _mm_setzero_ps(), a23 = a01, a45 = a01, a67 = a01;  // re_p im_p re_p+1 im_p+1
      const double* h = h0;
      const int32_t* const end = block + E * kTfmBlock;
      for (const int32_t* dj = block + j0 * kTfmBlock; dj < end; dj += kTfmBlock, h += pair_stride) {
        // The 8 receiver delays as 4 packed pairs: one 64-bit scalar load each (memcpy: no aliasing; one 32-byte
        // copy would become a vector load plus 4 vector-to-GPR extracts, measured 25 % slower on Zen 1).
        const auto pair = [dj](int k) {
          uint64_t v;
          std::memcpy(&v, dj + 2 * k, sizeof v);
          return v;
        };
        const uint64_t s01 = e01 + pair(0), s23 = e23 + pair(1), s45 = e45 + pair(2), s67 = e67 + pair(3);
#define SNAKE_UT_TWO(S) _mm_castpd_ps(_mm_loadh_pd(_mm_load_sd(h + _bextr_u64(S, 16, 16)), h + ((S) >> 48)))
        a01 = _mm_add_ps(a01, SNAKE_UT_TWO(s01));
        a23 = _mm_add_ps(a23, SNAKE_UT_TWO(s23));
        a45 = _mm_add_ps(a45, SNAKE_UT_TWO(s45));
        a67 = _mm_add_ps(a67, SNAKE_UT_TWO(s67));
#undef SNAKE_UT_TWO
      }
      _mm_storeu_ps(re + q, _mm_add_ps(_mm_shuffle_ps(a01, a23, 0x88), _mm_loadu_ps(re + q)));
      _mm_storeu_ps(re + q + 4, _mm_add_ps(_mm_shuffle_ps(a45, a67, 0x88), _mm_loadu_ps(re + q + 4)));
      _mm_storeu_ps(im + q, _mm_add_ps(_mm_shuffle_ps(a01, a23, 0xDD), _mm_loadu_ps(im + q)));
      _mm_storeu_ps(im + q + 4, _mm_add_ps(_mm_shuffle_ps(a45, a67, 0xDD), _mm_loadu_ps(im + q + 4)));
    }
  }
}
#endif

using KernelFn = void (*)(const KernelArgs&, const int32_t*, float*, float*);

struct Kernels {
  KernelFn linear = sumTileGeneric<false>;
  KernelFn nearest = sumTileGeneric<true>;
};

Kernels pickKernels() {
  // SNAKE_UT_KERNEL=generic forces the portable loops (for comparisons and for testing both paths).
  Kernels k;
  const char* force = std::getenv("SNAKE_UT_KERNEL");
  if (force && std::string(force) == "generic") return k;
#ifdef SNAKE_UT_HAVE_AVX2_CLONE
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma")) k.linear = sumTileAvx2;
  if (__builtin_cpu_supports("avx2") && __builtin_cpu_supports("bmi")) k.nearest = sumTileAvx2Nearest;
#endif
  return k;
}

const Kernels kKernels = pickKernels();

KernelFn kernelFor(bool portable, bool nearest) {
  if (portable) return nearest ? sumTileGeneric<true> : sumTileGeneric<false>;
  return nearest ? kKernels.nearest : kKernels.linear;
}

}  // namespace

void sumTile(const KernelArgs& args, const int32_t* delays, float* re, float* im, bool portable) {
  kernelFor(portable, args.nearest)(args, delays, re, im);
}

std::string tfmKernelName(bool portable, bool nearest) {
  const KernelFn k = kernelFor(portable, nearest);
#ifdef SNAKE_UT_HAVE_AVX2_CLONE
  if (k == sumTileAvx2) return "avx2-fma";
  if (k == sumTileAvx2Nearest) return "avx2-nearest";
#endif
  return k == sumTileGeneric<true> ? "generic-nearest" : "generic";
}

}  // namespace detail
}  // namespace snake_ut
